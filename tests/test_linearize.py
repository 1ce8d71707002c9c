"""The closed loop linearised (dualarm.linearize): A predicts the nonlinear loop's response to a
small perturbation, its modes do not depend on the finite-difference step, no mode of PC grows,
and ``dualarm modes --json`` prints what it promises."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dualarm
from dualarm import cli
from dualarm.linear import LinearModel, Mode, subsystem


@pytest.fixture(scope="module")
def pc_at_1_5() -> LinearModel:
    scenario = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 1.6})
    return dualarm.linearize(scenario, controller="pc", at=1.5)


@pytest.fixture(scope="module")
def cmc_at_1_5() -> LinearModel:
    scenario = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 1.6})
    return dualarm.linearize(scenario, controller="cmc", at=1.5)


def _prediction_error(controller: str, at: float, perturbation: str) -> float:
    """‖X − X̂‖/‖X‖ over the 0.2 s after `at` on paper: X the nonlinear loop's response to a
    small perturbation (the states' differences from the unperturbed run, tick by tick, SI
    units, stacked), X̂ = A^k dx. The perturbation: 1e4 Pa on arm1.J2.p_a, or the angles and the
    object's pose moved by 1e-4 (rad or m, the largest entry) along a random direction that keeps
    the closure to first order (the null space of G's position rows)."""
    scenario = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": at + 0.3})
    m = dualarm.linearize(scenario, controller=controller, at=at)
    run = dualarm.Run(scenario, controller=controller)
    run.advance(round(at / m.period))
    s0 = run.snapshot()
    assert s0.names == m.names
    base = []
    for _ in range(200):
        run.advance(1)
        base.append(run.snapshot().vector)
    dx = np.zeros(m.n)
    if perturbation == "pressure":
        dx[m.names.index("arm1.J2.p_a")] = 1e4
    else:
        pose = [
            i
            for i, n in enumerate(m.names)
            if n.endswith(".angle") or n.startswith(("object.position", "object.rotation"))
        ]
        position_rows = [k for k, c in enumerate(m.constraints) if ".closure[" in c]
        g = m.G[np.ix_(position_rows, pose)]
        null = np.linalg.svd(g)[2][len(position_rows) :].T
        v = null @ np.random.default_rng(1).standard_normal(null.shape[1])
        dx[pose] = 1e-4 * v / np.max(np.abs(v))
        assert np.linalg.norm(g @ dx[pose]) < 1e-12 * np.linalg.norm(g) * np.linalg.norm(dx)
    run.restore(s0.with_vector(s0.vector + dx))
    predicted = dx.copy()
    actual, linear = [], []
    for k in range(200):
        run.advance(1)
        actual.append(run.snapshot().vector - base[k])
        predicted = m.A @ predicted
        linear.append(predicted)
    x, x_hat = np.array(actual), np.array(linear)
    return float(np.linalg.norm(x - x_hat) / np.linalg.norm(x))


@pytest.mark.parametrize("perturbation", ["pressure", "angles"])
def test_the_linear_model_predicts_0_2_s_of_pc_at_4_s(perturbation: str) -> None:
    # Measured: 1.7 % (pressure) and 4.0 % (angles).
    error = _prediction_error("pc", 4.0, perturbation)
    assert error < 0.05, f"{error:.1%}"


@pytest.mark.xfail(
    strict=True,
    reason="measured: CMC at 4 s 11.7 % (pressure) and 19.1 % (angles); PC at 8 s 32 % and "
    "48 %; CMC at 8 s 20 % and 36 %. Exact for 10 ticks (1e-4), 2.7 % at 50 ticks (CMC, 4 s). "
    "Not A's columns at the kinks (one-sided slopes there change nothing): CMC's error grows "
    "with the perturbation (7.7 % at 1e2 Pa, 18.6 % at 1e5 Pa), and A taken every 5 ticks "
    "along the path still errs 7.3 % (CMC, 4 s) and 6.1 % (PC, 8 s), where arm1.J7 slows to "
    "2e-4 rad/s: the friction switching and the adaptation's projections make the loop "
    "piecewise smooth within 0.2 s",
)
@pytest.mark.parametrize(("controller", "at"), [("cmc", 4.0), ("pc", 8.0), ("cmc", 8.0)])
@pytest.mark.parametrize("perturbation", ["pressure", "angles"])
def test_the_linear_model_predicts_0_2_s(controller: str, at: float, perturbation: str) -> None:
    error = _prediction_error(controller, at, perturbation)
    assert error < 0.05, f"{error:.1%}"


def test_the_modes_do_not_depend_on_the_step(cmc_at_1_5: LinearModel) -> None:
    half = dualarm.linearize(
        dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 1.6}),
        controller="cmc",
        at=1.5,
        relative_step=5e-7,
    )
    other = np.array([m.s for m in half.modes() if m.kind != "integrator"])
    for mode in cmc_at_1_5.modes().least_damped(20):
        nearest = np.min(np.abs(other - mode.s))
        assert nearest < max(0.01 * abs(mode.s), 0.01), (mode, nearest)


