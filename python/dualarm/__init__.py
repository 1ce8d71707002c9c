"""dualarm: simulation and virtual decomposition control of hydraulic dual-arm manipulators."""

from dualarm import hydraulics, simulation, vdc
from dualarm._core import (
    ArmModel,
    Plant,
    Scenario,
    __version__,
    channel_info,
    controllers,
    metric_info,
    scenario_keys,
)
from dualarm.comparison import Comparison, compare, variants
from dualarm.errors import Error, ResultFileError, ScenarioError, SimulationError
from dualarm.hydraulics import CylinderParams, CylinderRun, simulate_cylinder
from dualarm.simulation import Result, Simulator, metrics_table, run_many
from dualarm.sweeps import Sweep, sweep

__all__ = [
    "ArmModel",
    "Comparison",
    "CylinderParams",
    "CylinderRun",
    "Error",
    "Plant",
    "Result",
    "ResultFileError",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "Simulator",
    "__version__",
    "channel_info",
    "compare",
    "controllers",
    "hydraulics",
    "metric_info",
    "metrics_table",
    "run_many",
    "scenario_keys",
    "simulate_cylinder",
    "simulation",
    "sweep",
    "Sweep",
    "variants",
    "vdc",
]
