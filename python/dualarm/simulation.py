"""Closed-loop runs: the single-arm VDC experiment (``controller.kind = "vdc"``).

The loop runs in Rust in chunks with the GIL released; between chunks Python shows progress and
checks for Ctrl-C, which stops the run and keeps what was computed.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dualarm._core import Scenario, SingleArmRun, __version__

#: Ticks per chunk between progress reports and signal checks (0.25 s of simulated time).
CHUNK = 250


@dataclass
class RunResult:
    """The log, metrics and estimate report of one run."""

    scenario: str
    controller: str
    arrays: dict[str, np.ndarray]
    metrics: dict[str, float | int | bool | None]
    estimates: dict[str, dict[str, list[float]]]
    scenario_toml: str
    completed: bool
    error: str | None = None
    extra: dict[str, object] = field(default_factory=dict)

    def __repr__(self) -> str:
        m = self.metrics
        return (
            f"RunResult(scenario={self.scenario!r}, controller={self.controller!r}, "
            f"ticks={len(self.arrays['time'])}, completed={self.completed}, "
            f"position_error_rms_m={m.get('position_error_rms_m')!r})"
        )

    def save(self, out: Path) -> None:
        """Writes ``out/log.npz``, ``out/metrics.json``, ``out/estimates.json`` and the scenario."""
        out.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(out / "log.npz", **self.arrays)
        (out / "metrics.json").write_text(json.dumps(self.metrics, indent=2) + "\n")
        (out / "estimates.json").write_text(json.dumps(self.estimates, indent=2) + "\n")
        (out / "scenario.toml").write_text(self.scenario_toml)
        meta = {
            "scenario": self.scenario,
            "controller": self.controller,
            "version": __version__,
            "completed": self.completed,
            "error": self.error,
        }
        (out / "run.json").write_text(json.dumps(meta, indent=2) + "\n")


def _estimate_report(run: SingleArmRun, arrays: dict[str, np.ndarray]) -> dict:
    """Initial and final value of every estimate, and which sit on a bound at the end."""
    report: dict[str, dict[str, list[float]]] = {}
    for name, (lower, upper) in run.estimate_bounds().items():
        series = arrays[name]
        lo, hi = np.asarray(lower), np.asarray(upper)
        final = series[-1]
        adapted = hi > lo
        on_bound = adapted & ((final <= lo) | (final >= hi))
        report[name] = {
            "initial": series[0].tolist(),
            "final": final.tolist(),
            "lower": lo.tolist(),
            "upper": hi.tolist(),
            "on_bound": np.flatnonzero(on_bound).tolist(),
            "adapted": int(adapted.sum()),
        }
    return report


def run(scenario: Scenario | str, progress: bool = True) -> RunResult:
    """Runs a scenario whose ``controller.kind`` is ``vdc`` to its end (or to Ctrl-C)."""
    if isinstance(scenario, str):
        scenario = Scenario.load(scenario)
    loop = SingleArmRun(scenario)
    completed = True
    start = time.perf_counter()
    shown = False
    try:
        while not loop.finished:
            if loop.advance(CHUNK) == 0:
                break
            # A progress line only for runs that last longer than a second.
            if progress and time.perf_counter() - start > 1.0:
                shown = True
                sys.stderr.write(f"\r{scenario.name}: {100 * loop.ticks / loop.total_ticks:5.1f} %")
                sys.stderr.flush()
    except KeyboardInterrupt:
        completed = False
    if shown:
        sys.stderr.write("\n")
    completed = completed and loop.finished
    arrays = {k: v[:, 0] if v.shape[1] == 1 else v for k, v in loop.log().items()}
    metrics = dict(loop.metrics() or {})
    estimates = _estimate_report(loop, arrays) if loop.ticks else {}
    metrics["estimates_on_bounds_final"] = sum(len(e["on_bound"]) for e in estimates.values())
    metrics["payload_mass_true_kg"] = loop.payload_mass
    return RunResult(
        scenario=scenario.name,
        controller="vdc",
        arrays=arrays,
        metrics=metrics,
        estimates=estimates,
        scenario_toml=scenario.to_toml(),
        completed=completed,
        error=loop.error,
    )
