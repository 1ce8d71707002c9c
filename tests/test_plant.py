"""The dual-arm environment from Python: sensors, the wrench sign, state round trips, errors."""

import numpy as np
import pytest

import dualarm

MASS = 402.726
G = 9.81


@pytest.fixture(scope="module")
def scenario():
    return dualarm.Scenario.load("paper")


def test_the_wrists_push_the_held_object_up_with_half_its_weight_each(scenario):
    plant = dualarm.Plant(scenario)
    m = plant.measurements()
    assert m["q"].shape == (2, 7) and m["strokes"].shape == (2, 7)
    assert m["pressures"].shape == (2, 7, 2) and m["wrist"].shape == (2, 6)
    # One transducer for the machine: paper's supply (the cylinders' default), noise-free.
    assert m["supply"] == dualarm.CylinderParams().supply_pressure == 190e5
    # ^{Ti}F is the wrench arm i applies to the object, in {Ti} axes: rotate it to the world.
    grasp = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # {T1} in {O} = world
    mirror = np.diag([-1.0, 1.0, 1.0])
    for i, r in enumerate([grasp, mirror @ grasp @ mirror]):
        force_world = r @ m["wrist"][i, :3]
        np.testing.assert_allclose(force_world, [0.0, 0.0, MASS * G / 2], atol=1e-6)
        np.testing.assert_allclose(m["wrist"][i, 3:], 0.0, atol=1e-6)


def test_closed_valves_hold_the_object(scenario):
    plant = dualarm.Plant(scenario)
    before = plant.get_state()
    plant.step(np.zeros((2, 7)), duration=0.2)
    after = plant.get_state()
    assert plant.time == pytest.approx(0.2)
    # Only the internal leakage (1e-16 m³/(s·Pa)) lets the loaded cylinders sag.
    assert np.abs(after["object_position"] - before["object_position"]).max() < 1e-5


def test_state_round_trip_reproduces_the_run(scenario):
    plant = dualarm.Plant(scenario)
    start = plant.get_state()
    commands = np.zeros((2, 7))
    commands[0, 3], commands[1, 3] = 0.05, -0.05
    plant.step(commands, duration=0.05)
    first = plant.get_state()
    plant.set_state(start)
    plant.step(commands, duration=0.05)
    again = plant.get_state()
    for key in ("q", "qd", "actuators", "object_position", "object_twist"):
        np.testing.assert_array_equal(first[key], again[key], err_msg=key)
    assert np.abs(first["q"] - start["q"]).max() > 1e-4, "the valves moved the arms"


@pytest.mark.parametrize(
    ("commands", "duration", "field"),
    [
        (np.zeros((2, 6)), None, "commands"),
        (np.full((2, 7), np.nan), None, "commands"),
        (np.zeros((2, 7)), 0.0, "duration"),
        (np.zeros((2, 7)), 1.5e-3, "duration"),
    ],
)
def test_bad_step_arguments_name_the_argument(scenario, commands, duration, field):
    plant = dualarm.Plant(scenario)
    with pytest.raises(ValueError, match=rf"^{field}"):
        plant.step(commands, duration=duration)


def test_set_state_checks_shapes(scenario):
    plant = dualarm.Plant(scenario)
    state = plant.get_state()
    state["q"] = np.zeros((2, 6))
    with pytest.raises(ValueError, match="^q: needs shape"):
        plant.set_state(state)


def test_sensor_noise_is_seeded_and_has_the_configured_spread():
    noisy = dualarm.Scenario.from_toml(
        'extends = "paper"\n[sensors]\nseed = 7\nencoder_noise = 1e-4\npressure_noise = 2e4\n'
        "encoder_bias = 0.0\nstroke_noise = 0.0\nstroke_bias = 0.0\npressure_bias = 5e3\n"
        "force_noise = 2.0\nforce_bias = 0.0\ntorque_noise = 0.0\ntorque_bias = 0.0\n"
    )
    ideal = dualarm.Plant(dualarm.Scenario.load("paper")).measurements()
    runs = []
    for _ in range(2):
        plant = dualarm.Plant(noisy)
        samples = []
        for _ in range(200):
            plant.step(np.zeros((2, 7)))
            samples.append(plant.measurements())
        runs.append(samples)
    q = np.array([s["q"] for s in runs[0]])
    p = np.array([s["pressures"] for s in runs[0]])
    np.testing.assert_array_equal(
        q, np.array([s["q"] for s in runs[1]]), "the seed fixes the noise"
    )
    assert np.std(q - q.mean(axis=0)) == pytest.approx(1e-4, rel=0.1)
    assert np.mean(p - ideal["pressures"]) == pytest.approx(5e3, rel=0.1)
    assert np.std(np.array([s["wrist"][:, :3] for s in runs[0]]), axis=0).mean() == pytest.approx(
        2.0, rel=0.15
    )


def test_the_supply_reading_carries_its_transducer_s_noise_and_bias():
    noisy = dualarm.Scenario.load("paper").with_overrides(
        {"sensors.seed": 3, "sensors.supply_noise": 1e5, "sensors.supply_bias": -2e5}
    )
    plant = dualarm.Plant(noisy)
    readings = []
    for _ in range(400):
        plant.step(np.zeros((2, 7)))
        readings.append(plant.measurements()["supply"])
    p = np.array(readings)
    # 400 readings of 1 bar noise: the mean within 4 standard errors (2e4 Pa) of p_S − 2 bar.
    assert abs(p.mean() - (190e5 - 2e5)) < 2e4
    assert np.std(p) == pytest.approx(1e5, rel=0.15)
