"""The closed loop linearised about a point of a run, and its modes.

``m = dualarm.linearize("paper", controller="cmc", at=1.5)`` holds A, the discrete-time state
matrix of one control period on the snapshot vector (``dualarm.Snapshot.vector``, SI units),
computed by central differences in the core (``crates/sim/src/linearize.rs`` documents the
steps). ``m.modes()`` are its eigenvalues as continuous-time poles s = ln(λ)/T, with their
frequency, damping, kind and the subsystems that take part in them (participation factors).

What A leaves out: the states outside the snapshot vector (the controller's filter states, the
held commands) are held at the snapshot's values, and the valve commands' B is not computed.
"""

from __future__ import annotations

import cmath
import math
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from dualarm._core import Scenario
from dualarm._core import linearize as _linearize

if TYPE_CHECKING:
    import pandas as pd

#: |λ − 1| below this: an integrator (a state the period leaves unchanged, s = 0).
INTEGRATOR_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Mode:
    """One eigenvalue of A (a complex pair listed once, Im s > 0) as a pole of the loop."""

    #: λ, the eigenvalue of the one-period map.
    eigenvalue: complex
    #: s = ln(λ)/T (1/s); −inf for λ = 0.
    s: complex
    #: |Im s|/2π (Hz).
    frequency_hz: float
    #: −Re s/|s|: 1 for a real decay, 0 for an undamped ring, negative if it grows; NaN for an
    #: integrator (s = 0).
    damping: float
    #: "pair" (complex λ), "real" (real λ ≥ 0, not 1), "integrator" (|λ − 1| < 1e-6) or
    #: "negative" (real λ < 0: an alternation from tick to tick).
    kind: str
    #: −1/Re s for a real or negative mode (s), else None.
    time_constant: float | None
    #: The subsystem with the largest share of the participation.
    dominant: str
    #: Each subsystem's share of the participation factors (summing to 1), largest first.
    participation: dict[str, float] = field(repr=False)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: frequency_hz, damping (None for NaN), eigenvalue [re, im], kind,
        time_constant, dominant, participation."""
        return {
            "frequency_hz": self.frequency_hz,
            "damping": None if math.isnan(self.damping) else self.damping,
            "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag],
            "kind": self.kind,
            "time_constant": self.time_constant,
            "dominant": self.dominant,
            "participation": self.participation,
        }


def subsystem(name: str) -> str:
    """The subsystem a state belongs to, from its name: ``arm1.J2`` (a joint of the plant, its
    actuator's states with it), ``object``, ``<controller>.theta_O`` (the object's estimates),
    ``<controller>.filters`` (the internal wrenches' filters), ``<controller>.arm1`` (an arm's
    controller: reference, estimates, friction states)."""
    parts = name.split(".")
    if re.fullmatch(r"arm\d+", parts[0]):
        return ".".join(parts[:2])
    if parts[0] == "object":
        return "object"
    controller, rest = parts[0], parts[1] if len(parts) > 1 else ""
    if re.fullmatch(r"arm\d+", rest):
        return f"{controller}.{rest}"
    if rest.startswith("theta_O"):
        return f"{controller}.theta_O"
    if rest.startswith("eta_"):
        return f"{controller}.filters"
    return f"{controller}.{rest.split('[')[0]}"


def _kind(lam: complex) -> str:
    if abs(lam - 1.0) < INTEGRATOR_TOLERANCE:
        return "integrator"
    if lam.imag != 0.0:
        return "pair"
    return "negative" if lam.real < 0.0 else "real"


class Modes:
    """The modes of a :class:`LinearModel`, least damped first (integrators, whose damping is
    undefined, last): iterable :class:`Mode` records."""

    def __init__(self, modes: list[Mode], model: LinearModel) -> None:
        self._modes = modes
        self.model = model

    def __iter__(self) -> Iterator[Mode]:
        return iter(self._modes)

    def __len__(self) -> int:
        return len(self._modes)

    def __getitem__(self, k: int) -> Mode:
        return self._modes[k]

    @property
    def integrators(self) -> int:
        """How many modes are integrators (|λ − 1| < 1e-6)."""
        return sum(m.kind == "integrator" for m in self._modes)

    def least_damped(self, top: int = 10) -> list[Mode]:
        """The `top` least damped modes that are not integrators."""
        return [m for m in self._modes if m.kind != "integrator"][:top]

    def table(self, top: int = 10) -> str:
        """The `top` least damped modes (integrators aside) as text."""
        m = self.model
        lines = [
            f"{m.controller} at {m.at:.3f} s: {m.n} states, {len(self)} modes "
            f"({self.integrators} integrators not listed)",
            f"{'frequency Hz':>12} {'damping':>9} {'|lambda|':>10} {'kind':>10}  dominant",
        ]
        for mode in self.least_damped(top):
            lines.append(
                f"{mode.frequency_hz:12.3f} {mode.damping:9.4f} {abs(mode.eigenvalue):10.7f} "
                f"{mode.kind:>10}  {mode.dominant}"
            )
        return "\n".join(lines)

    def __repr__(self) -> str:
        return self.table(10)

    def to_dataframe(self) -> pd.DataFrame:
        """One row per mode (needs pandas): frequency_hz, damping, eigenvalue, s, kind,
        time_constant, dominant and its share."""
        import pandas as pd

        return pd.DataFrame(
            [
                {
                    "frequency_hz": m.frequency_hz,
                    "damping": m.damping,
                    "eigenvalue": m.eigenvalue,
                    "s": m.s,
                    "kind": m.kind,
                    "time_constant": m.time_constant,
                    "dominant": m.dominant,
                    "share": m.participation[m.dominant],
                }
                for m in self._modes
            ]
        )


@dataclass(frozen=True)
class LinearModel:
    """A, the loop's one-period state matrix about a snapshot: x(k+1) − x0' ≈ A (x(k) − x0)."""

    #: n × n, discrete time over one control period, on the snapshot vector in SI units.
    A: npt.NDArray[np.float64] = field(repr=False)
    #: The states' names (``dualarm.Snapshot.names``).
    names: list[str] = field(repr=False)
    #: The control period (s).
    period: float
    #: The snapshot's time (s).
    at: float
    #: The controller.
    controller: str
    #: Wall-clock time of the linearisation (s).
    wall_s: float
    #: The state linearised about.
    x0: npt.NDArray[np.float64] = field(repr=False)
    #: Each state's finite-difference step.
    steps: npt.NDArray[np.float64] = field(repr=False)

    @property
    def n(self) -> int:
        """The number of states."""
        return len(self.names)

    def modes(self) -> Modes:
        """The eigenvalues of A as poles, least damped first, with the subsystems' shares of
        their participation factors p_ki = |l_ki r_ki| (l the left eigenvector normalised so
        that l r = 1)."""
        values, right = np.linalg.eig(self.A)
        try:
            left = np.linalg.inv(right)
        except np.linalg.LinAlgError:
            # Repeated eigenvalues (the constant estimates) can leave R singular.
            left = np.linalg.pinv(right)
        p = np.abs(left * right.T)
        groups = [subsystem(n) for n in self.names]
        labels = sorted(set(groups))
        index = np.array([labels.index(g) for g in groups])
        modes = []
        for k, lam in enumerate(values):
            lam = complex(lam)
            if lam.imag < 0.0:
                continue
            share = np.bincount(index, weights=p[k], minlength=len(labels))
            total = share.sum()
            share = share / total if total > 0 else share
            order = np.argsort(-share)
            participation = {labels[j]: float(share[j]) for j in order if share[j] > 0}
            kind = _kind(lam)
            if lam == 0:
                s = complex(-math.inf, 0.0)
            else:
                s = cmath.log(lam) / self.period
            if kind == "integrator":
                damping, frequency = math.nan, 0.0
            else:
                damping = -s.real / abs(s) if math.isfinite(s.real) else 1.0
                frequency = abs(s.imag) / (2 * math.pi)
            time_constant = None
            if kind in ("real", "negative"):
                time_constant = -1.0 / s.real if s.real != 0 else math.inf
            modes.append(
                Mode(
                    eigenvalue=lam,
                    s=s,
                    frequency_hz=frequency,
                    damping=damping,
                    kind=kind,
                    time_constant=time_constant,
                    dominant=labels[int(order[0])],
                    participation=participation,
                )
            )
        modes.sort(key=lambda m: (math.isnan(m.damping), m.damping))
        return Modes(modes, self)


def linearize(
    scenario: Scenario | str,
    controller: str | None = None,
    at: float = 1.5,
    relative_step: float = 1e-6,
    threads: int = 2,
) -> LinearModel:
    """The loop of `scenario` (a name, a file or a :class:`Scenario`) under `controller` (the
    scenario's by default) linearised about its snapshot at the tick nearest `at` (s), each
    state stepped by `relative_step` times its typical size, the columns differenced in
    `threads` threads."""
    s = Scenario.load(scenario) if isinstance(scenario, str) else scenario
    d = _linearize(s, controller, at=at, relative_step=relative_step, threads=threads)
    return LinearModel(
        A=np.asarray(d["A"]),
        names=list(d["names"]),  # type: ignore[call-overload]
        period=float(d["period"]),  # type: ignore[arg-type]
        at=float(d["at"]),  # type: ignore[arg-type]
        controller=str(d["controller"]),
        wall_s=float(d["wall_s"]),  # type: ignore[arg-type]
        x0=np.asarray(d["x0"]),
        steps=np.asarray(d["steps"]),
    )


def modes_report(
    scenario: Scenario | str, controller: str | None, at: float, top: int = 10
) -> dict[str, Any]:
    """What ``dualarm modes --json`` prints: scenario, controller, at, n_states, wall_s,
    integrators and the `top` least damped modes (:meth:`Mode.as_dict`)."""
    s = Scenario.load(scenario) if isinstance(scenario, str) else scenario
    m = linearize(s, controller, at=at)
    modes = m.modes()
    return {
        "scenario": s.name,
        "controller": m.controller,
        "at": m.at,
        "n_states": m.n,
        "wall_s": m.wall_s,
        "integrators": modes.integrators,
        "modes": [mode.as_dict() for mode in modes.least_damped(top)],
    }


def modes_text(scenario: Scenario | str, controller: str | None, at: float, top: int = 10) -> str:
    """What ``dualarm modes`` prints: the `top` least damped modes as a table."""
    m = linearize(scenario, controller, at=at)
    return f"{m.modes().table(top)}\nlinearised in {m.wall_s:.2f} s\n"
