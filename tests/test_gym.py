"""The Gymnasium environment (docs/gym.md): the checker, a zero residual against the plain run,
episodes ending cleanly, determinism, randomised resets, the vector environment."""

import importlib.metadata
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import dualarm  # noqa: E402
from dualarm import gym as dgym  # noqa: E402

#: A short episode: 20 steps of 10 ticks.
SHORT = {"trajectory.duration": 0.2}
#: Metrics that time the run rather than describe it.
TIMING = {"wall_s", "realtime_factor", "ticks_per_s", "run_wall_s"}


@pytest.mark.parametrize("action", ["residual", "valves"])
@pytest.mark.parametrize("observation", ["flat", "dict"])
def test_the_checker_passes(action, observation):
    env = dgym.CarryEnv(action=action, observation=observation, overrides=SHORT)
    with warnings.catch_warnings():
        # The observation's Box is unbounded (pressures, wrenches): the checker's hint about it.
        warnings.filterwarnings("ignore", message=".*infinity.*")
        check_env(env, skip_render_check=True)


def test_make_builds_the_registered_environment():
    env = gymnasium.make("dualarm/Carry-v0", action="valves", overrides=SHORT)
    assert isinstance(env.unwrapped, dgym.CarryEnv)
    assert env.action_space.shape == (14,)
    assert env.unwrapped.observation_names[:2] == ["arm1.J1.angle", "arm1.J1.rate"]
    assert len(env.unwrapped.observation_names) == env.observation_space.shape[0]


