"""A Gymnasium environment on the hydraulic dual arm: learn from the valves up, or a residual on
top of the paper's controllers (docs/gym.md).

``gymnasium.make("dualarm/Carry-v0", action="residual")`` once ``dualarm`` is imported (or
``gymnasium.make("dualarm.gym:dualarm/Carry-v0")`` with no import first): Gymnasium ≥ 1.0 no
longer loads the ``gymnasium.envs`` entry-point group, so importing :mod:`dualarm` registers the
environment where Gymnasium is already imported, and importing this module always does.

One step is ``ticks_per_step`` control periods of the closed loop, run in Rust
(``dualarm._core.AgentSpec``): the observation, the reward and the termination come from there.
The Python layer adds the spaces, the resets and the episode's :class:`~dualarm.Result`.
"""

from __future__ import annotations

import time
import tomllib
from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

from dualarm._core import AgentSpec, Scenario, agent_names, fault_cases
from dualarm.simulation import Result, Run

ENV_ID = "dualarm/Carry-v0"
#: The residual's default bound: a fifth of a valve's full opening.
RESIDUAL_BOUND = 0.2
#: The reward's default weights: −(w_p‖e_p‖² + w_o‖e_o‖² + w_f‖η − η_opt‖² + w_u‖u − u_prev‖²),
#: e_p in m and e_o in rad from the measured angles' kinematics, η − η_opt in N and N·m from the
#: measured wrist wrenches, u the applied valve commands. A weighted term is 1 at an error of
#: 1 cm, of 1.8°, an excess of 100 N, or one valve's command moved by 1 (half its range).
REWARD_WEIGHTS: dict[str, float] = {
    "position": 1e4,  # 1/m²
    "orientation": 1e3,  # 1/rad²
    "internal": 1e-4,  # 1/N² (moments' entries in N·m alike)
    "command_change": 1.0,  # per squared valve command
}
#: The episode terminates past these, on the truth.
MAX_POSITION_ERROR = 0.25  # m
MAX_INTERNAL_FORCE = 20_000.0  # N
#: What ``reset(options={"randomize": ...})`` may draw, and from where (uniform):
#: factors on the scenario's value, offsets in m, a sensor seed, or a fault of ``dualarm
#: faults``' list.
RANDOMIZATION: dict[str, str] = {
    "object_mass": "object.mass × U(0.9, 1.1)",
    "object_com": "object.com + U(−0.05, 0.05) m per axis",
    "initial_guess": "controller.object_initial.mass × U(0.8, 1.2)",
    "sensor_seed": "sensors.seed = an integer from 0 to 2³¹",
    "path_centre": "trajectory.centre + U(−0.05, 0.05) m per axis",
    "path_radius": "trajectory.radius × U(0.8, 1.2)",
    "fault": "one [[faults]] entry of dualarm.faults' fault_cases(), uniformly",
}
ACTIONS = ("residual", "valves")
OBSERVATIONS = ("flat", "dict")
CONTROLLERS = ("cmc", "pc", "pc-adaptive")
VALVES = 14

OBSERVATION_NAMES, TRUTH_NAMES = agent_names()


def _groups() -> dict[str, tuple[np.ndarray, tuple[int, ...]]]:
    """The Dict observation's entries: each a group of the flat vector's indices and its shape
    (arms first, then joints)."""
    where = {n: i for i, n in enumerate(OBSERVATION_NAMES)}
    out: dict[str, tuple[np.ndarray, tuple[int, ...]]] = {}
    for key, entry in (
        ("joint_angles", "angle"),
        ("joint_rates", "rate"),
        ("strokes", "stroke"),
    ):
        idx = [where[f"arm{a}.J{j}.{entry}"] for a in (1, 2) for j in range(1, 8)]
        out[key] = (np.array(idx), (2, 7))
    idx = [where[f"arm{a}.J{j}.{p}"] for a in (1, 2) for j in range(1, 8) for p in ("p_a", "p_b")]
    out["pressures"] = (np.array(idx), (2, 7, 2))
    idx = [
        where[f"arm{a}.wrist.{part}[{x}]"]
        for a in (1, 2)
        for part in ("force", "moment")
        for x in "xyz"
    ]
    out["wrist_wrenches"] = (np.array(idx), (2, 6))
    out["supply_pressure"] = (np.array([where["supply.pressure"]]), (1,))
    for key, prefix in (
        ("desired_position", "desired.position"),
        ("desired_quaternion", "desired.quaternion"),
        ("desired_velocity", "desired.velocity"),
        ("desired_angular_velocity", "desired.angular_velocity"),
        ("position_error", "error.position"),
        ("orientation_error", "error.orientation"),
    ):
        idx = [i for n, i in where.items() if n.startswith(prefix + "[")]
        out[key] = (np.array(idx), (len(idx),))
    return out


