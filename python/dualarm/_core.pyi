"""Type stubs of the compiled module ``dualarm._core`` (kept in step with crates/py-bindings)."""

import os
from pathlib import Path

import numpy as np
import numpy.typing as npt

__version__: str
__git_revision__: str
__git_dirty__: bool | None
#: The instruction set this build was compiled for: "portable" or "x86-64-v3".
__build__: str

class CylinderParams:
    """Parameters of a valve-controlled cylinder; every field settable by keyword (SI units)."""

    bore: float
    rod_diameter: float
    stroke: float
    dead_volume_a: float
    dead_volume_b: float
    supply_pressure: float
    return_pressure: float
    bulk_modulus: float
    cavitation_pressure: float
    bulk_modulus_floor: float
    leakage: float
    relief_pressure: float
    relief_conductance: float
    relief_blend: float
    c_p1: float
    c_n1: float
    c_p2: float
    c_n2: float
    null_leakage_p1: float
    null_leakage_n1: float
    null_leakage_p2: float
    null_leakage_n2: float
    spool_natural_frequency_hz: float
    spool_damping: float
    slew_rate: float
    limiter_time_constant: float
    transition_pressure: float
    coulomb_pos: float
    coulomb_neg: float
    friction_offset: float
    viscous_pos: float
    viscous_neg: float
    static_pos: float
    static_neg: float
    bristle_saturation: float
    switching: float
    viscous_gain: float
    static_gain: float
    speed_filter_rate: float
    end_stop_stiffness: float
    end_stop_damping: float
    end_stop_damping_ramp: float

    def __init__(self, **kwargs: float) -> None: ...
    @staticmethod
    def fields() -> list[str]: ...
    def to_dict(self) -> dict[str, float]: ...
    @property
    def area_a(self) -> float: ...
    @property
    def area_b(self) -> float: ...

def nu(dp: float, transition_pressure: float = 50000.0) -> float: ...
def flow_coefficient(nominal_flow: float, nominal_pressure_drop: float) -> float: ...
def cylinder_derivative(
    params: CylinderParams,
    state: list[float] | tuple[float, ...] | npt.NDArray[np.float64],
    x: float,
    xdot: float,
    command: float,
) -> dict[str, object]: ...
def simulate_cylinder(
    params: CylinderParams,
    command: npt.NDArray[np.float64],
    load_force: npt.NDArray[np.float64],
    dt: float,
    load_mass: float,
    gravity: bool,
    substeps: int,
    x0: float | None = None,
    pa0: float | None = None,
    pb0: float | None = None,
    low_side_fraction: float = 0.25,
) -> dict[str, npt.NDArray[np.float64]]: ...
def linearize_cylinder(
    params: CylinderParams,
    dt: float,
    load_mass: float,
    gravity: bool,
    substeps: int,
    command: float = 0.0,
    load_force: float = 0.0,
    x0: float | None = None,
    pa0: float | None = None,
    pb0: float | None = None,
    low_side_fraction: float = 0.25,
    relative_step: float = 1e-6,
    threads: int = 1,
) -> dict[str, object]: ...

