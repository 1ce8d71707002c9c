"""Fluid-power models: valve-controlled cylinders, from Python.

The models live in the Rust crate ``dualarm-hydraulics``; this module gives them keyword
arguments, numpy arrays and a result object.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np
import numpy.typing as npt

from dualarm import _core
from dualarm._core import CylinderParams, cylinder_derivative, flow_coefficient, nu

__all__ = [
    "CylinderLinearization",
    "CylinderParams",
    "CylinderRun",
    "cylinder_derivative",
    "flow_coefficient",
    "linearize_cylinder",
    "nu",
    "simulate_cylinder",
]

Array = npt.NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class CylinderRun:
    """Samples of a cylinder run at t = 0, dt, ..., n dt (SI units, absolute pressures)."""

    t: Array
    """Time (s)."""
    x: Array
    """Stroke (m)."""
    v: Array
    """Stroke rate (m/s)."""
    pa: Array
    """Piston-side pressure (Pa)."""
    pb: Array
    """Rod-side pressure (Pa)."""
    spool: Array
    """Spool position, normalised to the full opening."""
    friction: Array
    """Friction force (N), opposing motion."""
    volume_valve_a: Array
    """Cumulative valve flow into chamber A (m³)."""
    volume_valve_b: Array
    """Cumulative valve flow into chamber B (m³)."""
    volume_leakage: Array
    """Cumulative internal leakage from A to B (m³)."""
    volume_relief_a: Array
    """Cumulative relief flow out of chamber A (m³)."""
    volume_relief_b: Array
    """Cumulative relief flow out of chamber B (m³)."""

    def __repr__(self) -> str:
        return (
            f"CylinderRun({len(self.t)} samples over {self.t[-1]:.3f} s, "
            f"x in [{self.x.min():.4f}, {self.x.max():.4f}] m, "
            f"pa max {self.pa.max() / 1e5:.1f} bar, pb max {self.pb.max() / 1e5:.1f} bar)"
        )


def _vector(name: str, value: npt.ArrayLike) -> Array:
    array = np.ascontiguousarray(np.atleast_1d(np.asarray(value, dtype=np.float64)))
    if array.ndim != 1:
        raise ValueError(f"{name}: must be a scalar or a 1-D array, got shape {array.shape}")
    return array


def simulate_cylinder(
    command: npt.ArrayLike,
    dt: float = 1e-3,
    load_mass: float = 100.0,
    load_force: npt.ArrayLike = 0.0,
    params: CylinderParams | None = None,
    gravity: bool = False,
    x0: float | None = None,
    pa0: float | None = None,
    pb0: float | None = None,
    substeps: int = 20,
    low_side_fraction: float = 0.25,
) -> CylinderRun:
    """Run a valve-controlled cylinder pushing a mass.

    ``command`` holds one valve command in [-1, 1] per period ``dt`` (values beyond are
    saturated). ``load_force`` (N, scalar or one value per command) pushes the rod in, like a
    weight; with ``gravity`` the rod is vertical and up and the mass weighs on it. The run starts
    at rest at ``x0`` (default mid-stroke) with pressures in static equilibrium, the chamber
    against the load at ``low_side_fraction`` of the supply pressure, unless ``pa0``/``pb0`` are
    given. Each period is integrated with ``substeps`` RK4 steps.
    """
    commands = _vector("command", command)
    loads = _vector("load_force", load_force)
    raw = _core.simulate_cylinder(
        params if params is not None else CylinderParams(),
        commands,
        loads,
        float(dt),
        float(load_mass),
        bool(gravity),
        int(substeps),
        x0=x0,
        pa0=pa0,
        pb0=pb0,
        low_side_fraction=float(low_side_fraction),
    )
    return CylinderRun(**{f.name: raw[f.name] for f in fields(CylinderRun)})


@dataclass(frozen=True)
class CylinderLinearization:
    """The loaded cylinder's one-period map about its start: x(k+1) − x0' ≈ A (x(k) − x0)."""

    A: Array = field(repr=False)
    """9 × 9, discrete time over one period, on ``names`` in SI units."""
    names: list[str]
    """The states: ``cylinder.stroke``, ``.rate``, ``.p_a``, ``.p_b``, ``.spool``,
    ``.spool_rate``, ``.spool_reference``, ``.friction.bristle``, ``.friction.speed``."""
    period: float
    """The period A spans (s)."""
    x0: Array = field(repr=False)
    """The state linearised about."""
    steps: Array = field(repr=False)
    """Each state's finite-difference step."""


def linearize_cylinder(
    dt: float = 1e-3,
    load_mass: float = 100.0,
    load_force: float = 0.0,
    params: CylinderParams | None = None,
    gravity: bool = False,
    x0: float | None = None,
    pa0: float | None = None,
    pb0: float | None = None,
    substeps: int = 20,
    low_side_fraction: float = 0.25,
    command: float = 0.0,
    relative_step: float = 1e-6,
) -> CylinderLinearization:
    """The map of one period ``dt`` of :func:`simulate_cylinder`'s cylinder (a held
    ``command`` and ``load_force``, ``substeps`` RK4 steps) linearised about the state such a
    run starts from, by the closed loop's central differences (each state stepped by
    ``relative_step`` times its typical size, ``crates/sim/src/linearize.rs``)."""
    raw = _core.linearize_cylinder(
        params if params is not None else CylinderParams(),
        float(dt),
        float(load_mass),
        bool(gravity),
        int(substeps),
        command=float(command),
        load_force=float(load_force),
        x0=x0,
        pa0=pa0,
        pb0=pb0,
        low_side_fraction=float(low_side_fraction),
        relative_step=float(relative_step),
    )
    return CylinderLinearization(
        A=np.asarray(raw["A"]),
        names=list(raw["names"]),  # type: ignore[call-overload]
        period=float(raw["period"]),  # type: ignore[arg-type]
        x0=np.asarray(raw["x0"]),
        steps=np.asarray(raw["steps"]),
    )