GROUPS = _groups()


def _unbounded(shape: tuple[int, ...]) -> spaces.Box:
    """A float64 Box without bounds: pressures, wrenches and rates have no declared range."""
    return spaces.Box(-np.inf, np.inf, shape, np.float64)


def _choice(options: Sequence[str], value: str, field: str) -> str:
    if value not in options:
        raise ValueError(f"{field}: must be one of {', '.join(map(repr, options))}, got {value!r}")
    return value


def _randomized(
    scenario: Scenario, draw: Sequence[str], rng: np.random.Generator
) -> tuple[Scenario, dict[str, object]]:
    """`scenario` with the entries of `draw` drawn from :data:`RANDOMIZATION`'s ranges by
    `rng`, and what was drawn."""
    spec = tomllib.loads(scenario.to_toml())
    overrides: dict[str, object] = {}
    for name in draw:
        if name == "object_mass":
            overrides["object.mass"] = spec["object"]["mass"] * rng.uniform(0.9, 1.1)
        elif name == "object_com":
            com = np.asarray(spec["object"].get("com", [0.0, 0.0, 0.0]), dtype=float)
            overrides["object.com"] = (com + rng.uniform(-0.05, 0.05, 3)).tolist()
        elif name == "initial_guess":
            mass = spec["controller"]["object_initial"]["mass"]
            overrides["controller.object_initial.mass"] = mass * rng.uniform(0.8, 1.2)
        elif name == "sensor_seed":
            overrides["sensors.seed"] = int(rng.integers(0, 2**31))
        elif name == "path_centre":
            centre = np.asarray(spec["trajectory"]["centre"], dtype=float)
            overrides["trajectory.centre"] = (centre + rng.uniform(-0.05, 0.05, 3)).tolist()
        elif name == "path_radius":
            overrides["trajectory.radius"] = spec["trajectory"]["radius"] * rng.uniform(0.8, 1.2)
        elif name != "fault":
            raise ValueError(
                f"options.randomize: unknown entry {name!r}; one of {', '.join(RANDOMIZATION)}"
            )
    out = scenario.with_overrides(overrides) if overrides else scenario
    drawn = dict(overrides)
    if "fault" in draw:
        cases = fault_cases()
        name, entry = cases[int(rng.integers(len(cases)))]
        out = Scenario.from_toml(out.to_toml() + f"\n[[faults]]\n{entry}\n")
        drawn["fault"] = name
    return out, drawn


