"""The modes of paper's closed loop, the tables of docs/results.md ("The hold's modes"):

    python scripts/modes_study.py            # all tables, markdown, on stdout (about 2 minutes)

1. The hold stretched to 6.5 s: the z error's peak to peak and spectral peak over 2 s windows.
2. How far the frozen A at 1.5 s predicts a perturbation along PC's least damped ring.
3. The least damped modes of the hold (t = 1.5 s) and along the path (4 s, 8 s) under PC and CMC.
4. How each of Table I's gains and ρ_O move CMC's least damped ring at 1.5 s, each over a factor of
   10 around the shipped value, beside the nonlinear run's z peak to peak over [1.5, 2) s.

It writes nothing.
"""

from __future__ import annotations

import tomllib

import numpy as np

import dualarm
from dualarm.linear import LinearModel, Mode

#: Table I's object-controller gains and the object's adaptation gain: key, symbol.
GAINS = [
    ("controller.object.position_gain", "k_x"),
    ("controller.object.orientation_gain", "k_ω"),
    ("controller.object.internal_force_gain", "A_fη"),
    ("controller.object.internal_filter", "C_fη"),
    ("controller.object.velocity_gain", "K_O"),
    ("controller.object.adaptation_gain", "ρ_O"),
]
FACTORS = [0.1, 0.3, 1.0, 3.0, 10.0]


def ring(model: LinearModel) -> Mode:
    """The least damped oscillation above 1 Hz (the slower pairs are the estimates' drift)."""
    return min(
        (m for m in model.modes() if m.kind == "pair" and m.frequency_hz > 1.0),
        key=lambda m: m.damping,
    )


def shares(mode: Mode, top: int = 4) -> str:
    return ", ".join(f"{k} {v:.0%}" for k, v in list(mode.participation.items())[:top])


def modes_table(scenario: dualarm.Scenario, at: float, top: int = 6) -> None:
    print(f"\n#### t = {at} s\n")
    print("| controller | Hz | damping | \\|λ\\| | kind | participation (largest shares) |")
    print("|---|---:|---:|---:|---|---|")
    for controller in ("pc", "cmc"):
        m = dualarm.linearize(scenario, controller=controller, at=at)
        modes = m.modes()
        for mode in modes.least_damped(top):
            print(
                f"| {controller} | {mode.frequency_hz:.2f} | {mode.damping:.4f} | "
                f"{abs(mode.eigenvalue):.5f} | {mode.kind} | {shares(mode)} |"
            )
        print(
            f"| {controller} | | | | | {m.n} states, {modes.integrators} integrators, "
            f"{modes.closure_modes} closure modes, {len(m.kinks)} kinks; "
            f"linearised in {m.wall_s:.2f} s |"
        )


def z_peak_to_peak(scenario: dualarm.Scenario) -> str:
    run = dualarm.Run(scenario, controller="cmc")
    run.advance(2000)
    a = run.result().arrays
    t, z = a["time"], a["position_error"][:, 2]
    if t[-1] < 1.999:
        return f"stops at {t[-1]:.3f} s"
    hold = (t >= 1.5) & (t < 2.0)
    return f"{1e3 * np.ptp(z[hold]):.3f} mm"


def gains_table(base: dualarm.Scenario) -> None:
    print("\n| gain | × | ring (Hz) | damping | \\|λ\\| | dominant | nonlinear z p-p [1.5, 2) s |")
    print("|---|---:|---:|---:|---:|---|---:|")
    for key, symbol in GAINS:
        for factor in FACTORS:
            value = _scaled(base, key, factor)
            s = base.with_overrides({key: value, "trajectory.duration": 2.0})
            try:
                mode = ring(dualarm.linearize(s, controller="cmc", at=1.5))
                linear = (
                    f"{mode.frequency_hz:.2f} | {mode.damping:.4f} | "
                    f"{abs(mode.eigenvalue):.5f} | {mode.dominant}"
                )
            except ValueError as e:
                linear = f" | | | {e}"
            print(f"| {symbol} | {factor:g} | {linear} | {z_peak_to_peak(s)} |")


def _scaled(scenario: dualarm.Scenario, key: str, factor: float) -> float | list[float]:
    value = tomllib.loads(scenario.to_toml())
    for part in key.split("."):
        value = value[part]
    if isinstance(value, list):
        return [factor * v for v in value]
    return factor * value


def stretched_hold(paper: dualarm.Scenario) -> None:
    print("\n| controller | window | z p-p | spectral peak |\n|---|---|---:|---:|")
    scenario = paper.with_overrides({"trajectory.duration": 6.0, "trajectory.hold": 6.5})
    for controller in ("pc", "cmc"):
        run = dualarm.Run(scenario, controller=controller)
        run.advance(6000)
        a = run.result().arrays
        t, z = a["time"], a["position_error"][:, 2]
        for lo, hi in [(1.0, 2.0), (2.0, 4.0), (4.0, 6.0)]:
            w = z[(t >= lo) & (t < hi)]
            w = w - w.mean()
            n = 8 * len(w)
            power = np.abs(np.fft.rfft(w * np.hanning(len(w)), n))
            f = np.fft.rfftfreq(n, t[1] - t[0])
            peak = f[2 + np.argmax(power[2:])]
            print(f"| {controller} | [{lo}, {hi}) s | {1e3 * np.ptp(w):.3f} mm | {peak:.1f} Hz |")


def hold_prediction(paper: dualarm.Scenario) -> None:
    scenario = paper.with_overrides({"trajectory.duration": 2.0})
    m = dualarm.linearize(scenario, controller="pc", at=1.5)
    mode = ring(m)
    d = m.steps
    values, vectors = np.linalg.eig(m.A * d[None, :] / d[:, None])
    r = vectors[:, np.argmin(np.abs(values - mode.eigenvalue))]
    dx = 1e3 * d * np.real(r / np.max(np.abs(r)))
    run = dualarm.Run(scenario, controller="pc")
    run.advance(1500)
    s0 = run.snapshot()
    base = []
    for _ in range(100):
        run.advance(1)
        base.append(run.snapshot().vector)
    run.restore(s0.with_vector(s0.vector + dx))
    predicted = dx.copy()
    errors = []
    for k in range(100):
        run.advance(1)
        actual = (run.snapshot().vector - base[k]) / d
        predicted = m.A @ predicted
        errors.append(np.linalg.norm(actual - predicted / d) / np.linalg.norm(actual))
    print(
        f"\nPC at 1.5 s, a perturbation along the {mode.frequency_hz:.2f} Hz ring (typical sizes): "
        + ", ".join(f"{errors[k - 1]:.1%} at {k} ticks" for k in (10, 50, 100))
    )


def main() -> None:
    paper = dualarm.Scenario.load("paper")
    print("### The hold stretched")
    stretched_hold(paper)
    hold_prediction(paper)
    print("### The least damped modes (frozen at each instant)")
    for at in (1.5, 4.0, 8.0):
        modes_table(paper.with_overrides({"trajectory.duration": at + 0.1}), at)
    print("\n### CMC's ring at 1.5 s against the gains")
    gains_table(paper)


if __name__ == "__main__":
    main()
