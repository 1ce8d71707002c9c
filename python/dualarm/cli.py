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


JOINT_NAMES = ("J1", "J2", "J3", "J4", "J5", "J6", "J7")


def _design_report(scenario_name: str, out: Path, plots: bool) -> dict:
    from dualarm._core import Scenario

    report = Scenario.load(scenario_name).design_report()
    summary: dict = {"scenario": scenario_name}
    for side in ("left", "right"):
        arm = report[side]
        summary[side] = {
            "min_singular_value_m": float(arm["min_singular_value"].min()),
            "max_reach_ratio": float(arm["reach_ratio"].max()),
            "joint_margin_deg": np.degrees(arm["joint_margin"]).round(2).tolist(),
            "stroke_margin_fraction": arm["stroke_margin"].round(4).tolist(),
            "peak_demand_half_share": arm["demand_half_share"].round(1).tolist(),
            "peak_demand_min_contact": arm["demand_min_contact"].round(1).tolist(),
            # A ratio above 1e6 means no static demand at all (a vertical yaw axis): shown as None.
            "capacity_ratio": [
                None if r > 1e6 else round(float(r), 3) for r in arm["capacity_ratio"]
            ],
            "actuators": arm["actuators"],
        }
    out.mkdir(parents=True, exist_ok=True)
    (out / "design_report.json").write_text(json.dumps(summary, indent=2) + "\n")
    left = summary["left"]
    print(
        f"{'joint':>5} {'actuator':>9} {'size':>16} {'stroke':>10} {'valve':>10} "
        f"{'f_oil':>7} {'margin':>7} {'stroke':>7} {'demand':>9} {'ratio':>6}"
    )
    for j, a in enumerate(left["actuators"]):
        size = (
            f"{a['bore'] * 1e3:.0f}/{a['rod_diameter'] * 1e3:.0f} mm"
            if a["kind"] == "cylinder"
            else f"{a['displacement'] * 1e6:.0f} cm3/rad"
        )
        stroke = (
            f"{a['stroke'] * 1e3:.0f} mm"
            if a["kind"] == "cylinder"
            else f"{np.degrees(a['angular_range']):.0f} deg"
        )
        unit = "N" if a["kind"] == "cylinder" else "N*m"
        demand = max(left["peak_demand_half_share"][j], left["peak_demand_min_contact"][j])
        ratio = left["capacity_ratio"][j]
        print(
            f"{JOINT_NAMES[j]:>5} {a['kind']:>9} {size:>16} {stroke:>10} "
            f"{a['valve_flow_lpm_at_70bar']:>5.0f} L/min {a['natural_frequency_hz']:>5.1f}Hz "
            f"{left['joint_margin_deg'][j]:>6.1f}° "
            f"{100 * left['stroke_margin_fraction'][j]:>6.1f}% "
            f"{demand:>7.0f} {unit:<3} {'-' if ratio is None else f'{ratio:.2f}':>5}"
        )
    for side in ("left", "right"):
        s = summary[side]
        print(
            f"{side}: smallest Jacobian singular value {s['min_singular_value_m']:.3f} m, "
            f"largest shoulder-wrist distance {100 * s['max_reach_ratio']:.1f} % of full reach"
        )
    if plots:
        from dualarm.plots import plot_singular_values

        plot_singular_values(report, out / "singular_values.png")
    return summary


def _run(scenario: str, out: Path, plots: bool) -> dict:
    from dualarm.simulation import run

    result = run(scenario)
    result.save(out)
    if plots and result.controller == "vdc":
        from dualarm.plots import plot_single_arm

        plot_single_arm(
            result.arrays, float(result.metrics["payload_mass_true_kg"]), out / "run.png"
        )
    if result.error:
        print(f"the plant failed: {result.error}; the log keeps what was computed")
    return result.metrics


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``dualarm`` command."""
    parser = argparse.ArgumentParser(prog="dualarm", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="hydraulic demo: step response of a crane cylinder")
    demo.add_argument("--out", type=Path, default=Path("dualarm-demo"))
    demo.add_argument("--no-plots", action="store_true")
    design = sub.add_parser(
        "design-report", help="kinematic and static sizing check of a scenario's arms"
    )
    design.add_argument("scenario", nargs="?", default="paper")
    design.add_argument("--out", type=Path, default=Path("dualarm-design"))
    design.add_argument("--no-plots", action="store_true")
    run = sub.add_parser("run", help="run a scenario's closed loop, write its log and metrics")
    run.add_argument("scenario", help="a built-in scenario name or a TOML file")
    run.add_argument("--out", type=Path, default=None)
    run.add_argument("--no-plots", action="store_true")
    args = parser.parse_args(argv)
    if args.command == "demo":
        summary = _demo(args.out, plots=not args.no_plots)
        for key, value in summary.items():
            print(f"{key:>24}: {value:.4g}")
        print(f"wrote {args.out}/")
    elif args.command == "design-report":
        _design_report(args.scenario, args.out, plots=not args.no_plots)
        print(f"wrote {args.out}/")
    elif args.command == "run":
        out = args.out or Path(f"dualarm-run-{Path(args.scenario).stem}")
        metrics = _run(args.scenario, out, plots=not args.no_plots)
        for key, value in metrics.items():
            print(f"{key:>34}: {value:.6g}" if isinstance(value, float) else f"{key:>34}: {value}")
        print(f"wrote {out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
