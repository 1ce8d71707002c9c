"""The hydraulic demo (``dualarm demo``): one crane cylinder's step response, on its own."""

from __future__ import annotations

import json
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


def demo(out: Path, plots: bool = True) -> dict[str, float]:
    """Runs :func:`step_response` and writes it to the folder `out`: ``step_response.json`` (the
    figures returned: the mean extend and retract velocities, the stroke travelled, the pressure
    extremes, the wall time), ``step_response.npz`` and, with `plots`, ``step_response.png``."""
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
