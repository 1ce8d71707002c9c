"""dualarm: simulation and virtual decomposition control of hydraulic dual-arm manipulators."""

from dualarm import hydraulics, vdc
from dualarm._core import ArmModel, Plant, Scenario, __version__
from dualarm.hydraulics import CylinderParams, CylinderRun, simulate_cylinder

__all__ = [
    "ArmModel",
    "CylinderParams",
    "CylinderRun",
    "Plant",
    "Scenario",
    "__version__",
    "hydraulics",
    "simulate_cylinder",
    "vdc",
]