def test_a_fresh_interpreter_makes_it_without_importing_dualarm_first():
    code = (
        "import gymnasium; env = gymnasium.make('dualarm.gym:dualarm/Carry-v0'); "
        "print(env.action_space.shape)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "(14,)"


def test_importing_dualarm_after_gymnasium_registers_it_and_not_before():
    code = (
        "import sys, dualarm; print('gymnasium' in sys.modules); import gymnasium; "
        "print('dualarm/Carry-v0' in gymnasium.registry); import importlib; "
        "importlib.reload(dualarm); print('dualarm/Carry-v0' in gymnasium.registry)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    # dualarm alone leaves Gymnasium unimported; imported after it, it registers.
    assert out.stdout.split() == ["False", "False", "True"]


def test_the_entry_point_is_declared_where_dualarm_is_installed():
    try:
        dist = importlib.metadata.distribution("dualarm")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("dualarm runs from a source tree here, without package metadata")
    if Path(dist.locate_file("dualarm/__init__.py")).resolve() != Path(dualarm.__file__).resolve():
        pytest.skip("the dualarm imported is a source tree, not the installed package")
    (point,) = [p for p in dist.entry_points if p.group == "gymnasium.envs"]
    assert point.name == "dualarm"
    assert point.load() is dgym.register


def test_a_zero_residual_on_cmc_is_the_plain_run_bit_for_bit():
    env = dgym.CarryEnv(action="residual", controller="cmc")
    env.reset(seed=0)
    zero = np.zeros(14)
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, _ = env.step(zero)
        done = terminated or truncated
        steps += 1
    assert truncated and not terminated
    episode = env.unwrapped.result()
    plain = dualarm.Simulator("paper").run("cmc")
    assert steps == 1200 and episode.completed
    assert episode.arrays.keys() == plain.arrays.keys()
    for name, a in plain.arrays.items():
        # Bits, not values: -0.0 against +0.0 is a difference.
        assert a.tobytes() == episode.arrays[name].tobytes(), name
    for key, value in plain.summary.items():
        if key not in TIMING:
            assert episode.summary[key] == value, key
    assert episode.manifest()["environment"]["reward_weights"] == dgym.REWARD_WEIGHTS


def test_the_observation_is_what_the_controller_reads_and_the_truth_stays_in_info():
    env = dgym.CarryEnv(overrides=SHORT)
    obs, info = env.reset(seed=0)
    names = env.observation_names
    assert not any(n.startswith(("object.", "true_error", "internal_excess")) for n in names)
    for _ in range(5):
        obs, reward, _, _, info = env.step(np.zeros(14))
    r = env.result()
    last = {n: obs[i] for i, n in enumerate(names)}
    # The encoders, pressures and wrist readings of the next tick, as the log's true angles
    # of the last row are one tick older: the angles within what the arm moves in a tick.
    assert abs(last["arm1.J2.angle"] - r.arrays["joint_angles"][-1, 0, 1]) < 1e-3
    truth = dict(zip(env.truth_names, info["truth"], strict=True))
    error = np.array([last[f"error.position[{x}]"] for x in "xyz"])
    true_error = np.array([truth[f"true_error.position[{x}]"] for x in "xyz"])
    # Kinematics of the measured angles against the truth: within a millimetre on the paper.
    assert np.linalg.norm(error - true_error) < 1e-3
    w = dgym.REWARD_WEIGHTS
    terms = info["reward_terms"]
    expected = -(
        w["position"] * terms[0]
        + w["orientation"] * terms[1]
        + w["internal"] * terms[2]
        + w["command_change"] * terms[3]
    )
    assert reward == pytest.approx(expected, rel=1e-12)
    assert terms[0] == pytest.approx(np.sum(error**2), rel=1e-12)
    # A zero residual: the valves got the controller's commands, which the log shows.
    assert info["applied"].tobytes() == r.arrays["valve_commands"][-1].ravel().tobytes()


#: paper's supply pressure (Pa): the cylinders' default, which paper keeps.
SUPPLY = dualarm.CylinderParams().supply_pressure


def _supply_readings(extra: str, steps: int) -> np.ndarray:
    """The observation's supply reading at the reset and after each of `steps` zero residuals
    on 1 s of paper with the TOML `extra`, from the flat and the Dict form (which agree)."""
    scenario = dualarm.Scenario.from_toml(
        f'extends = "paper"\n[trajectory]\nduration = 1.0\n{extra}'
    )
    flat = dgym.CarryEnv(scenario)
    grouped = dgym.CarryEnv(scenario, observation="dict")
    at = flat.observation_names.index("supply.pressure")
    obs, _ = flat.reset(seed=0)
    d, _ = grouped.reset(seed=0)
    out = [obs[at]]
    assert d["supply_pressure"].shape == (1,) and d["supply_pressure"][0] == obs[at]
    for _ in range(steps):
        obs, *_ = flat.step(np.zeros(14))
        d, *_ = grouped.step(np.zeros(14))
        assert d["supply_pressure"][0] == obs[at]
        out.append(obs[at])
    return np.array(out)


def test_the_observation_holds_the_supply_transducer_s_reading():
    names = dgym.OBSERVATION_NAMES
    # After both arms' readings, before the path's desired pose.
    assert names[names.index("supply.pressure") + 1] == "desired.position[x]"
    assert len(names) == 102
    # Noise-free, the reading is the supply itself, bit for bit.
    assert set(_supply_readings("", 5)) == {SUPPLY}
    # A transducer of 0.1 bar noise and 3 bar bias: 101 readings of mean p_S + 3 bar (within
    # 4 standard errors, 4e3 Pa) and standard deviation 0.1 bar (within 20 %).
    noisy = _supply_readings("[sensors]\nsupply_noise = 1e4\nsupply_bias = 3e5\n", 100)
    assert abs(noisy.mean() - (SUPPLY + 3e5)) < 4e3
    assert np.std(noisy) == pytest.approx(1e4, rel=0.2)
    # Read every tick, not held: a supply drop to 150 bar from 0.2 s over 0.5 s shows in it.
    drop = _supply_readings(
        '[[faults]]\nkind = "supply_drop"\nstart = 0.2\nduration = 0.5\nsize = 1.5e7\n', 90
    )
    assert drop[20] == SUPPLY and drop[-1] == pytest.approx(1.5e7, rel=1e-12)


def test_a_random_valve_episode_ends_cleanly_with_a_reason():
    env = dgym.CarryEnv(action="valves", overrides={"trajectory.duration": 3.0})
    env.reset(seed=1)
    env.action_space.seed(1)
    for _ in range(400):
        action = env.action_space.sample()
        _, reward, terminated, truncated, info = env.step(action)
        assert np.isfinite(reward)
        # Held over the step: the valves got the action, not the controller's commands.
        assert info["applied"].tobytes() == action.tobytes()
        if terminated or truncated:
            break
    assert terminated or truncated
    if terminated:
        assert isinstance(info["termination"], str) and info["termination"]
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(14))


def _episode(env, seed, options, actions):
    obs, info = env.reset(seed=seed, options=options)
    out = [obs]
    for a in actions:
        obs, *_ = env.step(a)
        out.append(obs)
    return np.array(out), info


def test_same_seed_same_episode_and_other_seeds_other_objects():
    actions = np.random.default_rng(0).uniform(-0.2, 0.2, (5, 14))
    options = {"randomize": True}
    a, info_a = _episode(dgym.CarryEnv(overrides=SHORT), 7, options, actions)
    b, info_b = _episode(dgym.CarryEnv(overrides=SHORT), 7, options, actions)
    c, info_c = _episode(dgym.CarryEnv(overrides=SHORT), 8, options, actions)
    assert a.tobytes() == b.tobytes()
    assert info_a["randomized"] == info_b["randomized"]
    assert info_a["randomized"]["object.mass"] != info_c["randomized"]["object.mass"]
    assert set(info_a["randomized"]) >= {"object.mass", "sensors.seed", "fault"}
    # Other objects: the scenario's mass moved within its declared ±10 %.
    base = 402.726
    for info in (info_a, info_c):
        assert 0.9 * base <= info["randomized"]["object.mass"] <= 1.1 * base
    assert a.tobytes() != c.tobytes()


def test_a_reset_without_randomisation_restores_the_start():
    env = dgym.CarryEnv(overrides=SHORT)
    first, _ = env.reset(seed=0)
    for _ in range(3):
        env.step(np.full(14, 0.1))
    env.reset(options={"randomize": ["object_mass"]})
    again, info = env.reset()
    assert info["randomized"] == {}
    assert again.tobytes() == first.tobytes()
    assert env.result().arrays["time"].size == 0


def test_bad_input_names_the_field():
    with pytest.raises(ValueError, match="^action"):
        dgym.CarryEnv(action="torques")
    with pytest.raises(ValueError, match="^observation"):
        dgym.CarryEnv(observation="image")
    with pytest.raises(ValueError, match="^reward_weights"):
        dgym.CarryEnv(reward_weights={"speed": 1.0})
    with pytest.raises(ValueError, match="^ticks_per_step"):
        dgym.CarryEnv(ticks_per_step=0)
    with pytest.raises(ValueError, match="^residual_bound"):
        dgym.CarryEnv(residual_bound=-1.0)
    env = dgym.CarryEnv(overrides=SHORT)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="^action"):
        env.step(np.zeros(13))
    with pytest.raises(ValueError, match="^action"):
        env.step(np.full(14, np.nan))
    with pytest.raises(ValueError, match="options.randomize"):
        env.reset(options={"randomize": ["gravity"]})


