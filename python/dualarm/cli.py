"""The ``dualarm`` command line."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from dualarm.hydraulics import CylinderParams, CylinderRun, simulate_cylinder


def step_response(substeps: int = 20) -> tuple[CylinderRun, np.ndarray]:
    """The hydraulic demo: a vertical crane cylinder lifting 500 kg, spool steps of ±40 %."""
    dt = 1e-3
    t = np.arange(0.0, 2.0, dt)
    command = np.where((t >= 0.2) & (t < 0.8), 0.4, 0.0) - np.where(
        (t >= 1.2) & (t < 1.8), 0.4, 0.0
    )
    run = simulate_cylinder(
        command, dt=dt, load_mass=500.0, gravity=True, params=CylinderParams(), substeps=substeps
    )
    return run, command


def _demo(out: Path, plots: bool) -> dict[str, float]:
    start = time.perf_counter()
    run, command = step_response()
    wall = time.perf_counter() - start
    extend = (run.t >= 0.5) & (run.t < 0.8)
    retract = (run.t >= 1.5) & (run.t < 1.8)
    summary = {
        "extend_velocity_m_s": float(run.v[extend].mean()),
        "retract_velocity_m_s": float(run.v[retract].mean()),
        "stroke_travel_m": float(run.x.max() - run.x.min()),
        "pa_max_bar": float(run.pa.max() / 1e5),
        "pb_max_bar": float(run.pb.max() / 1e5),
        "pressure_min_bar": float(min(run.pa.min(), run.pb.min()) / 1e5),
        "wall_s": wall,
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "step_response.json").write_text(json.dumps(summary, indent=2) + "\n")
    np.savez(out / "step_response.npz", command=command, **vars(run))
    if plots:
        from dualarm.plots import plot_cylinder_run

        plot_cylinder_run(run, command, out / "step_response.png")
    return summary


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``dualarm`` command."""
    parser = argparse.ArgumentParser(prog="dualarm", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="hydraulic demo: step response of a crane cylinder")
    demo.add_argument("--out", type=Path, default=Path("dualarm-demo"))
    demo.add_argument("--no-plots", action="store_true")
    args = parser.parse_args(argv)
    if args.command == "demo":
        summary = _demo(args.out, plots=not args.no_plots)
        for key, value in summary.items():
            print(f"{key:>24}: {value:.4g}")
        print(f"wrote {args.out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
