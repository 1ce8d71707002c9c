"""dualarm: simulation and virtual decomposition control of hydraulic dual-arm manipulators."""

from dualarm import _native

# Before any import of the core: the build this CPU runs fastest takes its place.
_native.load()

from dualarm import hydraulics, simulation, vdc  # noqa: E402
from dualarm._core import (  # noqa: E402
    ArmModel,
    Plant,
    Scenario,
    Snapshot,
    __version__,
    channel_info,
    controllers,
    metric_info,
    scenario_keys,
)
from dualarm.comparison import Comparison, compare, variants  # noqa: E402
from dualarm.errors import Error, HeldInterrupt, ResultFileError, ScenarioError  # noqa: E402
from dualarm.hydraulics import CylinderParams, CylinderRun, simulate_cylinder  # noqa: E402
from dualarm.linear import LinearModel, linearize  # noqa: E402
from dualarm.simulation import (  # noqa: E402
    Result,
    Run,
    SavedState,
    SimulationError,
    Simulator,
    metrics_table,
    resume,
    run_many,
)
from dualarm.sweeps import Sweep, sweep  # noqa: E402

__all__ = [
    "ArmModel",
    "Comparison",
    "CylinderParams",
    "CylinderRun",
    "Error",
    "HeldInterrupt",
    "LinearModel",
    "Plant",
    "Result",
    "ResultFileError",
    "Run",
    "SavedState",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "Simulator",
    "Snapshot",
    "__version__",
    "channel_info",
    "compare",
    "controllers",
    "hydraulics",
    "linearize",
    "metric_info",
    "metrics_table",
    "resume",
    "run_many",
    "scenario_keys",
    "simulate_cylinder",
    "simulation",
    "sweep",
    "Sweep",
    "variants",
    "vdc",
]

# Gymnasium ≥ 1.0 loads no entry-point plugins: the environment registers itself on import of
# dualarm where Gymnasium is already imported (importing it here would slow every `dualarm`
# command by its ~0.3 s import); `import dualarm.gym` or the id "dualarm.gym:dualarm/Carry-v0"
# registers it otherwise (docs/gym.md).
if "gymnasium" in __import__("sys").modules:
    from dualarm import gym as _gym  # noqa: E402, F401
