"""How a sweep scales with its workers: a 16-variant sweep of 12 s paper runs under CMC with 1
and with 2 workers, wall time of each and their ratio. Prints JSON; docs/speed.md quotes it.

    .venv/bin/python scripts/sweep_speed.py [--variants 16] [--duration 12]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import dualarm


def _cpu() -> str:
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return "unknown"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=16)
    parser.add_argument("--duration", type=float, default=12.0)
    args = parser.parse_args()
    base = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": args.duration})
    masses = [300.0 + 200.0 * k / max(1, args.variants - 1) for k in range(args.variants)]
    wall = {}
    metrics = {}
    for workers in (1, 2):
        start = time.perf_counter()
        s = dualarm.sweep(base, grid={"object.mass": masses}, controller="cmc", workers=workers)
        wall[workers] = time.perf_counter() - start
        metrics[workers] = [{k: v for k, v in r.metrics.items() if k != "wall_s"} for r in s.runs]
    print(
        json.dumps(
            {
                "variants": args.variants,
                "duration_s": args.duration,
                "wall_1_worker_s": wall[1],
                "wall_2_workers_s": wall[2],
                "speedup": wall[1] / wall[2],
                "bit_identical": metrics[1] == metrics[2],
                "cpu": _cpu(),
                "cores": os.cpu_count(),
                "revision": dualarm._core.__git_revision__,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