class CarryEnv(gymnasium.Env):
    """The dual arm carrying its object along the scenario's path (``dualarm/Carry-v0``).

    - ``action="residual"``: Box(−r, r, (14,)) added to `controller`'s valve commands before the
      valves' clip (r = `residual_bound`), held over the step; an exact zero leaves a command
      bit for bit as the controller gave it. ``action="valves"``: Box(−1, 1, (14,)), the valve
      commands themselves, held over the step (the controller's are discarded). Arm-major:
      arm 1 (left) J1…J7, then arm 2.
    - Observation: :data:`OBSERVATION_NAMES` (``env.unwrapped.observation_names``) as a flat
      Box, or with ``observation="dict"`` a Dict of the groups of :data:`GROUPS`. The truth is
      in ``info["truth"]``, named by :data:`TRUTH_NAMES`.
    - Reward: see :data:`REWARD_WEIGHTS` (`reward_weights` overrides entries); its unweighted
      terms are in ``info["reward_terms"]``. The valve commands the step's last tick applied
      are ``info["applied"]``: the episode's log (:meth:`result`) shows the controller's.
    - ``terminated`` when the loop's watch stops the run or the truth passes
      `max_position_error` (m) or `max_internal_force` (N), the reason in
      ``info["termination"]``; ``truncated`` at the scenario's duration.
    - ``reset(seed=, options={"randomize": [...] or True})``: nothing randomised restores the
      snapshot taken at the start; a randomised reset rebuilds the run from the scenario with
      the entries drawn (:data:`RANDOMIZATION`), reported in ``info["randomized"]``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(
        self,
        scenario: Scenario | str = "paper",
        action: str = "residual",
        controller: str = "cmc",
        overrides: dict[str, object] | None = None,
        ticks_per_step: int = 10,
        residual_bound: float = RESIDUAL_BOUND,
        observation: str = "flat",
        reward_weights: dict[str, float] | None = None,
        max_position_error: float = MAX_POSITION_ERROR,
        max_internal_force: float = MAX_INTERNAL_FORCE,
        render_mode: str | None = None,
    ) -> None:
        self.action_mode = _choice(ACTIONS, action, "action")
        self.observation_form = _choice(OBSERVATIONS, observation, "observation")
        self.controller = _choice(CONTROLLERS, controller, "controller")
        if render_mode is not None:
            _choice(self.metadata["render_modes"], render_mode, "render_mode")
        self.render_mode = render_mode
        weights = dict(REWARD_WEIGHTS)
        for key, value in (reward_weights or {}).items():
            _choice(tuple(REWARD_WEIGHTS), key, "reward_weights")
            weights[key] = float(value)
        if not isinstance(ticks_per_step, int) or isinstance(ticks_per_step, bool):
            raise ValueError(f"ticks_per_step: must be an integer, got {ticks_per_step!r}")
        self.spec_core = AgentSpec(
            self.action_mode,
            ticks_per_step,
            float(residual_bound),
            [weights[k] for k in REWARD_WEIGHTS],
            float(max_position_error),
            float(max_internal_force),
        )
        base = Scenario.load(scenario) if isinstance(scenario, str) else scenario
        self.scenario = base.with_overrides(overrides) if overrides else base
        #: What the episode's Result records of this environment (its manifest's environment).
        self.settings: dict[str, object] = {
            "id": ENV_ID,
            "action": self.action_mode,
            "ticks_per_step": ticks_per_step,
            "residual_bound": float(residual_bound),
            "reward_weights": weights,
            "max_position_error_m": float(max_position_error),
            "max_internal_force_n": float(max_internal_force),
            "overrides": dict(overrides or {}),
        }
        self.observation_names: list[str] = list(OBSERVATION_NAMES)
        self.truth_names: list[str] = list(TRUTH_NAMES)
        self.ticks_per_step = ticks_per_step
        bound = residual_bound if self.action_mode == "residual" else 1.0
        self.action_space = spaces.Box(-bound, bound, (VALVES,), np.float64)
        flat = _unbounded((len(self.observation_names),))
        groups = {k: _unbounded(shape) for k, (_, shape) in GROUPS.items()}
        self.observation_space: spaces.Space = (
            flat if self.observation_form == "flat" else spaces.Dict(groups)
        )
        self._base = Run(self.scenario, self.controller)
        self._start = self._base.snapshot()
        self._run = self._base
        self._previous = np.zeros(VALVES)
        self._drawn: dict[str, object] = {}
        self._done = False

    def _observe(self, flat: np.ndarray) -> np.ndarray | dict[str, np.ndarray]:
        if self.observation_form == "flat":
            return flat
        return {k: flat[idx].reshape(shape) for k, (idx, shape) in GROUPS.items()}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray | dict[str, np.ndarray], dict[str, Any]]:
        super().reset(seed=seed)
        options = dict(options or {})
        draw = options.pop("randomize", None)
        if options:
            raise ValueError(f"options: unknown entry {next(iter(options))!r}; takes 'randomize'")
        if draw is True:
            draw = list(RANDOMIZATION)
        begin = time.perf_counter()
        if draw:
            if isinstance(draw, str):
                draw = [draw]
            scenario, self._drawn = _randomized(self.scenario, list(draw), self.np_random)
            self._run = Run(scenario, self.controller)
        else:
            self._drawn = {}
            self._run = self._base
            self._run.restore(self._start)
        self._previous = np.zeros(VALVES)
        self._done = False
        observation, truth, _, _ = self._run._loop.agent_view()
        info = {
            "truth": truth,
            "randomized": self._drawn,
            "reset_s": time.perf_counter() - begin,
        }
        return self._observe(observation), info

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray | dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        if self._done:
            raise RuntimeError("step: the episode has ended (terminated or truncated); reset it")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (VALVES,):
            raise ValueError(
                f"action: must have shape ({VALVES},) (arm 1's J1 to J7, then arm 2's), "
                f"got {a.shape}"
            )
        observation, truth, applied, reward, terms, reason, truncated = self.spec_core.step(
            self._run._loop, a, self._previous
        )
        self._previous = applied
        terminated = reason is not None
        self._done = terminated or truncated
        info: dict[str, Any] = {"truth": truth, "reward_terms": terms, "applied": applied}
        if terminated:
            info["termination"] = reason
        return self._observe(observation), reward, terminated, truncated, info

    def result(self) -> Result:
        """The episode so far as a :class:`~dualarm.Result` (metrics, plots, ``animate`` and
        ``view`` work on it), its manifest's ``environment`` this environment's settings and
        what the reset drew."""
        r = self._run.result()
        r.environment = {**self.settings, "randomized": self._drawn}
        return r

    def metrics(self) -> dict[str, float | int | bool | None]:
        """The episode's metrics so far (``Result.summary``'s), without copying its log."""
        return dict(self._run._loop.metrics() or {})

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The frame ``dualarm animate`` draws at the current tick, as an RGB array."""
        if self.render_mode != "rgb_array":
            return None
        from dualarm.animate import frame

        return frame(self.result(), max(self._run.ticks - 1, 0))


