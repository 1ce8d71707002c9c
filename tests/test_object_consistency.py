"""θ̂_O stays a physically consistent body at every tick: a positive mass, the inertia
about the centre of mass positive definite and within the triangle inequalities, the centre of mass
within controller.object.com_bound_m of {O}; checked in NumPy from the 13 logged parameters, under
both estimators, for the shipped gains, a tenth of ρ_O and guesses of 50 % and 150 %, and with
ρ_O × 10 under the consistent projection (docs/theory.md §5.9)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest

import dualarm

TRUE_MASS = 402.726
COM_BOUND = 0.1  # paper's controller.object.com_bound_m


def inconsistent(theta: npt.NDArray[np.float64]) -> dict[str, int]:
    """How many rows of θ (ticks × 13: m, m r, m r², the products m r_i r_j − I_ij, I_xx, I_yy,
    I_zz) are not a body, by reason."""
    m = theta[:, 0]
    r = theta[:, 1:4] / m[:, None]
    ixy = m * r[:, 0] * r[:, 1] - theta[:, 7]
    ixz = m * r[:, 0] * r[:, 2] - theta[:, 8]
    iyz = m * r[:, 1] * r[:, 2] - theta[:, 9]
    inertia = np.stack(
        [
            np.stack([theta[:, 10], ixy, ixz], -1),
            np.stack([ixy, theta[:, 11], iyz], -1),
            np.stack([ixz, iyz, theta[:, 12]], -1),
        ],
        -2,
    )
    principal = np.linalg.eigvalsh(inertia)
    return {
        "mass": int(np.sum(m <= 0)),
        "inertia not positive definite": int(np.sum(principal[:, 0] <= 0)),
        "triangle inequality": int(np.sum(principal[:, 0] + principal[:, 1] < principal[:, 2])),
        "centre of mass": int(np.sum(np.any(np.abs(r) > COM_BOUND, axis=1))),
    }


def test_the_check_finds_each_kind_of_inconsistency() -> None:
    body = np.zeros((1, 13))
    body[0, [0, 10, 11, 12]] = [100.0, 2.0, 3.0, 4.0]
    assert sum(inconsistent(body).values()) == 0
    for column, value, reason in [
        (0, -1.0, "mass"),
        (10, -2.0, "inertia not positive definite"),
        (12, 6.0, "triangle inequality"),
        (1, 100.0 * 0.2, "centre of mass"),
    ]:
        bad = body.copy()
        bad[0, column] = value
        assert inconsistent(bad)[reason] == 1, reason


CASES = {
    "paper": {},
    "paper, rho_O x 0.1": {"controller.object.adaptation_gain": [10.0] * 13},
    "paper, guess 50 %": {"controller.object_initial.mass": 0.5 * TRUE_MASS},
    "paper, guess 150 %": {"controller.object_initial.mass": 1.5 * TRUE_MASS},
    "wrist": {"controller.object.estimator": "wrist"},
    "wrist, rho_O x 0.1": {
        "controller.object.estimator": "wrist",
        "controller.object.adaptation_gain": [10.0] * 13,
    },
    "wrist, guess 50 %": {
        "controller.object.estimator": "wrist",
        "controller.object_initial.mass": 0.5 * TRUE_MASS,
    },
    "wrist, guess 150 %": {
        "controller.object.estimator": "wrist",
        "controller.object_initial.mass": 1.5 * TRUE_MASS,
    },
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_estimate_is_a_body_at_every_tick(case: str) -> None:
    scenario = dualarm.Scenario.load("paper").with_overrides(CASES[case])
    a = dualarm.Simulator(scenario).run(controller="cmc").arrays
    assert a["time"][-1] > 11.99
    assert inconsistent(a["object_estimates"]) == dict.fromkeys(
        [
            "mass",
            "inertia not positive definite",
            "triangle inequality",
            "centre of mass",
        ],
        0,
    )


def ten_times_rho_o(estimator: str, projection: str) -> dualarm.Result:
    scenario = dualarm.Scenario.load("paper").with_overrides(
        {
            "controller.object.estimator": estimator,
            "controller.object.adaptation_gain": [1000.0] * 13,
            "controller.object.projection": projection,
        }
    )
    return dualarm.Simulator(scenario).run(controller="cmc", raise_on_error=False)


@pytest.mark.parametrize("estimator", ["paper", "wrist"])
def test_the_consistent_projection_keeps_a_body_where_the_box_does_not(estimator: str) -> None:
    box = ten_times_rho_o(estimator, "box").arrays["object_estimates"]
    assert inconsistent(box)["inertia not positive definite"] > 500
    consistent = ten_times_rho_o(estimator, "consistent").arrays["object_estimates"]
    assert sum(inconsistent(consistent).values()) == 0


def test_the_consistent_projection_leaves_a_run_that_stays_a_body_bit_for_bit() -> None:
    scenario = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 3.0})
    box = dualarm.Simulator(scenario).run(controller="cmc").arrays
    consistent = dualarm.Simulator(
        scenario.with_overrides({"controller.object.projection": "consistent"})
    ).run(controller="cmc")
    assert consistent.scenario.to_toml() != scenario.to_toml()
    for name, values in consistent.arrays.items():
        np.testing.assert_array_equal(values, box[name], err_msg=name)


@pytest.mark.xfail(
    strict=True,
    reason="measured: with rho_O x 10 the run stops at 3.59 s with the box (paper's estimator; "
    "3.60 s with the wrist's), at 5.36 s (4.62 s) with the consistent projection, the mass on "
    "its upper bound (1288.7 kg), on a non-finite valve command. With the arms' inertia "
    "adaptation frozen the same gains run to 12 s: the object's and the arms' integrators share "
    "one error (docs/results.md, the paper's estimator as good as it gets here)",
)
@pytest.mark.parametrize("estimator", ["paper", "wrist"])
def test_ten_times_rho_o_runs_to_the_end(estimator: str) -> None:
    r = ten_times_rho_o(estimator, "consistent")
    assert r.arrays["time"][-1] > 11.99
