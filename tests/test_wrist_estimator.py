"""The wrist-sensor estimator (controller.object.estimator = "wrist", docs/theory.md §5.8) on
paper under CMC: it weighs the object in the hold and keeps the mass within its bounds, with
noisy sensors, from poor guesses, and places an offset centre of mass across gravity."""

from __future__ import annotations

import numpy as np
import pytest

import dualarm

TRUE_MASS = 402.726
WRIST = {"controller.object.estimator": "wrist"}


def _run(overrides: dict[str, object]) -> dict[str, np.ndarray]:
    scenario = dualarm.Scenario.load("paper").with_overrides({**WRIST, **overrides})
    return dualarm.Simulator(scenario).run(controller="cmc").arrays


def _at(a: dict[str, np.ndarray], name: str, t: float) -> np.ndarray:
    """The entry of the last tick at or before `t`."""
    return a[name][np.searchsorted(a["time"], t, side="right") - 1]


@pytest.fixture(scope="module")
def paper() -> dict[str, np.ndarray]:
    return _run({})


def test_the_mass_is_weighed_in_the_hold_and_kept(paper: dict[str, np.ndarray]) -> None:
    # Measured: -0.20 % at 2 s, -0.14 % at 12 s, at most 0.94 % off from 2 s on.
    m = paper["mass_estimate"].ravel()
    error = (m - TRUE_MASS) / TRUE_MASS
    assert abs(_at(paper, "mass_estimate", 2.0) / TRUE_MASS - 1) < 0.005
    assert abs(m[-1] / TRUE_MASS - 1) < 0.005
    assert np.max(np.abs(error[paper["time"] >= 2.0])) < 0.01


def test_noisy_wrist_sensors_keep_the_mass_within_one_percent() -> None:
    # Measured: -0.18 % at 12 s with 20 N and 5 N·m of noise.
    a = _run({"sensors.force_noise": 20.0, "sensors.torque_noise": 5.0})
    assert abs(a["mass_estimate"].ravel()[-1] / TRUE_MASS - 1) < 0.01


@pytest.mark.parametrize("guess", [0.5, 1.5])
def test_a_poor_guess_converges(guess: float) -> None:
    # Measured: -0.36 % / +0.15 % at 2 s, -0.13 % / -0.15 % at 12 s.
    a = _run({"controller.object_initial.mass": guess * TRUE_MASS})
    assert abs(_at(a, "mass_estimate", 2.0) / TRUE_MASS - 1) < 0.005
    assert abs(a["mass_estimate"].ravel()[-1] / TRUE_MASS - 1) < 0.005


def test_the_centre_of_mass_across_gravity_is_found() -> None:
    # Measured: (29.9, -0.7) mm at 2 s and (30.0, -2.5) mm at 12 s for the true (30, 0); its
    # height, along gravity, only the path's accelerations reveal: 0.2 mm and 0.7 mm for 20 mm.
    a = _run({"object.com": [0.03, 0.0, 0.02]})
    for t in (2.0, 12.0):
        theta = _at(a, "object_estimates", t)
        com = theta[1:4] / theta[0]
        assert abs(com[0] - 0.03) < 0.005 and abs(com[1]) < 0.005, (t, com)


def test_the_paper_estimator_is_the_default_and_a_wrong_name_is_refused() -> None:
    paper = dualarm.Scenario.load("paper")
    same = paper.with_overrides({"controller.object.estimator": "paper"})
    a = dualarm.Simulator(paper.with_overrides({"trajectory.duration": 0.5})).run(controller="cmc")
    b = dualarm.Simulator(same.with_overrides({"trajectory.duration": 0.5})).run(controller="cmc")
    assert np.array_equal(a.arrays["mass_estimate"], b.arrays["mass_estimate"])
    with pytest.raises(ValueError, match="estimator"):
        paper.with_overrides({"controller.object.estimator": "scale"})


def test_a_run_with_it_restores_bit_for_bit() -> None:
    scenario = dualarm.Scenario.load("paper").with_overrides({**WRIST, "trajectory.duration": 1.2})
    run = dualarm.Run(scenario, controller="cmc")
    run.advance(600)
    snap = run.snapshot()
    assert any(n.startswith("cmc.wrist.regressor[") for n in snap.names)
    run.advance(600)
    whole = run.result().arrays["mass_estimate"].copy()
    run.restore(snap)
    run.advance(600)
    assert np.array_equal(run.result().arrays["mass_estimate"], whole)


def test_a_bias_on_the_weights_axis_costs_at_most_its_weight() -> None:
    # 50 N on arm 1's wrist force x ({T1}'s x carries the weight on paper) from 1 s to the end:
    # the estimate may be off by 50 N / g of mass, plus the 0.5 % the clean sensors allow.
    scenario = dualarm.Scenario.from_toml(
        'extends = "paper"\n[controller.object]\nestimator = "wrist"\n'
        '[[faults]]\nkind = "wrist_bias"\nstart = 1.0\nduration = 11.0\narm = 1\n'
        'size = 50.0\naxis = "x"\n'
    )
    a = dualarm.Simulator(scenario).run(controller="cmc").arrays
    assert a["time"][-1] > 11.99
    error = np.abs(a["mass_estimate"] - TRUE_MASS)[a["time"] >= 2.0]
    assert np.max(error) < 50.0 / 9.81 + 0.005 * TRUE_MASS, np.max(error)
