"""The kinematic and static sizing check of a scenario's arms (``dualarm design-report``): the
core's ``Scenario.design_report()`` summarized, as ``design_report.json`` holds it, and the text
the command prints (the closest approach of the arms, a table of the left arm's actuators, each
arm's smallest Jacobian singular value and largest reach).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from dualarm._core import Scenario

JOINT_NAMES = ("J1", "J2", "J3", "J4", "J5", "J6", "J7")


def summarize(report: dict[str, Any], scenario_name: str) -> dict[str, Any]:
    """What ``design_report.json`` holds of the core's `report` on `scenario_name`: per arm its
    margins, peak demands and capacity ratios, rounded as shown, and the clearances."""
    summary: dict = {"scenario": scenario_name}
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
    c = report["clearance"]
    summary["clearance"] = {
        "arms_m": round(c["arms_m"], 4),
        "links": [int(x) for x in c["links"]],
        "time_s": c["time_s"],
        "object_m": round(c["object_m"], 4),
        "supports_m": None if c["supports_m"] == float("inf") else round(c["supports_m"], 4),
    }
    return summary


def text(report: dict[str, Any], summary: dict[str, Any]) -> str:
    """The lines ``dualarm design-report`` prints of the core's `report` and its `summary`."""
    lines = []
    c = report["clearance"]
    a, b = c["links"]
    lines.append(
        f"closest approach of the arms: {1e3 * c['arms_m']:.0f} mm between link {a} of arm 1 "
        f"and link {b} of arm 2 at t = {c['time_s']:.2f} s"
        + (" (their shapes overlap)" if c["arms_m"] < 0 else "")
        + f"; arms to the object {1e3 * c['object_m']:.0f} mm"
        + (
            ""
            if summary["clearance"]["supports_m"] is None
            else f", to the supports {1e3 * c['supports_m']:.0f} mm"
        )
    )
    left = summary["left"]
    lines.append(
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
        lines.append(
            f"{JOINT_NAMES[j]:>5} {a['kind']:>9} {size:>16} {stroke:>10} "
            f"{a['valve_flow_lpm_at_70bar']:>5.0f} L/min {a['natural_frequency_hz']:>5.1f}Hz "
            f"{left['joint_margin_deg'][j]:>6.1f}° "
            f"{100 * left['stroke_margin_fraction'][j]:>6.1f}% "
            f"{demand:>7.0f} {unit:<3} {'-' if ratio is None else f'{ratio:.2f}':>5}"
        )
    for side in ("left", "right"):
        s = summary[side]
        lines.append(
            f"{side}: smallest Jacobian singular value {s['min_singular_value_m']:.3f} m, "
            f"largest shoulder-wrist distance {100 * s['max_reach_ratio']:.1f} % of full reach"
        )
    return "\n".join(lines) + "\n"


def design_report(scenario_name: str, out: Path, plots: bool = True) -> tuple[dict[str, Any], str]:
    """Writes the sizing check of `scenario_name` to the folder `out`: ``design_report.json``
    and, with `plots`, ``singular_values.png``; returns the summary and its text."""
    report = Scenario.load(scenario_name).design_report()
    summary = summarize(report, scenario_name)
    out.mkdir(parents=True, exist_ok=True)
    (out / "design_report.json").write_text(json.dumps(summary, indent=2) + "\n")
    if plots:
        from dualarm.plots import plot_singular_values

        plot_singular_values(report, out / "singular_values.png")
    return summary, text(report, summary)