class CarryVectorEnv(VectorEnv):
    """`num_envs` :class:`CarryEnv` s stepped together in Rust threads, one call a step
    (``gymnasium.make_vec("dualarm/Carry-v0", num_envs=n,
    vectorization_mode="vector_entry_point")``): each environment's steps are bit for bit those
    it takes alone. Gymnasium's next-step autoreset: the step after an environment's episode
    ends resets it (its action ignored, reward 0), with the options of the last :meth:`reset`,
    so that a randomised episode is followed by another drawn anew."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, threads: int = 2, **kwargs: Any) -> None:
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs: must be a positive integer, got {num_envs!r}")
        if not isinstance(threads, int) or threads < 1:
            raise ValueError(f"threads: must be a positive integer, got {threads!r}")
        kwargs.pop("max_episode_steps", None)
        self.envs = [CarryEnv(**kwargs) for _ in range(num_envs)]
        self.num_envs = num_envs
        self.threads = threads
        first = self.envs[0]
        self.single_action_space = first.action_space
        self.single_observation_space = first.observation_space
        self.action_space = gymnasium.vector.utils.batch_space(first.action_space, num_envs)
        self.observation_space = gymnasium.vector.utils.batch_space(
            first.observation_space, num_envs
        )
        self.observation_names = first.observation_names
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._options: dict[str, Any] | None = None

    def _stack(self, flats: np.ndarray) -> np.ndarray | dict[str, np.ndarray]:
        if self.envs[0].observation_form == "flat":
            return flats
        n = len(flats)
        return {k: flats[:, idx].reshape(n, *shape) for k, (idx, shape) in GROUPS.items()}

    def reset(
        self, *, seed: int | Sequence[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray | dict[str, np.ndarray], dict[str, Any]]:
        if seed is None or isinstance(seed, int):
            seeds = [None if seed is None else seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: must have {self.num_envs} entries, got {len(seeds)}")
        flats, truths = [], []
        for env, s in zip(self.envs, seeds, strict=True):
            env.reset(seed=s, options=options)
            o, t, _, _ = env._run._loop.agent_view()
            flats.append(o)
            truths.append(t)
        self._autoreset[:] = False
        self._options = options
        return self._stack(np.stack(flats)), {"truth": np.stack(truths)}

    def step(self, actions: np.ndarray) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict]:
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, VALVES):
            raise ValueError(
                f"actions: must have shape ({self.num_envs}, {VALVES}), one row per "
                f"environment, got {a.shape}"
            )
        n = self.num_envs
        flats = np.zeros((n, len(self.observation_names)))
        truths = np.zeros((n, len(TRUTH_NAMES)))
        rewards = np.zeros(n)
        terms = np.zeros((n, 4))
        terminated = np.zeros(n, dtype=bool)
        truncated = np.zeros(n, dtype=bool)
        reasons = np.full(n, None, dtype=object)
        for i in np.flatnonzero(self._autoreset):
            env = self.envs[i]
            env.reset(options=self._options)
            flats[i], truths[i], _, _ = env._run._loop.agent_view()
        live = np.flatnonzero(~self._autoreset)
        if len(live):
            envs = [self.envs[i] for i in live]
            o, t, applied, r, w, why, cut = self.envs[0].spec_core.step_many(
                [e._run._loop for e in envs],
                a[live],
                np.stack([e._previous for e in envs]),
                self.threads,
            )
            flats[live], truths[live], rewards[live], terms[live] = o, t, r, w
            for k, (i, e) in enumerate(zip(live, envs, strict=True)):
                e._previous = applied[k]
                terminated[i] = why[k] is not None
                truncated[i] = cut[k]
                reasons[i] = why[k]
                e._done = terminated[i] or truncated[i]
        self._autoreset = terminated | truncated
        applied_all = np.stack([e._previous for e in self.envs])
        info = {
            "truth": truths,
            "reward_terms": terms,
            "applied": applied_all,
            "termination": reasons,
            "_termination": terminated.copy(),
        }
        return self._stack(flats), rewards, terminated, truncated, info


def register() -> None:
    """Registers ``dualarm/Carry-v0`` (its single and vector entry points) with Gymnasium,
    once."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(
            id=ENV_ID,
            entry_point="dualarm.gym:CarryEnv",
            vector_entry_point="dualarm.gym:CarryVectorEnv",
        )


register()
