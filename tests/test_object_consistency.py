"""θ̂_O stays a physically consistent body at every tick: a positive mass, the inertia
about the centre of mass positive definite and within the triangle inequalities, the centre of mass
within controller.object.com_bound_m of {O}; checked in NumPy from the 13 logged parameters, under
both estimators, for the shipped gains, a tenth of ρ_O and guesses of 50 % and 150 %."""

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


@pytest.mark.xfail(
    strict=True,
    reason="measured: with rho_O x 10 the run stops at 3.59 s (paper's estimator; 3.60 s with "
    "the wrist's) on a non-finite valve command, the mass on its upper bound (1288.7 kg), the "
    "inertia not positive definite at 1513 ticks and the centre of mass up to 1.6 m off: the "
    "hold's ring grows (docs/results.md, the hold's modes); the per-parameter projection "
    "cannot keep a body",
)
@pytest.mark.parametrize("estimator", ["paper", "wrist"])
def test_ten_times_rho_o_keeps_a_body(estimator: str) -> None:
    scenario = dualarm.Scenario.load("paper").with_overrides(
        {
            "controller.object.estimator": estimator,
            "controller.object.adaptation_gain": [1000.0] * 13,
        }
    )
    r = dualarm.Simulator(scenario).run(controller="cmc", raise_on_error=False)
    assert r.arrays["time"][-1] > 11.99
    assert sum(inconsistent(r.arrays["object_estimates"]).values()) == 0
