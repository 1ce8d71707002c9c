#!/usr/bin/env python3
"""`pick-carry-place` under PC and CMC: the contact figure and its figures, as the README and
docs/engines.md show them.

Writes ``pick-carry-place.png`` and ``pick-carry-place.json`` into ``--out``. Per controller: the
share of the box's weight the table carries at rest before lift-off and over the last second,
the deepest the box sinks into the table, lift-off and touch-down times (the gap above 1 mm,
then back to contact), the largest internal force and moment from 0.5 s before touch-down to the
end, the largest normal force there, and (CMC) how long after lift-off the mass estimate takes to
come within 5 % of the truth and stay there until touch-down.

    .venv/bin/python scripts/contact_figure.py --out docs/figures
"""

from __future__ import annotations

import numpy as np
from figure_output import arguments, write_figure

import dualarm
from dualarm.plots import plot_contact


def report(a: dict[str, np.ndarray], mass: float) -> dict[str, float | None]:
    t, gap = a["time"], a["support_gap"]
    normal = a["support_forces"][:, 0]
    weight = mass * 9.81
    lift_off = float(t[np.argmax(gap > 1e-3)])
    after = t > lift_off + 1.0
    touch_down = float(t[after][np.argmax(gap[after] <= 0.0)])
    late = t >= touch_down - 0.5
    force = np.linalg.norm(a["internal_wrench_excess"][:, :3], axis=1)
    moment = np.linalg.norm(a["internal_wrench_excess"][:, 3:], axis=1)
    rest, end = (t >= 0.5) & (t < 1.5), t >= t[-1] - 1.0
    out: dict[str, float | None] = {
        "table_share_at_rest_before": float(normal[rest].mean() / weight),
        "table_share_last_second": float(normal[end].mean() / weight),
        "deepest_penetration_m": float(max(0.0, -gap.min())),
        "lift_off_s": lift_off,
        "touch_down_s": touch_down,
        "internal_force_max_touch_down_n": float(force[late].max()),
        "internal_moment_max_touch_down_nm": float(moment[late].max()),
        "normal_force_max_touch_down_n": float(normal[late].max()),
        "mass_estimate_recovery_s": None,
    }
    if "mass_estimate" in a:
        m = a["mass_estimate"]
        carry = (t >= lift_off) & (t < touch_down)
        off = np.abs(m[carry] - mass) > 0.05 * mass
        if off.any():
            last_off = np.nonzero(off)[0][-1]
            if last_off + 1 < off.size:
                out["mass_estimate_recovery_s"] = float(t[carry][last_off + 1] - lift_off)
        else:
            out["mass_estimate_recovery_s"] = 0.0
    return out


def main() -> None:
    args = arguments(__doc__)
    scenario = dualarm.Scenario.load("pick-carry-place")
    results = {k: dualarm.Simulator(scenario).run(k, progress=False) for k in ("pc", "cmc")}
    runs = {k: r.arrays for k, r in results.items()}
    mass = float(results["cmc"].summary["true_mass_kg"])
    summary = {k: report(a, mass) for k, a in runs.items()}
    fig = plot_contact(runs["pc"], runs["cmc"], mass)
    write_figure(args.out, "pick-carry-place", fig, summary, args.force)


if __name__ == "__main__":
    main()