def test_render_draws_the_animation_frame():
    pytest.importorskip("matplotlib")
    env = dgym.CarryEnv(overrides=SHORT, render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.zeros(14))
    image = env.render()
    assert image.ndim == 3 and image.shape[2] == 3 and image.dtype == np.uint8
    # Not a blank canvas: the arms are drawn in colour.
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50


@pytest.mark.parametrize("threads", [1, 2])
def test_the_vector_environment_is_n_single_ones_bit_for_bit(threads):
    n, steps = 3, 6
    options = {"randomize": ["object_mass", "sensor_seed"]}
    vec = gymnasium.make_vec(
        "dualarm/Carry-v0",
        num_envs=n,
        vectorization_mode="vector_entry_point",
        overrides=SHORT,
        threads=threads,
    )
    assert vec.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    actions = np.random.default_rng(2).uniform(-0.2, 0.2, (steps, n, 14))
    obs, _ = vec.reset(seed=10, options=options)
    vec_obs, vec_rewards = [obs], []
    for a in actions:
        obs, reward, *_ = vec.step(a)
        vec_obs.append(obs)
        vec_rewards.append(reward)
    for i in range(n):
        single, _ = _episode(dgym.CarryEnv(overrides=SHORT), 10 + i, options, actions[:, i])
        assert single.tobytes() == np.array(vec_obs)[:, i].tobytes()
    env = dgym.CarryEnv(overrides=SHORT)
    env.reset(seed=10, options=options)
    rewards = [env.step(a)[1] for a in actions[:, 0]]
    assert rewards == [r[0] for r in vec_rewards]


def test_the_vector_environment_resets_on_the_step_after_an_episode_ends():
    vec = dgym.CarryVectorEnv(num_envs=2, overrides={"trajectory.duration": 0.03})
    first, _ = vec.reset(seed=0)
    zero = np.zeros((2, 14))
    ends = []
    for _ in range(3):
        _, _, terminated, truncated, _ = vec.step(zero)
        ends.append(truncated.copy())
    # 30 ticks: three steps, the third truncated.
    assert [e.tolist() for e in ends] == [[False, False], [False, False], [True, True]]
    obs, reward, terminated, truncated, _ = vec.step(zero)
    assert obs.tobytes() == first.tobytes()
    assert reward.tolist() == [0.0, 0.0] and not terminated.any() and not truncated.any()
    obs, *_ = vec.step(zero)
    assert obs.tobytes() != first.tobytes()


def test_the_autoreset_draws_anew_with_the_last_resets_options():
    vec = dgym.CarryVectorEnv(num_envs=1, overrides={"trajectory.duration": 0.01})
    vec.reset(seed=0, options={"randomize": ["object_mass"]})
    drawn = vec.envs[0]._drawn["object.mass"]
    vec.step(np.zeros((1, 14)))
    vec.step(np.zeros((1, 14)))
    assert vec.envs[0]._drawn["object.mass"] != drawn
    with pytest.raises(ValueError, match="^actions"):
        vec.step(np.zeros((3, 14)))


def test_run_holds_and_offsets_the_valves_and_releases_them():
    short = dualarm.Scenario.load("paper").with_overrides(SHORT)
    held, plain = dualarm.Run(short), dualarm.Run(short)
    held.hold_valves(np.full(14, 0.5))
    held.advance(5)
    plain.advance(5)
    # Half open everywhere: the J2 valves drive their cylinders, unlike CMC's hold at rest.
    moved = held.result().arrays["joint_angles"][-1] - plain.result().arrays["joint_angles"][-1]
    assert np.abs(moved).max() > 1e-6
    held.release_valves()
    with pytest.raises(ValueError, match="14"):
        held.set_residual(np.zeros(3))