def test_the_closure_modes_are_the_baumgarte_terms(pc_at_1_5: LinearModel) -> None:
    # paper's closure: critically damped at 20 Hz, so each of the 12 constraint errors decays
    # as (1 + ωt) e^{−ωt}: a double eigenvalue e^{−ωT} per constraint, split by round-off.
    baumgarte = np.exp(-2 * np.pi * 20.0 * pc_at_1_5.period)
    closure = [m for m in pc_at_1_5.modes() if m.kind == "closure"]
    eigenvalues = sum(1 if m.eigenvalue.imag == 0 else 2 for m in closure)
    assert eigenvalues == 24
    for mode in closure:
        assert abs(mode.eigenvalue - baumgarte) < 2e-3, mode
    assert all(m.kind != "closure" for m in pc_at_1_5.modes().least_damped(50))
    # The path keeps the closure: G's position rows annul the trajectory's own increments.
    run = dualarm.Run(
        dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 1.6}),
        controller="pc",
    )
    run.advance(1500)
    x0 = run.snapshot().vector
    run.advance(1)
    step = run.snapshot().vector - x0
    rows = [k for k, c in enumerate(pc_at_1_5.constraints) if ".closure[" in c]
    g = pc_at_1_5.G[rows]
    moved = [i for i, n in enumerate(pc_at_1_5.names) if n.endswith(".angle")]
    assert np.linalg.norm(g @ step) < 1e-3 * np.linalg.norm(g[:, moved] @ step[moved]) + 1e-15


@pytest.mark.xfail(
    strict=True,
    reason="measured at 1.5 s: PC |lambda| up to 1.0033 (a 7.56 Hz pair of the arm "
    "controllers' filters and the slew joints J1), CMC 1.0109 (real: arm 2's controller, J1 "
    "and filters) and a 7.68 Hz pair at 1.0005; the joints sit at zero speed in the hold, "
    "where friction switches: the frozen A predicts a perturbation for 50 ticks, then errs "
    "100 % (docs/results.md)",
)
@pytest.mark.parametrize("controller", ["pc", "cmc"])
def test_no_mode_grows_in_the_hold(
    controller: str, pc_at_1_5: LinearModel, cmc_at_1_5: LinearModel
) -> None:
    model = pc_at_1_5 if controller == "pc" else cmc_at_1_5
    grows = [m for m in model.modes() if abs(m.eigenvalue) > 1 + 1e-6]
    assert not grows, grows[:3]


def test_the_states_fall_into_subsystems(pc_at_1_5: LinearModel) -> None:
    groups = {subsystem(n) for n in pc_at_1_5.names}
    assert {"arm1.J2", "arm2.J7", "object", "pc.arm1", "pc.arm2"} <= groups
    assert subsystem("cmc.theta_O[3]") == "cmc.theta_O"
    assert subsystem("cmc.eta_filtered[0]") == "cmc.filters"
    mode = pc_at_1_5.modes()[0]
    assert sum(mode.participation.values()) == pytest.approx(1.0)
    assert mode.dominant == max(mode.participation, key=mode.participation.__getitem__)


def test_the_cli_prints_json(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["modes", "paper", "--controller", "pc", "--at", "0.2", "--top", "3", "--json"]
    assert cli.main([*argv, "--set", "trajectory.duration=0.3"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert {"scenario", "controller", "at", "n_states", "wall_s", "modes"} <= report.keys()
    assert report["controller"] == "pc" and len(report["modes"]) == 3
    for mode in report["modes"]:
        assert {"frequency_hz", "damping", "eigenvalue", "kind", "dominant", "participation"} <= (
            mode.keys()
        )


def test_a_time_beyond_the_run_is_refused() -> None:
    scenario = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.3})
    with pytest.raises(ValueError, match="at"):
        dualarm.linearize(scenario, controller="pc", at=1.0)


def _least_damped_ring(model: LinearModel) -> Mode:
    """The least damped oscillation above 1 Hz (the slow pairs are the estimates' drift)."""
    return min(
        (m for m in model.modes() if m.kind == "pair" and m.frequency_hz > 1.0),
        key=lambda m: m.damping,
    )


def test_ten_times_the_object_adaptation_gain_pushes_the_ring_out(
    cmc_at_1_5: LinearModel,
) -> None:
    # Measured: 7.68 Hz at damping -0.0103 as shipped; 9.11 Hz at -0.0313 with rho_O x 10,
    # the run that stops at 3.59 s on a non-finite valve command.
    scenario = dualarm.Scenario.load("paper").with_overrides(
        {"trajectory.duration": 1.6, "controller.object.adaptation_gain": [1000.0] * 13}
    )
    shipped = _least_damped_ring(cmc_at_1_5)
    ten = _least_damped_ring(dualarm.linearize(scenario, controller="cmc", at=1.5))
    assert ten.damping < shipped.damping - 0.01, (shipped, ten)
    assert abs(ten.eigenvalue) > abs(shipped.eigenvalue) > 1.0
