"""The paper's estimator of the object on our plant, the figures of docs/results.md ("The paper's
estimator, as good as it gets here"):

    python scripts/paper_estimator_study.py      # markdown on stdout, under a minute on 2 cores

1. Robustness: `paper` under CMC with ρ_O × 0.1 and × 10 and guesses of 50 % and 150 %, with the
   paper's per-parameter box and with the consistency-preserving projection
   (controller.object.projection = "consistent"): where each run ends, the mass at 12 s, whether
   it converged, the hold's z peak to peak over [1.5, 2) s, the ticks at which θ̂_O is no body.
2. Who else adapts: the same estimator with the arms' own adaptation frozen and their models
   exact, at ρ_O × 1 and × 10: the arms' integrators and the object's share one error.
3. The ring against the mass: ρ of the mass alone raised, then K_O; and the ρ_O × 10 run's drift.

It writes nothing.
"""

from __future__ import annotations

import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

import dualarm

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_object_consistency import inconsistent  # noqa: E402  (the test's own NumPy check)

TRUE_MASS = 402.726
RHO = 100.0  # paper.toml's controller.object.adaptation_gain, every parameter
EXACT_ARMS = {
    "controller.uncertainty.inertia": 1.0,
    "controller.uncertainty.bulk_modulus": 1.0,
    "controller.uncertainty.valve_flow": 1.0,
    "controller.uncertainty.leakage": 1.0,
    "controller.uncertainty.friction": [1.0, 1.0],
}
FROZEN_ARMS = {
    "controller.adaptation.inertia_gain": 0.0,
    "controller.adaptation.friction_gains": [0.0] * 7,
    "controller.adaptation.valve_gains": [0.0] * 7,
    "controller.adaptation.bulk_modulus_gain": 0.0,
    "controller.adaptation.leakage_gain": 0.0,
}


def rho(scale: float) -> dict[str, object]:
    return {"controller.object.adaptation_gain": [scale * RHO] * 13}


def run(overrides: dict[str, object], controller: str = "cmc") -> str:
    scenario = dualarm.Scenario.load("paper").with_overrides(overrides)
    r = dualarm.Simulator(scenario).run(controller=controller, raise_on_error=False)
    a, m = r.arrays, r.metrics()
    t = a["time"]
    hold = (t >= 1.5) & (t < 2.0)
    cells = [f"{t[-1]:.2f} s" if r.error else "12 s"]
    if controller == "cmc":
        mass = a["mass_estimate"][-1]
        bad = sum(inconsistent(a["object_estimates"]).values())
        cells += [
            f"{mass:.1f} kg ({100 * (mass / TRUE_MASS - 1):+.2f} %)",
            "yes" if m.get("mass_converged") else "no",
            f"{bad}",
        ]
    else:
        cells += ["—", "—", "—"]
    cells += [
        f"{1e3 * np.ptp(a['position_error'][hold, 2]):.3f} mm",
        f"{1e3 * m['position_error_rms_m']:.3f} mm",
        f"{m['internal_force_rms_n']:.1f} N",
    ]
    return " | ".join(cells)


HEAD = (
    "| case | ends | mass at the end | converged | ticks θ̂_O no body | z p-p [1.5, 2) s "
    "| position RMS | internal force RMS |\n|---|---|---:|---|---:|---:|---:|---:|"
)


def table(cases: dict[str, tuple[dict[str, object], str]]) -> None:
    print(HEAD)
    with ThreadPoolExecutor(2) as ex:
        rows = ex.map(lambda c: run(*c), cases.values())
        for name, row in zip(cases, rows, strict=True):
            print(f"| {name} | {row} |")
    print()


def main() -> None:
    consistent = {"controller.object.projection": "consistent"}
    robust: dict[str, tuple[dict[str, object], str]] = {"PC (reference)": ({}, "pc")}
    for projection, extra in (("box", {}), ("consistent", consistent)):
        for name, o in (
            ("shipped", {}),
            ("ρ_O × 0.1", rho(0.1)),
            ("ρ_O × 10", rho(10.0)),
            ("guess 50 %", {"controller.object_initial.mass": 0.5 * TRUE_MASS}),
            ("guess 150 %", {"controller.object_initial.mass": 1.5 * TRUE_MASS}),
        ):
            robust[f"{projection}, {name}"] = ({**extra, **o}, "cmc")
    table(robust)

    shared: dict[str, tuple[dict[str, object], str]] = {}
    for scale in (1.0, 10.0):
        for name, o in (
            ("arms as shipped (models 0.9–1.1 ×, adapted)", {}),
            ("arms' inertia adaptation frozen", {"controller.adaptation.inertia_gain": 0.0}),
            ("arms' adaptation all frozen", FROZEN_ARMS),
            ("arms' models exact, adaptation frozen", {**EXACT_ARMS, **FROZEN_ARMS}),
        ):
            shared[f"ρ_O × {scale:g}, {name}"] = ({**rho(scale), **o}, "cmc")
    table(shared)

    mass_gain: dict[str, tuple[dict[str, object], str]] = {}
    for rm in (100.0, 300.0, 1000.0, 3000.0):
        gains = [rm] + [RHO] * 12
        mass_gain[f"ρ of the mass {rm:g}"] = ({"controller.object.adaptation_gain": gains}, "cmc")
    table(mass_gain)

    velocity_gain: dict[str, tuple[dict[str, object], str]] = {}
    for k in (100.0, 1000.0, 3000.0):
        velocity_gain[f"K_O {k:g}"] = ({"controller.object.velocity_gain": [k] * 6}, "cmc")
    table(velocity_gain)

    scenario = dualarm.Scenario.load("paper").with_overrides(rho(10.0))
    a = dualarm.Simulator(scenario).run(controller="cmc", raise_on_error=False).arrays
    for t in (1.0, 2.0):
        theta = a["object_estimates"][np.searchsorted(a["time"], t)]
        com = 1e3 * theta[1:4] / theta[0]
        print(f"ρ_O × 10, box, at {t:g} s: mass {theta[0]:.1f} kg, centre of mass {com.round()} mm")


if __name__ == "__main__":
    main()
