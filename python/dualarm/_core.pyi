"""Type stubs of the compiled module ``dualarm._core`` (kept in step with crates/py-bindings)."""

import numpy as np
import numpy.typing as npt

__version__: str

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
    def to_toml(self) -> str: ...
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
    def cylinder_joints(self) -> list[int]: ...
    def forward_kinematics(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def body_poses(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def jacobian(self, q: npt.ArrayLike, frame: str = "world") -> npt.NDArray[np.float64]: ...
    def mass_matrix(self, q: npt.ArrayLike, cylinders: bool = True) -> npt.NDArray[np.float64]: ...
    def inverse_dynamics(
        self, q: npt.ArrayLike, qd: npt.ArrayLike, qdd: npt.ArrayLike, cylinders: bool = True
    ) -> npt.NDArray[np.float64]: ...
    def gravity(self, q: npt.ArrayLike, cylinders: bool = True) -> npt.NDArray[np.float64]: ...
    def cylinder_lengths(self, q: npt.ArrayLike) -> list[float]: ...
    def cylinder_length_rates(self, q: npt.ArrayLike, qd: npt.ArrayLike) -> list[float]: ...
    def cylinder_strokes(self, q: npt.ArrayLike) -> list[float]: ...
    def description(self) -> dict[str, object]: ...
    def to_urdf(self) -> str: ...

class Plant:
    """The simulated dual-arm environment: valve commands in, sensor measurements out."""

    def __init__(self, scenario: Scenario) -> None: ...
    @property
    def time(self) -> float: ...
    @property
    def control_period(self) -> float: ...
    def step(self, commands: npt.ArrayLike, duration: float | None = None) -> None: ...
    def measurements(self) -> dict[str, npt.NDArray[np.float64]]: ...
    def get_state(self) -> dict[str, object]: ...
    def set_state(self, state: dict[str, object]) -> None: ...
    def true_outputs(self) -> dict[str, npt.NDArray[np.float64]]: ...

Geometry = list[float] | tuple[float, ...] | npt.NDArray[np.float64]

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