class Scenario:
    """A validated scenario: a built-in name or a TOML file, with `extends` resolved."""

    @staticmethod
    def load(name_or_path: str) -> Scenario: ...
    @staticmethod
    def from_toml(text: str) -> Scenario: ...
    @staticmethod
    def builtin_names() -> list[str]: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    def to_toml(self) -> str: ...
    @property
    def controller_kind(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def motion_start(self) -> float: ...
    def with_overrides(self, overrides: dict[str, object]) -> Scenario: ...
    @staticmethod
    def annotated(name_or_path: str, overrides: dict[str, object] | None = None) -> str: ...
    def to_mjcf(self) -> str: ...
    def to_fmu(self, path: str | os.PathLike[str], controller: str | None = None) -> Path: ...
    def design_report(self, samples: int = 241) -> dict[str, object]: ...

class ArmModel:
    """One arm of a scenario: kinematics and dynamics, with or without the cylinder bodies."""

    @staticmethod
    def load(name_or_path: str, arm: str = "left") -> ArmModel: ...
    @staticmethod
    def from_scenario(scenario: Scenario, arm: str = "left") -> ArmModel: ...
    @property
    def arm(self) -> str: ...
    @property
    def limits(self) -> npt.NDArray[np.float64]: ...
    @property
    def posture(self) -> npt.NDArray[np.float64]: ...
    @property
    def cylinder_joints(self) -> npt.NDArray[np.uint64]: ...
    def forward_kinematics(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def body_poses(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def jacobian(self, q: npt.ArrayLike, frame: str = "world") -> npt.NDArray[np.float64]: ...
    def mass_matrix(self, q: npt.ArrayLike, cylinders: bool = True) -> npt.NDArray[np.float64]: ...
    def inverse_dynamics(
        self, q: npt.ArrayLike, qd: npt.ArrayLike, qdd: npt.ArrayLike, cylinders: bool = True
    ) -> npt.NDArray[np.float64]: ...
    def gravity(self, q: npt.ArrayLike, cylinders: bool = True) -> npt.NDArray[np.float64]: ...
    def cylinder_lengths(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def cylinder_length_rates(
        self, q: npt.ArrayLike, qd: npt.ArrayLike
    ) -> npt.NDArray[np.float64]: ...
    def cylinder_strokes(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def description(self) -> dict[str, object]: ...
    def lumped(self, q: npt.ArrayLike) -> ArmModel: ...
    def to_urdf(self) -> str: ...
    @property
    def link_radii(self) -> npt.NDArray[np.float64]: ...

class Plant:
    """The simulated dual-arm environment: valve commands in, sensor measurements out."""

    def __init__(self, scenario: Scenario) -> None: ...
    @property
    def time(self) -> float: ...
    @property
    def control_period(self) -> float: ...
    def step(self, commands: npt.ArrayLike, duration: float | None = None) -> None: ...
    def measurements(self) -> dict[str, npt.NDArray[np.float64] | float]: ...
    def get_state(self) -> dict[str, object]: ...
    def set_state(self, state: dict[str, object]) -> None: ...
    def true_outputs(self) -> dict[str, npt.NDArray[np.float64]]: ...

Geometry = list[float] | tuple[float, ...] | npt.NDArray[np.float64]

class Run:
    """A closed-loop run of a scenario under a controller of :func:`controllers`: "vdc" (one
    arm), or a dual-arm one ("pc", "pc-adaptive", "cmc")."""

    def __init__(self, scenario: Scenario, controller: str | None = None) -> None: ...
    @property
    def controller(self) -> str: ...
    def advance(self, ticks: int) -> int: ...
    @property
    def finished(self) -> bool: ...
    @property
    def total_ticks(self) -> int: ...
    @property
    def ticks(self) -> int: ...
    @property
    def error(self) -> str | None: ...
    @property
    def stop(self) -> dict[str, object] | None: ...
    @property
    def wall_s(self) -> float: ...
    @property
    def true_mass(self) -> float: ...
    def warnings(self) -> list[str]: ...
    def log_arrays(self) -> dict[str, npt.NDArray[np.float64]]: ...
    def clear_log(self) -> None: ...
    def channel_info(self) -> dict[str, dict[str, object]]: ...
    def estimate_bounds(
        self,
    ) -> dict[str, tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]: ...
    def metrics(self) -> dict[str, float | int | bool | None] | None: ...
    @property
    def time(self) -> float: ...
    def snapshot(self) -> Snapshot: ...
    def restore(self, snapshot: Snapshot) -> None: ...
    def set_residual(self, residual: npt.NDArray[np.float64]) -> None:
        """Adds `residual` (14, arm by arm) to the controller's commands before the valves'
        clip from the next tick on; an exact zero leaves a command bit for bit."""
    def hold_valves(self, commands: npt.NDArray[np.float64]) -> None:
        """Holds these valve commands (14, clipped to ±1); the controller runs on unheard."""
    def release_valves(self) -> None:
        """The controller's commands reach the valves again."""
    def agent_view(
        self,
    ) -> tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
    ]:
        """(observation, truth, last tick's applied commands, measured η − η_opt), named by
        :func:`agent_names`, without copying the log."""

class AgentSpec:
    """How a learning agent's steps run and are scored (``dualarm.gym``): action mode
    ("residual" or "valves"), ticks per step, residual bound, reward weights (w_p 1/m², w_o
    1/rad², w_f 1/N², w_u) and termination bounds (m, N)."""

    def __init__(
        self,
        action: str,
        ticks_per_step: int,
        residual_bound: float,
        weights: list[float],
        max_position_error: float,
        max_internal_force: float,
    ) -> None: ...
    def step(
        self,
        run: Run,
        action: npt.NDArray[np.float64],
        previous: npt.NDArray[np.float64],
    ) -> tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        float,
        npt.NDArray[np.float64],
        str | None,
        bool,
    ]:
        """One step: (observation, truth, applied, reward, reward terms, termination reason or
        None, truncated)."""
    def step_many(
        self,
        runs: list[Run],
        actions: npt.NDArray[np.float64],
        previous: npt.NDArray[np.float64],
        threads: int = 2,
    ) -> tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        list[str | None],
        list[bool],
    ]:
        """Each run's step, the runs spread over `threads` threads, stacked row by row."""

def agent_names() -> tuple[list[str], list[str]]:
    """The names of an agent's observation and of its truth."""

class Snapshot:
    """A closed loop's state at one tick: the continuous states, named, and the rest kept whole."""

    @property
    def tick(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def vector(self) -> npt.NDArray[np.float64]: ...
    @property
    def names(self) -> list[str]: ...
    @property
    def discrete(self) -> dict[str, str]: ...
    def with_vector(self, vector: npt.NDArray[np.float64]) -> Snapshot: ...
    def bits(self) -> tuple[list[str], npt.NDArray[np.uint64]]: ...
    def with_bits(self, names: list[str], words: npt.NDArray[np.uint64]) -> Snapshot: ...
    def __len__(self) -> int: ...

def metric_info() -> dict[str, dict[str, object]]: ...
def channel_info() -> dict[str, list[dict[str, object]]]: ...
def controllers() -> dict[str, str]: ...
def scenario_keys() -> list[dict[str, object]]: ...
def fault_cases() -> list[tuple[str, str]]: ...
def fault_combinations() -> list[list[str]]: ...
def speed_report(
    scenario: Scenario, controller: str = "cmc", repeats: int = 7, runs: int = 3
) -> dict[str, object]: ...
def closed_loop_tick_us(scenario: Scenario, controller: str = "cmc") -> float: ...
def instruction_batch(scenario: Scenario, controller: str, what: str, n: int) -> None: ...
def linearize(
    scenario: Scenario,
    controller: str | None = None,
    at: float = 1.5,
    relative_step: float = 1e-6,
    threads: int = 2,
) -> dict[str, object]: ...
def u_transform(rotation: npt.ArrayLike, translation: list[float]) -> npt.NDArray[np.float64]: ...
def body_regressor(
    vr: list[float], dvr: list[float], omega: list[float], g_up: list[float]
) -> npt.NDArray[np.float64]: ...
def body_parameters(
    mass: float, com: list[float], inertia: npt.ArrayLike
) -> npt.NDArray[np.float64]: ...
def projection(s: float, rho: float, lower: float, upper: float, estimate: float) -> float: ...
def internal_wrench(
    u1: npt.ArrayLike, u2: npt.ArrayLike, f1: list[float], f2: list[float]
) -> npt.NDArray[np.float64]: ...
def grasp_wrenches(
    u1: npt.ArrayLike, u2: npt.ArrayLike, f_net: list[float], eta: list[float]
) -> npt.NDArray[np.float64]: ...
def optimal_internal_wrench(
    u1: npt.ArrayLike, u2: npt.ArrayLike, f_net: list[float], weight: npt.ArrayLike
) -> npt.NDArray[np.float64]: ...
def cylinder_regressor(
    geometry: Geometry, x: float, xdot: float, pa: float, pb: float, force_rate: float
) -> npt.NDArray[np.float64]: ...
def valve_regressor(
    geometry: Geometry, x: float, pa: float, pb: float, u: float
) -> npt.NDArray[np.float64]: ...
def inverse_valve_map(
    geometry: Geometry, x: float, pa: float, pb: float, u_fr: float, valve: list[float]
) -> float: ...
def object_controller_tick(
    grasp: npt.ArrayLike,
    gains: list[float],
    diagonals: npt.ArrayLike,
    weight: npt.ArrayLike,
    adaptation: npt.ArrayLike,
    gravity: list[float],
    dt: float,
    estimate: list[float],
    eta_filtered: list[float],
    eta_desired_filtered: list[float],
    measured: dict[str, list[float]],
    desired: dict[str, list[float]],
    analytic_feedforward: bool = True,
) -> dict[str, npt.NDArray[np.float64]]: ...
