"""The wrist-sensor estimator against the paper's, the figures of docs/results.md ("The wrist-sensor
estimator"):

    python scripts/wrist_estimator_study.py      # markdown on stdout, about a minute on 2 cores

1. `paper` under CMC with each estimator: the mass at 2 s and 12 s, the worst error from 2 s on,
   the hold's z peak to peak over [1.5, 2) s, and Table II's RMS rows.
2. The wrist estimator with noisy sensors, poor guesses and an offset centre of mass.
3. `dualarm compare`'s 25 objects under CMC with each estimator: the mass error at 12 s (median,
   worst, how many within ±1.5 %) and how many converged (the last 2 s within ±1.5 %).
4. What the orientation RMS and the hold's ring come from: which parameters adapt, and the
   tracking-error part of the law.

It writes nothing.
"""

from __future__ import annotations

import tomllib
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import dualarm

TRUE_MASS = 402.726
RHO = 100.0  # paper.toml's controller.object.adaptation_gain, every parameter
PAPER_INERTIA = tomllib.loads(dualarm.Scenario.load("paper").to_toml())["object"]["inertia"]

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
        "| estimator | mass at 2 s | at 12 s | worst from 2 s | within ±1.5 % from | "
        "z p-p [1.5, 2) s | " + " | ".join(RMS) + " |"
    )
    print("|---|---:|---:|---:|---:|---:|" + "---:|" * len(RMS))
    for estimator in ("paper", "wrist"):
        r = run({"controller.object.estimator": estimator})
        a, t = r.arrays, r.arrays["time"]
        error = (a["mass_estimate"] - TRUE_MASS) / TRUE_MASS
        outside = np.flatnonzero(np.abs(error) > 0.015)
        settled = (
            "never"
            if outside.size and outside[-1] == t.size - 1
            else f"{t[outside[-1] + 1] if outside.size else t[0]:.2f} s"
        )
        hold = (t >= 1.5) & (t < 2.0)
        m = r.metrics()
        masses = f"{at(a, 'mass_estimate', 2.0):.2f} kg | {a['mass_estimate'][-1]:.2f} kg"
        print(
            f"| {estimator} | {masses} | "
            f"{100 * np.max(np.abs(error[t >= 2.0])):.2f} % | {settled} | "
            f"{1e3 * np.ptp(a['position_error'][hold, 2]):.3f} mm | "
            + " | ".join(f"{m[k]:.4g}" for k in RMS)
            + " |"
        )


def wrist_cases() -> None:
    print("\n| wrist estimator, case | mass at 2 s | at 12 s | centre of mass at 2 s, 12 s (mm) |")
    print("|---|---:|---:|---|")
    cases = {
        "noise 20 N, 5 N·m": {"sensors.force_noise": 20.0, "sensors.torque_noise": 5.0},
        "guess 50 %": {"controller.object_initial.mass": 0.5 * TRUE_MASS},
        "guess 150 %": {"controller.object_initial.mass": 1.5 * TRUE_MASS},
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
    print(
        "\n| estimator | objects | median \\|error\\| at 12 s | worst | within ±1.5 % | converged |"
    )
    print("|---|---:|---:|---:|---:|---:|")
    comparison = dualarm.compare(controllers=("cmc", "cmc-wrist"), workers=2, progress=False)
    for c, name in (("cmc", "paper"), ("cmc-wrist", "wrist")):
        runs = [comparison.runs[c][i] for i in comparison.counted()]
        final = np.abs([r.mass_error_pct() for r in runs])
        converged = sum(r.metrics.get("mass_converged") is True for r in runs)
        print(
            f"| {name} | {len(runs)} | {np.median(final):.2f} % | {final.max():.2f} % | "
            f"{np.sum(final <= 1.5)} | {converged} |"
        )


def cost_table() -> None:
    """What the orientation RMS and the hold's ring come from: the tracking-error part of the law
    and which parameters adapt."""
    print(
        "\n| `paper`, CMC | mass at 12 s | z p-p [1.5, 2) s | orientation RMS "
        "| internal moment RMS |"
    )
    print("|---|---:|---:|---:|---:|")
    first = [RHO] * 4 + [0.0] * 9
    cases = {
        "paper's, shipped": {},
        "paper's, the mass alone adapting": {
            "controller.object.adaptation_gain": [RHO] + [0.0] * 12
        },
        "paper's, the mass and the first moments alone": {
            "controller.object.adaptation_gain": first
        },
        "guess at the truth, no adaptation": {
            "controller.object_initial.mass": TRUE_MASS,
            "controller.object_initial.inertia": list(PAPER_INERTIA),
            "controller.object.adaptation_gain": [0.0] * 13,
        },
        "wrist, shipped": {"controller.object.estimator": "wrist"},
        "wrist, tracking part × 0.01 (ρ_O 1, γ 0.05)": {
            "controller.object.estimator": "wrist",
            "controller.object.adaptation_gain": [1.0] * 13,
            "controller.object.wrist_gain": 0.05,
        },
    }
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(run, cases.values()))
    for name, r in zip(cases, results, strict=True):
        a, t, m = r.arrays, r.arrays["time"], r.metrics()
        hold = (t >= 1.5) & (t < 2.0)
        print(
            f"| {name} | {a['mass_estimate'][-1]:.2f} kg | "
            f"{1e3 * np.ptp(a['position_error'][hold, 2]):.3f} mm | "
            f"{m['orientation_error_rms_deg']:.4f}° | {m['internal_moment_rms_nm']:.1f} N·m |"
        )


if __name__ == "__main__":
    paper_table()
    wrist_cases()
    compare_table()
    cost_table()
