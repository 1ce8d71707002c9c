"""The wrist-sensor estimator against the paper's, the figures of docs/results.md ("The wrist-sensor
estimator"):

    python scripts/wrist_estimator_study.py      # markdown on stdout, about a minute on 2 cores

1. `paper` under CMC with each estimator: the mass at 2 s and 12 s, the worst error from 2 s on,
   the hold's z peak to peak over [1.5, 2) s, and Table II's RMS rows.
2. The wrist estimator with noisy sensors, poor guesses and an offset centre of mass.
3. `dualarm compare`'s 25 objects under CMC with each estimator: the mass error at 12 s (median,
   worst, how many within ±1.5 %) and how many converged (the last 2 s within ±1.5 %).

It writes nothing.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

import dualarm
from dualarm.comparison.objects import Variant, variants

RMS = [
    "position_error_rms_m",
    "orientation_error_rms_deg",
    "internal_force_rms_n",
    "internal_moment_rms_nm",
]


def run(overrides: dict[str, object]) -> dualarm.Result:
    scenario = dualarm.Scenario.load("paper").with_overrides(overrides)
    return dualarm.Simulator(scenario).run(controller="cmc")


def at(a: dict[str, np.ndarray], name: str, t: float) -> np.ndarray:
    return a[name][np.searchsorted(a["time"], t, side="right") - 1]


def paper_table() -> None:
    print(
        "| estimator | mass at 2 s | at 12 s | worst from 2 s | z p-p [1.5, 2) s | "
        + " | ".join(RMS)
        + " |"
    )
    print("|---|---:|---:|---:|---:|" + "---:|" * len(RMS))
    for estimator in ("paper", "wrist"):
        r = run({"controller.object.estimator": estimator})
        a, t, true = r.arrays, r.arrays["time"], 402.726
        error = (a["mass_estimate"] - true) / true
        hold = (t >= 1.5) & (t < 2.0)
        m = r.metrics()
        masses = f"{at(a, 'mass_estimate', 2.0):.2f} kg | {a['mass_estimate'][-1]:.2f} kg"
        print(
            f"| {estimator} | {masses} | "
            f"{100 * np.max(np.abs(error[t >= 2.0])):.2f} % | "
            f"{1e3 * np.ptp(a['position_error'][hold, 2]):.3f} mm | "
            + " | ".join(f"{m[k]:.4g}" for k in RMS)
            + " |"
        )


def wrist_cases() -> None:
    print("\n| wrist estimator, case | mass at 2 s | at 12 s | centre of mass at 2 s, 12 s (mm) |")
    print("|---|---:|---:|---|")
    cases = {
        "noise 20 N, 5 N·m": {"sensors.force_noise": 20.0, "sensors.torque_noise": 5.0},
        "guess 50 %": {"controller.object_initial.mass": 0.5 * 402.726},
        "guess 150 %": {"controller.object_initial.mass": 1.5 * 402.726},
        "centre of mass (30, 0, 20) mm": {"object.com": [0.03, 0.0, 0.02]},
    }
    for name, overrides in cases.items():
        a = run({"controller.object.estimator": "wrist", **overrides}).arrays
        com = [
            1e3 * at(a, "object_estimates", t)[1:4] / at(a, "object_estimates", t)[0]
            for t in (2, 12)
        ]
        print(
            f"| {name} | {at(a, 'mass_estimate', 2.0):.2f} kg | {a['mass_estimate'][-1]:.2f} kg | "
            + "; ".join("(" + ", ".join(f"{c:.1f}" for c in v) + ")" for v in com)
            + " |"
        )


def compare_table() -> None:
    def one(v: Variant) -> tuple[float, float]:
        a = dualarm.Simulator(v.scenario(controller="cmc")).run(controller="cmc").arrays
        error = (a["mass_estimate"] - v.mass_kg) / v.mass_kg
        return float(error[-1]), float(np.max(np.abs(error[a["time"] >= 10.0])))

    print(
        "\n| estimator | objects | median \\|error\\| at 12 s | worst | within ±1.5 % | converged |"
    )
    print("|---|---:|---:|---:|---:|---:|")
    paper = dualarm.Scenario.load("paper")
    for estimator in ("paper", "wrist"):
        chosen = variants(paper.with_overrides({"controller.object.estimator": estimator}))
        with ThreadPoolExecutor(2) as pool:
            results = list(pool.map(one, chosen))
        final = np.abs([r[0] for r in results])
        last = np.array([r[1] for r in results])
        print(
            f"| {estimator} | {len(chosen)} | {100 * np.median(final):.2f} % | "
            f"{100 * final.max():.2f} % | {np.sum(final < 0.015)} | {np.sum(last < 0.015)} |"
        )


if __name__ == "__main__":
    paper_table()
    wrist_cases()
    compare_table()
