"""The closed loop linearised about a point of a run, and its modes.

``m = dualarm.linearize("paper", controller="cmc", at=1.5)`` holds A, the discrete-time state
matrix of one control period on the snapshot vector (``dualarm.Snapshot.vector``, SI units, the
controller's filters' delays among the states), B for the 14 valve commands, C for the object's
position and orientation errors and the internal force and moment, and G, the closure's
constraints, all computed by central differences in the core (``crates/sim/src/linearize.rs``
documents the steps). ``m.modes()`` are A's eigenvalues as continuous-time poles s = ln(λ)/T,
with their frequency, damping, kind and the subsystems that take part in them (participation
factors); the modes that violate the closure (the Baumgarte terms' decay, not the machine's) are
labelled ``closure`` and kept out of the tables. ``m.kinks`` lists the states and inputs where
the loop is not differentiable at the point.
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
    #: "pair" (complex λ), "real" (real λ ≥ 0, not 1), "integrator" (|λ − 1| < 1e-6),
    #: "negative" (real λ < 0: an alternation from tick to tick) or "closure" (a mode that
    #: violates the closure: the Baumgarte terms' decay of a constraint error, not a motion).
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
    ``<controller>.filters`` (the object controller's filters), ``<controller>.arm1`` (an arm's
    controller: reference, estimates, friction states), ``<controller>.arm1.filters`` (its
    filters of the measured rates and pressures and of the required rates)."""
    parts = name.split(".")
    if re.fullmatch(r"arm\d+", parts[0]):
        return ".".join(parts[:2])
    if parts[0] == "object":
        return "object"
    controller, rest = parts[0], parts[1] if len(parts) > 1 else ""
    if re.fullmatch(r"arm\d+", rest):
        filters = "_filter[" in parts[-1]
        return f"{controller}.{rest}.filters" if filters else f"{controller}.{rest}"
    if rest.startswith("theta_O"):
        return f"{controller}.theta_O"
    if rest.startswith("eta_") or rest.startswith("rate_filter"):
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

    @property
    def closure_modes(self) -> int:
        """How many modes violate the closure (kind "closure")."""
        return sum(m.kind == "closure" for m in self._modes)

    def least_damped(self, top: int = 10) -> list[Mode]:
        """The `top` least damped modes that are neither integrators nor closure modes."""
        return [m for m in self._modes if m.kind not in ("integrator", "closure")][:top]

    def table(self, top: int = 10) -> str:
        """The `top` least damped modes (integrators aside) as text."""
        m = self.model
        lines = [
            f"{m.controller} at {m.at:.3f} s: {m.n} states, {len(self)} modes "
            f"({self.integrators} integrators and {self.closure_modes} closure modes not "
            "listed)",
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
    #: n × 14: the valve commands' columns (Δx(k+1) per unit Δu(k)).
    B: npt.NDArray[np.float64] = field(repr=False)
    #: The valve commands, arm by arm (``arm1.J2.valve``).
    inputs: list[str] = field(repr=False)
    #: The valve commands at the point (what the valves received).
    u0: npt.NDArray[np.float64] = field(repr=False)
    #: p × n: the outputs of the tick that starts from x.
    C: npt.NDArray[np.float64] = field(repr=False)
    #: The outputs (``position_error[x]`` m, ``orientation_error[x]`` rad,
    #: ``internal_force[x]`` N, ``internal_moment[x]`` N·m).
    outputs: list[str] = field(repr=False)
    #: 24 × n: the closure's constraints against the states (zero in the controller's columns).
    G: npt.NDArray[np.float64] = field(repr=False)
    #: The constraints (``arm1.closure[x]`` … ``arm2.closure_rate[rz]``); none for a single arm.
    constraints: list[str] = field(repr=False)
    #: Where the loop is not differentiable at the point: (state or input, why, the one-sided
    #: slopes' disagreement as a share of their mean). Central differences average the slopes.
    kinks: list[tuple[str, str, float]] = field(repr=False)

    @property
    def n(self) -> int:
        """The number of states."""
        return len(self.names)

    def modes(self) -> Modes:
        """The eigenvalues of A as poles, least damped first, with the subsystems' shares of
        their participation factors p_ki = |l_ki r_ki| (l the left eigenvector normalised so
        that l r = 1).

        The closure's constraint errors G x decay by themselves (the Baumgarte terms), and A
        maps the states that keep the closure (G x = 0) into themselves: so the motions are the
        eigenvalues of A restricted to that subspace, and the 24 others, those of
        Φ = G A G⁺ on the constraint errors, are the closure modes (kind "closure",
        participation {"closure": 1}). Computed in the states' typical sizes (the steps are
        proportional to them), where the subspace's orthonormal basis weighs every unit alike.
        """
        d = self.steps
        a = self.A * d[None, :] / d[:, None]
        closure: list[complex] = []
        if self.constraints:
            g = self.G * d[None, :]
            _, _, vt = np.linalg.svd(g)
            basis = vt[g.shape[0] :].T
            values, reduced = np.linalg.eig(basis.T @ a @ basis)
            right = basis @ reduced
            left = _inverse(reduced) @ basis.T
            closure = [complex(v) for v in np.linalg.eigvals(g @ a @ np.linalg.pinv(g))]
        else:
            values, right = np.linalg.eig(a)
            left = _inverse(right)
        p = np.abs(left * right.T)
        groups = [subsystem(n) for n in self.names]
        labels = sorted(set(groups))
        index = np.array([labels.index(g) for g in groups])
        modes = []
        for k, lam in enumerate(values):
            share = np.bincount(index, weights=p[k], minlength=len(labels))
            total = share.sum()
            share = share / total if total > 0 else share
            order = np.argsort(-share)
            participation = {labels[j]: float(share[j]) for j in order if share[j] > 0}
            modes.extend(self._mode(complex(lam), _kind(complex(lam)), participation))
        for lam in closure:
            modes.extend(self._mode(lam, "closure", {"closure": 1.0}))
        modes.sort(key=lambda m: (math.isnan(m.damping), m.damping))
        return Modes(modes, self)

    def _mode(self, lam: complex, kind: str, participation: dict[str, float]) -> list[Mode]:
        """The pole of λ (none for the lower member of a complex pair, listed once)."""
        if lam.imag < 0.0:
            return []
        s = complex(-math.inf, 0.0) if lam == 0 else cmath.log(lam) / self.period
        if kind == "integrator":
            damping, frequency = math.nan, 0.0
        else:
            damping = -s.real / abs(s) if math.isfinite(s.real) else 1.0
            frequency = abs(s.imag) / (2 * math.pi)
        time_constant = None
        if kind in ("real", "negative"):
            time_constant = -1.0 / s.real if s.real != 0 else math.inf
        return [
            Mode(
                eigenvalue=lam,
                s=s,
                frequency_hz=frequency,
                damping=damping,
                kind=kind,
                time_constant=time_constant,
                dominant=next(iter(participation)),
                participation=participation,
            )
        ]


def _inverse(right: npt.NDArray[np.complex128]) -> npt.NDArray[np.complex128]:
    """The left eigenvectors as rows, l r = 1: R⁻¹, or its pseudo-inverse where repeated
    eigenvalues (the constant estimates) leave R singular."""
    try:
        return np.linalg.inv(right)
    except np.linalg.LinAlgError:
        return np.linalg.pinv(right)


def linearize(
    scenario: Scenario | str,
    controller: str | None = None,
    at: float = 1.5,
    relative_step: float = 1e-6,
    threads: int = 2,
) -> LinearModel:
    """The loop of `scenario` (a name, a file or a :class:`Scenario`) under `controller` (the
    scenario's by default; ``"none"``: the environment alone, the commands held at their values
    at `at`) linearised about its snapshot at the tick nearest `at` (s), each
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
        B=np.asarray(d["B"]),
        inputs=list(d["inputs"]),  # type: ignore[call-overload]
        u0=np.asarray(d["u0"]),
        C=np.asarray(d["C"]),
        outputs=list(d["outputs"]),  # type: ignore[call-overload]
        G=np.asarray(d["G"]),
        constraints=list(d["constraints"]),  # type: ignore[call-overload]
        kinks=[(str(n), str(w), float(a)) for n, w, a in d["kinks"]],  # type: ignore[attr-defined]
    )


def modes_report(modes: Modes, scenario: str, top: int = 10) -> dict[str, Any]:
    """What ``dualarm modes --json`` prints for `modes` of the loop of `scenario` (its name):
    scenario, controller, at, n_states, wall_s, integrators, closure_modes, kinks and the `top`
    least damped modes (:meth:`Mode.as_dict`)."""
    m = modes.model
    return {
        "scenario": scenario,
        "controller": m.controller,
        "at": m.at,
        "n_states": m.n,
        "wall_s": m.wall_s,
        "integrators": modes.integrators,
        "closure_modes": modes.closure_modes,
        "kinks": [{"name": n, "why": w, "asymmetry": a} for n, w, a in m.kinks],
        "modes": [mode.as_dict() for mode in modes.least_damped(top)],
    }


def modes_text(modes: Modes, top: int = 10) -> str:
    """What ``dualarm modes`` prints: the `top` least damped of `modes` as a table."""
    m = modes.model
    return f"{modes.table(top)}\n{kinks_text(m)}\nlinearised in {m.wall_s:.2f} s\n"


def kinks_text(m: LinearModel) -> str:
    """One line on where the loop is not differentiable at the point: how many states and
    inputs, by kind (the name's last part: ``friction.bristle``, ``theta_v``, ``valve``)."""
    if not m.kinks:
        return "differentiable at the point: no state's one-sided slopes differ"
    kinds: dict[str, int] = {}
    for name, why, _ in m.kinks:
        kind = "valve clipped" if why == "valve command clipped" else name.split(".")[-1]
        kind = re.sub(r"\[\w+\]$", "", kind)
        if name.split(".")[-2:-1] == ["friction"]:
            kind = f"friction.{kind}"
        kinds[kind] = kinds.get(kind, 0) + 1
    listed = ", ".join(f"{k} x{n}" for k, n in sorted(kinds.items(), key=lambda kv: -kv[1]))
    return (
        f"not differentiable at {len(m.kinks)} states or inputs ({listed}): central "
        "differences average the one-sided slopes there (LinearModel.kinks)"
    )
