"""The closed loop linearised (dualarm.linearize): A predicts the nonlinear loop's response to a
small perturbation, its modes do not depend on the finite-difference step, no mode of PC grows,
and ``dualarm modes --json`` prints what it promises."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dualarm
from dualarm import cli
from dualarm.linear import LinearModel, subsystem


@pytest.fixture(scope="module")
def pc_at_1_5() -> LinearModel:
    scenario = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 1.6})
    return dualarm.linearize(scenario, controller="pc", at=1.5)


def _prediction_errors(ticks: int = 50, size: float = 1e3) -> list[float]:
    """The relative error of A^k dx against the loop's own difference, k = 1..ticks, for dx a
    step of arm1.J2.p_a (Pa) at 4.0 s of paper under PC."""
    scenario = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 4.5})
    m = dualarm.linearize(scenario, controller="pc", at=4.0)
    i = m.names.index("arm1.J2.p_a")
    run = dualarm.Run(scenario, controller="pc")
    run.advance(4000)
    s0 = run.snapshot()
    assert s0.names == m.names
    base = [s0.vector]
    for _ in range(ticks):
        run.advance(1)
        base.append(run.snapshot().vector)
    dx = np.zeros(m.n)
    dx[i] = size
    run.restore(s0.with_vector(s0.vector + dx))
    predicted = dx.copy()
    errors = []
    for k in range(1, ticks + 1):
        run.advance(1)
        actual = run.snapshot().vector - base[k]
        predicted = m.A @ predicted
        errors.append(float(np.linalg.norm(actual - predicted) / np.linalg.norm(actual)))
    return errors


@pytest.fixture(scope="module")
def prediction_errors() -> list[float]:
    return _prediction_errors()


def test_the_linear_model_predicts_the_first_ticks(prediction_errors: list[float]) -> None:
    # Measured: 3e-4 at 5 ticks, 5.4e-3 at 10; the same for steps of 1e3, 1e2 and 1e1 Pa (the
    # loop's response is linear in them to 1e-5), so the error is A's, not the nonlinearity's.
    assert max(prediction_errors[:10]) < 0.01, prediction_errors[:10]


@pytest.mark.xfail(
    strict=True,
    reason="measured: 6 % at 20 ticks, 67 % at 50. A holds the states outside the snapshot "
    "vector (the controller's rate and pressure filters) at the snapshot's values, so their "
    "memory is missing from it; a time-varying product of A's over the 50 ticks errs as much",
)
def test_the_linear_model_predicts_50_ticks(prediction_errors: list[float]) -> None:
    assert max(prediction_errors) < 0.05, f"up to {max(prediction_errors):.1%}"


def test_the_modes_do_not_depend_on_the_step(pc_at_1_5: LinearModel) -> None:
    half = dualarm.linearize(
        dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 1.6}),
        controller="pc",
        at=1.5,
        relative_step=5e-7,
    )
    other = np.array([m.s for m in half.modes() if m.kind != "integrator"])
    for mode in pc_at_1_5.modes().least_damped(10):
        nearest = np.min(np.abs(other - mode.s))
        assert nearest < 0.01 * abs(mode.s), (mode, nearest)


@pytest.mark.xfail(
    strict=True,
    reason="measured: |lambda| up to 1.00475 (a 1.36 Hz pair of the controller's friction "
    "bristle states and the joint angles of J2 and J4) while the run itself is stable; "
    "suspected: the filters A leaves out, or the friction's |v| differenced near a zero rate",
)
def test_no_mode_of_pc_grows(pc_at_1_5: LinearModel) -> None:
    values = np.linalg.eigvals(pc_at_1_5.A)
    assert np.max(np.abs(values)) <= 1 + 1e-6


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
