"""The comparison over many objects: PC against CMC on a built-in set of object variants.

``dualarm.compare()`` runs every controller on every :class:`Variant` of :func:`variants` (object
masses of 200-600 kg with the inertia scaled with the mass, centres of mass up to 5 cm off {O},
initial guesses at 50-150 % of each variant's truth, sensor noise off and on with different
seeds) in parallel with :func:`dualarm.run_many`, and returns a :class:`Comparison`: one row per
variant, and per metric in how many variants CMC is lower than PC, the median reduction
``1 - cmc / pc`` and its spread (25th and 75th percentiles). It writes them as CSV and markdown
and draws one panel per metric, PC against CMC per variant with the diagonal.

``dualarm compare --out DIR`` does the same from the command line.
"""

from __future__ import annotations

import math
import os
import time
import tomllib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dualarm._core import Scenario, metric_info
from dualarm.files import write_csv
from dualarm.progress import bar as progress_bar
from dualarm.simulation import Result, run_many

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "METRICS",
    "NOISE",
    "Comparison",
    "MetricSpec",
    "RunSummary",
    "Variant",
    "available_metrics",
    "compare",
    "variants",
]


@dataclass(frozen=True)
class MetricSpec:
    """A metric of the comparison: its key in ``Result.metrics()``, a label, and the scale and
    unit it is shown in (the CSV files keep the metric's own unit, ``unit``)."""

    key: str
    label: str
    unit: str
    scale: float
    shown_unit: str


#: The metrics compared, in the order of the tables and the figure's panels: Table II's four
#: maxima, each also outside the step window after the motion starts, and their RMS. A run
#: compares those its core declares (``dualarm.metric_info()``), see :func:`available_metrics`.
METRICS: tuple[MetricSpec, ...] = (
    MetricSpec("position_error_max_m", "position error, max", "m", 1e3, "mm"),
    MetricSpec(
        "position_error_max_excl_step_m", "position error, max outside the step", "m", 1e3, "mm"
    ),
    MetricSpec("position_error_rms_m", "position error, RMS", "m", 1e3, "mm"),
    MetricSpec("orientation_error_max_deg", "orientation error, max", "deg", 1.0, "deg"),
    MetricSpec(
        "orientation_error_max_excl_step_deg",
        "orientation error, max outside the step",
        "deg",
        1.0,
        "deg",
    ),
    MetricSpec("orientation_error_rms_deg", "orientation error, RMS", "deg", 1.0, "deg"),
    MetricSpec("internal_force_max_n", "internal force, max", "N", 1.0, "N"),
    MetricSpec(
        "internal_force_max_excl_step_n", "internal force, max outside the step", "N", 1.0, "N"
    ),
    MetricSpec("internal_force_rms_n", "internal force, RMS", "N", 1.0, "N"),
    MetricSpec("internal_moment_max_nm", "internal moment, max", "N·m", 1.0, "N·m"),
    MetricSpec(
        "internal_moment_max_excl_step_nm",
        "internal moment, max outside the step",
        "N·m",
        1.0,
        "N·m",
    ),
    MetricSpec("internal_moment_rms_nm", "internal moment, RMS", "N·m", 1.0, "N·m"),
)


def available_metrics(controllers: Sequence[str] = ("pc", "cmc")) -> tuple[MetricSpec, ...]:
    """The :data:`METRICS` that ``dualarm.metric_info()`` declares for every one of
    `controllers` (an older core lacks some of the "outside the step" maxima)."""
    info = metric_info()
    return tuple(
        m for m in METRICS if m.key in info and all(c in info[m.key]["runs"] for c in controllers)
    )


#: Standard deviations of the sensor noise of the "noise on" variants: 1e-5 rad of encoder and
#: 1e-5 m of stroke noise and 0.2 bar of pressure noise (the levels of docs/tuning.md's noise
#: runs), 2 N and 0.2 N·m per component of the wrist force/torque sensors.
NOISE: dict[str, float] = {
    "sensors.encoder_noise": 1e-5,
    "sensors.stroke_noise": 1e-5,
    "sensors.pressure_noise": 2e4,
    "sensors.force_noise": 2.0,
    "sensors.torque_noise": 0.2,
}

#: The default design: masses (kg), guess ratios and centres of mass in {O} (m).
MASSES: tuple[float, ...] = (200.0, 280.0, 360.0, 440.0, 520.0, 600.0)
GUESS_RATIOS: tuple[float, ...] = (0.5, 0.75, 1.0, 1.25, 1.5)
COM_OFFSETS: tuple[tuple[float, float, float], ...] = (
    (0.0, 0.0, 0.0),
    (0.05, 0.0, 0.0),
    (0.0, 0.03, -0.04),
    (-0.03, 0.0, 0.04),
)


@dataclass(frozen=True)
class Variant:
    """One object the controllers carry, and the controller's initial guess of it.

    `overrides` are the dotted scenario keys that make it from `base` (a built-in scenario name,
    a TOML file or a :class:`dualarm.Scenario`): the object's true mass, centre of mass and
    inertia (about the centre of mass, [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]), the controller's initial
    estimate (``controller.object_initial``: `guess_ratio` times the true mass and inertia, the
    centre of mass at {O}) and the sensor noise (off, or :data:`NOISE` with seed `noise_seed`)."""

    name: str
    overrides: dict[str, object]
    mass_kg: float
    com_m: tuple[float, float, float]
    inertia: tuple[float, ...]
    guess_ratio: float
    noise_seed: int | None
    base: str | Scenario = "paper"
    guess_mass_kg: float = math.nan
    guess_com_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    guess_inertia: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        # By default the guess is the ratio times the truth.
        if math.isnan(self.guess_mass_kg):
            object.__setattr__(self, "guess_mass_kg", self.guess_ratio * self.mass_kg)
        if not self.guess_inertia:
            object.__setattr__(
                self, "guess_inertia", tuple(self.guess_ratio * i for i in self.inertia)
            )

    @property
    def noise(self) -> bool:
        """Whether the sensors are noisy."""
        return self.noise_seed is not None

    @property
    def com_offset_m(self) -> float:
        """Distance of the centre of mass from {O} (m)."""
        return math.hypot(*self.com_m)

    def scenario(self, controller: str | None = None, duration: float | None = None) -> Scenario:
        """The base with the overrides, the controller (``controller.kind``) and the run's
        length (``trajectory.duration``, s) when given. Raises ValueError naming a bad key."""
        base = Scenario.load(self.base) if isinstance(self.base, str) else self.base
        overrides = dict(self.overrides)
        if controller is not None:
            overrides["controller.kind"] = controller
        if duration is not None:
            overrides["trajectory.duration"] = float(duration)
        return base.with_overrides(overrides)


def _spec(base: str | Scenario) -> dict:
    scenario = Scenario.load(base) if isinstance(base, str) else base
    return tomllib.loads(scenario.to_toml())


def _vec(values: list[float]) -> tuple[float, ...]:
    return tuple(float(x) for x in values)


def _vec3(values: list[float]) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in values)
    return x, y, z


def _reference(base: str | Scenario, spec: dict) -> Variant:
    """The base's own object and initial guess, unchanged (so its runs are the base's runs),
    with the sensors quiet."""
    obj, guess = spec["object"], spec["controller"]["object_initial"]
    mass, com = float(obj["mass"]), _vec3(obj.get("com", [0.0, 0.0, 0.0]))
    ratio = float(guess["mass"]) / mass
    com_mm = round(1e3 * math.hypot(*com))
    return Variant(
        f"m{mass:g}_com{com_mm}mm_g{round(100 * ratio)}_quiet",
        dict.fromkeys(NOISE, 0.0),
        mass,
        com,
        _vec(obj["inertia"]),
        ratio,
        None,
        base,
        guess_mass_kg=float(guess["mass"]),
        guess_com_m=_vec3(guess["com"]),
        guess_inertia=_vec(guess["inertia"]),
    )


def _variant(
    base: str | Scenario,
    base_mass: float,
    base_inertia: list[float],
    mass: float,
    com: tuple[float, float, float],
    ratio: float,
    seed: int | None,
) -> Variant:
    inertia = tuple(i * mass / base_mass for i in base_inertia)
    overrides: dict[str, object] = {
        "object.mass": mass,
        "object.com": list(com),
        "object.inertia": list(inertia),
        "controller.object_initial.mass": ratio * mass,
        "controller.object_initial.com": [0.0, 0.0, 0.0],
        "controller.object_initial.inertia": [ratio * i for i in inertia],
    }
    for key, sigma in NOISE.items():
        overrides[key] = sigma if seed is not None else 0.0
    if seed is not None:
        overrides["sensors.seed"] = seed
    com_mm = round(1e3 * math.hypot(*com))
    name = f"m{mass:g}_com{com_mm}mm_g{round(100 * ratio)}_" + (
        f"noise{seed}" if seed is not None else "quiet"
    )
    return Variant(name, overrides, mass, com, inertia, ratio, seed, base)


def variants(
    base: str | Scenario = "paper",
    masses: Sequence[float] = MASSES,
    guess_ratios: Sequence[float] = GUESS_RATIOS,
    com_offsets: Sequence[tuple[float, float, float]] = COM_OFFSETS,
    reference: bool = True,
    validate: bool = True,
) -> list[Variant]:
    """The built-in, deterministic set of object variants of `base` (25 by default).

    Each mass of `masses` comes with every centre of mass of `com_offsets` (one variant each);
    the k-th of these takes the guess ratio ``guess_ratios[k % len(guess_ratios)]`` and has
    noisy sensors on alternate variants, in a checkerboard over (mass, centre of mass), each
    noisy one with its own seed (1, 2, ...). The inertia is the base object's scaled with the
    mass; the guess is the ratio times the true mass and inertia, its centre of mass at {O}.
    With `reference`, a first variant is the base's own object and initial guess, unchanged, with
    the sensors quiet (on ``paper``: Table II's experiment, 80 % guess). With `validate`,
    every variant's scenario is built once, so a bad value raises ValueError naming its key."""
    spec = _spec(base)
    base_mass = float(spec["object"]["mass"])
    base_inertia = [float(x) for x in spec["object"]["inertia"]]
    out: list[Variant] = [_reference(base, spec)] if reference else []
    k, seed = 0, 0
    for i, mass in enumerate(masses):
        for j, com in enumerate(com_offsets):
            noisy = (i + j) % 2 == 1
            if noisy:
                seed += 1
            ratio = guess_ratios[k % len(guess_ratios)]
            c = (float(com[0]), float(com[1]), float(com[2]))
            v = _variant(
                base, base_mass, base_inertia, float(mass), c, ratio, seed if noisy else None
            )
            out.append(v)
            k += 1
    if validate:
        for v in out:
            v.scenario()
    return out


_default_variants = variants


@dataclass(frozen=True)
class RunSummary:
    """What the comparison keeps of one run: whether it completed, its error, its metrics."""

    completed: bool
    error: str | None
    metrics: dict[str, float | int | bool | None]

    @classmethod
    def of(cls, result: Result) -> RunSummary:
        """The summary of a run's :class:`dualarm.Result` (its arrays are dropped)."""
        return cls(result.completed, result.error, result.metrics())

    @property
    def ok(self) -> bool:
        """Completed without a plant failure."""
        return self.completed and self.error is None

    @property
    def status(self) -> str:
        """``ok``, ``failed: <error>`` or ``interrupted``."""
        if self.error is not None:
            return f"failed: {self.error}"
        return "ok" if self.completed else "interrupted"

    def value(self, key: str) -> float:
        """The metric `key` as a float, NaN when missing or not a number."""
        v = self.metrics.get(key)
        if isinstance(v, bool) or not isinstance(v, int | float):
            return math.nan
        return float(v)

    def mass_error_pct(self) -> float:
        """The final mass estimate's error in percent of the true mass: CMC's m̂_O, PC's two
        half payloads summed; NaN when the run has neither."""
        reported = self.value("mass_estimate_error_pct")
        if math.isfinite(reported):
            return reported
        estimate = self.value("mass_estimate_final_kg")
        if not math.isfinite(estimate):
            estimate = self.value("payload_mass_estimate_final_kg")
        truth = self.value("true_mass_kg")
        if not (math.isfinite(estimate) and math.isfinite(truth)) or truth == 0.0:
            return math.nan
        return 100.0 * (estimate / truth - 1.0)


def _not_run() -> RunSummary:
    return RunSummary(False, None, {})


def _quantiles(values: np.ndarray) -> tuple[float, float, float]:
    if values.size == 0:
        return math.nan, math.nan, math.nan
    q25, q50, q75 = np.percentile(values, [25.0, 50.0, 75.0])
    return float(q25), float(q50), float(q75)


def _fmt(x: float, digits: int = 3) -> str:
    if not math.isfinite(x):
        return "—"
    return f"{x:.{digits}g}"


def _pct(x: float) -> str:
    if not math.isfinite(x):
        return "—"
    return f"{x:.1f} %".replace("-", "−")


@dataclass
class Comparison:
    """PC against CMC (the first controller against each other one) over many variants.

    `runs` maps each controller to one :class:`RunSummary` per variant, in the order of
    `variants`. A variant whose run under either controller did not complete (a plant failure,
    Ctrl-C) stays in :meth:`rows`, flagged in its ``status``, and is left out of :meth:`summary`.
    """

    variants: list[Variant]
    controllers: tuple[str, ...]
    runs: dict[str, list[RunSummary]]
    duration: float | None = None
    wall_s: float = math.nan
    metrics: tuple[MetricSpec, ...] = field(default=METRICS)

    def __post_init__(self) -> None:
        if len(self.controllers) < 2:
            raise ValueError(f"controllers: need at least two, got {list(self.controllers)}")
        for c in self.controllers:
            if len(self.runs.get(c, ())) != len(self.variants):
                raise ValueError(f"runs[{c!r}]: need one run per variant ({len(self.variants)})")

    @property
    def baseline(self) -> str:
        """The controller the others are compared against (the first, ``pc``)."""
        return self.controllers[0]

    def ok(self, i: int) -> bool:
        """Whether variant `i` completed under every controller."""
        return all(self.runs[c][i].ok for c in self.controllers)

    def status(self, i: int) -> str:
        """``ok``, or which controllers' runs of variant `i` failed and why."""
        bad = [f"{c} {self.runs[c][i].status}" for c in self.controllers if not self.runs[c][i].ok]
        return "ok" if not bad else "; ".join(bad)

    def counted(self) -> list[int]:
        """The indices of the variants the summary counts (every run completed)."""
        return [i for i in range(len(self.variants)) if self.ok(i)]

    @property
    def excluded(self) -> list[str]:
        """The names of the variants left out of the summary (a run did not complete)."""
        return [v.name for i, v in enumerate(self.variants) if not self.ok(i)]

    def reduction_pct(self, key: str, controller: str | None = None) -> np.ndarray:
        """Per variant, ``100 (1 - controller / baseline)`` of metric `key` (NaN where a run did
        not complete, a value is missing or the baseline's is zero)."""
        controller = controller or self.controllers[1]
        out = np.full(len(self.variants), math.nan)
        for i in range(len(self.variants)):
            base = self.runs[self.baseline][i].value(key)
            other = self.runs[controller][i].value(key)
            if self.ok(i) and math.isfinite(base) and math.isfinite(other) and base != 0.0:
                out[i] = 100.0 * (1.0 - other / base)
        return out

    def rows(self) -> list[dict[str, object]]:
        """One row per variant: its truth and guess, every controller's metrics (in their own
        units), the reductions, each controller's final mass estimate error and the status."""
        rows = []
        reductions = {
            (c, m.key): self.reduction_pct(m.key, c)
            for c in self.controllers[1:]
            for m in self.metrics
        }
        for i, v in enumerate(self.variants):
            row: dict[str, object] = {
                "variant": v.name,
                "status": self.status(i),
                "mass_kg": v.mass_kg,
                "com_x_m": v.com_m[0],
                "com_y_m": v.com_m[1],
                "com_z_m": v.com_m[2],
                "com_offset_m": v.com_offset_m,
                "inertia_xx": v.inertia[0],
                "inertia_yy": v.inertia[1],
                "inertia_zz": v.inertia[2],
                "guess_ratio": v.guess_ratio,
                "guess_mass_kg": v.guess_mass_kg,
                "guess_com_offset_m": math.hypot(*v.guess_com_m),
                "noise": v.noise,
                "noise_seed": "" if v.noise_seed is None else v.noise_seed,
            }
            for c in self.controllers:
                run = self.runs[c][i]
                for m in self.metrics:
                    row[f"{c}_{m.key}"] = run.value(m.key)
                row[f"{c}_mass_estimate_error_pct"] = run.mass_error_pct()
                converged = run.metrics.get("mass_converged")
                row[f"{c}_mass_converged"] = "" if converged is None else bool(converged)
            for c in self.controllers[1:]:
                for m in self.metrics:
                    row[f"{c}_reduction_{m.key}_pct"] = float(reductions[c, m.key][i])
            rows.append(row)
        return rows

    def summary(self) -> list[dict[str, object]]:
        """Per other controller and metric: the variants counted (``n``: those whose runs all
        completed and have the metric), in how many the controller is lower than the baseline,
        the medians of both, and the median reduction ``100 (1 - controller / baseline)`` with its
        25th and 75th percentiles and their difference (the interquartile range)."""
        out = []
        for c in self.controllers[1:]:
            for m in self.metrics:
                pairs = [
                    (self.runs[self.baseline][i].value(m.key), self.runs[c][i].value(m.key))
                    for i in range(len(self.variants))
                    if self.ok(i)
                ]
                pairs = [(b, o) for b, o in pairs if math.isfinite(b) and math.isfinite(o)]
                base = np.array([b for b, _ in pairs])
                other = np.array([o for _, o in pairs])
                red = self.reduction_pct(m.key, c)
                q25, q50, q75 = _quantiles(red[np.isfinite(red)])
                out.append(
                    {
                        "controller": c,
                        "baseline": self.baseline,
                        "metric": m.key,
                        "unit": m.unit,
                        "n": len(pairs),
                        "lower": int(np.sum(other < base)),
                        "baseline_median": float(np.median(base)) if pairs else math.nan,
                        "median": float(np.median(other)) if pairs else math.nan,
                        "median_reduction_pct": q50,
                        "reduction_q25_pct": q25,
                        "reduction_q75_pct": q75,
                        "reduction_iqr_pct": q75 - q25,
                    }
                )
        return out

    def estimating(self) -> list[str]:
        """The controllers whose runs report a mass estimate (CMC's m̂_O, an adaptive PC's
        payloads)."""
        return [
            c
            for c in self.controllers
            if any(math.isfinite(r.mass_error_pct()) for r in self.runs[c])
        ]

    def mass_error_summary(self) -> dict[str, tuple[float, float]]:
        """Per controller, the median and the largest absolute final mass estimate error (%)
        over the variants counted in the summary."""
        out = {}
        for c in self.controllers:
            errors = np.array(
                [self.runs[c][i].mass_error_pct() for i in range(len(self.variants)) if self.ok(i)]
            )
            errors = np.abs(errors[np.isfinite(errors)])
            out[c] = (
                (float(np.median(errors)), float(errors.max())) if errors.size else (math.nan,) * 2
            )
        return out

    def to_csv(self, path: Path | str) -> Path:
        """Writes :meth:`rows` (one line per variant; metrics in their own units)."""
        return write_csv(Path(path), self.rows())

    def summary_csv(self, path: Path | str) -> Path:
        """Writes :meth:`summary` (one line per controller and metric)."""
        return write_csv(Path(path), self.summary())

    def summary_markdown(self) -> str:
        """The summary table in markdown, with the variants left out and the mass errors."""
        names = {c: c.upper() for c in self.controllers}
        lines = []
        for c in self.controllers[1:]:
            b, o = names[self.baseline], names[c]
            lines += [
                f"| metric (over the run) | unit | {b} median | {o} median | {o} lower in "
                f"| median reduction 1 − {o}/{b} | 25th–75th percentile |",
                "|---|---|---|---|---|---|---|",
            ]
            specs = {m.key: m for m in self.metrics}
            for s in self.summary():
                if s["controller"] != c:
                    continue
                m = specs[str(s["metric"])]
                lines.append(
                    f"| {m.label} | {m.shown_unit} | {_fmt(m.scale * float(s['baseline_median']))}"
                    f" | {_fmt(m.scale * float(s['median']))} | {s['lower']} of {s['n']} "
                    f"| **{_pct(float(s['median_reduction_pct']))}** "
                    f"| {_pct(float(s['reduction_q25_pct']))} to "
                    f"{_pct(float(s['reduction_q75_pct']))} |"
                )
            lines.append("")
        mass = self.mass_error_summary()
        estimating = self.estimating()
        parts = []
        for c in estimating:
            part = f"{names[c]} {_fmt(mass[c][0], 2)} % and {_fmt(mass[c][1], 2)} %"
            flags = [self.runs[c][i].metrics.get("mass_converged") for i in self.counted()]
            if any(f is not None for f in flags):
                part += (
                    f", within ±1.5 % over the last 2 s (mass_converged) in "
                    f"{sum(f is True for f in flags)} of {len(flags)}"
                )
            parts.append(part)
        parts += [f"{names[c]} has none" for c in self.controllers if c not in estimating]
        payload = any(
            math.isnan(r.value("mass_estimate_final_kg"))
            and math.isfinite(r.value("payload_mass_estimate_final_kg"))
            for c in estimating
            for r in self.runs[c]
        )
        lines.append(
            "Final mass estimate error, median and largest |error| over the variants: "
            + "; ".join(parts)
            + (" (a PC run's estimate: its two arms' half payloads summed)" if payload else "")
            + "."
        )
        n = len(self.variants)
        bad = [
            f"{v.name} ({self.status(i)})" for i, v in enumerate(self.variants) if not self.ok(i)
        ]
        length = "each scenario's duration" if self.duration is None else f"{self.duration:g} s"
        lines.append(
            f"{n - len(bad)} of {n} variants counted ({length} per run); "
            + (
                "left out, a run did not complete: " + ", ".join(bad)
                if bad
                else "every run completed"
            )
            + "."
        )
        return "\n".join(lines) + "\n"

    def to_markdown(self) -> str:
        """The summary table, then one row per variant (each metric as baseline / other)."""
        names = [c.upper() for c in self.controllers]
        head = ["variant", "mass (kg)", "com (mm)", "guess", "noise seed"]
        head += [f"{m.label} ({m.shown_unit}) {' / '.join(names)}" for m in self.metrics]
        estimating = self.estimating()
        head += [f"{c.upper()} mass error (%)" for c in estimating] + ["status"]
        lines = [
            "## Summary",
            "",
            self.summary_markdown(),
            "## Per variant",
            "",
            "| " + " | ".join(head) + " |",
            "|" + "---|" * len(head),
        ]
        for i, v in enumerate(self.variants):
            com = ", ".join(f"{1e3 * x:g}" for x in v.com_m)
            cells = [
                v.name,
                f"{v.mass_kg:g}",
                f"({com})",
                f"{100 * v.guess_ratio:g} %",
                "off" if v.noise_seed is None else str(v.noise_seed),
            ]
            for m in self.metrics:
                cells.append(
                    " / ".join(
                        _fmt(m.scale * self.runs[c][i].value(m.key)) for c in self.controllers
                    )
                )
            cells += [_fmt(self.runs[c][i].mass_error_pct(), 2) for c in estimating]
            cells.append(self.status(i))
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines) + "\n"

    def plot(self, path: Path | str | None = None) -> Figure:
        """One panel per metric: the baseline (PC) on x, the other controller (CMC) on y, one
        point per counted variant (colour: mass; triangles: noisy sensors), the diagonal drawn
        (below it the other controller is lower). Log axes where the values span more than a
        factor of three. Saved to `path` when given; needs matplotlib (the ``plot`` extra)."""
        from matplotlib import colormaps
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize
        from matplotlib.figure import Figure
        from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

        other = self.controllers[1]
        cols = 3
        rows = math.ceil(len(self.metrics) / cols)
        fig = Figure(figsize=(4.0 * cols, 3.7 * rows), layout="constrained")
        axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
        masses = np.array([v.mass_kg for v in self.variants])
        norm = Normalize(masses.min(), masses.max() if masses.max() > masses.min() else None)
        cmap = colormaps["viridis"]
        ok = np.array([self.ok(i) for i in range(len(self.variants))], dtype=bool)
        noisy = np.array([v.noise for v in self.variants], dtype=bool)
        summary = {s["metric"]: s for s in self.summary() if s["controller"] == other}
        for ax, m in zip(axes, self.metrics, strict=False):
            x = np.array([m.scale * r.value(m.key) for r in self.runs[self.baseline]])
            y = np.array([m.scale * r.value(m.key) for r in self.runs[other]])
            keep = ok & np.isfinite(x) & np.isfinite(y)
            for marker, sel in (("o", keep & ~noisy), ("^", keep & noisy)):
                ax.scatter(x[sel], y[sel], c=cmap(norm(masses[sel])), marker=marker, s=28, zorder=3)
            values = np.concatenate([x[keep], y[keep]])
            if values.size:
                lo, hi = float(values.min()), float(values.max())
                log = lo > 0.0 and hi / lo > 3.0
                if log:
                    lo, hi = lo / 1.25, hi * 1.25
                    ax.set_xscale("log")
                    ax.set_yscale("log")
                    for axis in (ax.xaxis, ax.yaxis):
                        axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
                        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
                        axis.set_minor_formatter(NullFormatter())
                else:
                    pad = 0.08 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.1
                    lo, hi = lo - pad, hi + pad
                ax.plot([lo, hi], [lo, hi], color="0.4", lw=1.0, ls="--", zorder=2)
                ax.set_xlim(lo, hi)
                ax.set_ylim(lo, hi)
                ax.set_aspect("equal", adjustable="box")
            s = summary[m.key]
            ax.set_title(
                f"{m.label}\n{other.upper()} lower in {s['lower']} of {s['n']}, median "
                f"{_pct(float(s['median_reduction_pct']))}",
                fontsize=9,
            )
            ax.set_xlabel(f"{self.baseline.upper()} [{m.shown_unit}]")
            ax.set_ylabel(f"{other.upper()} [{m.shown_unit}]")
            ax.grid(True, alpha=0.3, which="both")
        for ax in axes[len(self.metrics) :]:
            ax.set_visible(False)
        fig.colorbar(
            ScalarMappable(norm=norm, cmap=cmap),
            ax=list(axes[: len(self.metrics)]),
            label="object mass [kg] (triangles: noisy sensors)",
            shrink=0.6,
        )
        fig.suptitle(
            f"{other.upper()} against {self.baseline.upper()} over {int(ok.sum())} variants "
            "(below the diagonal: lower)"
        )
        if path is not None:
            fig.savefig(path, dpi=110)
        return fig

    def __repr__(self) -> str:
        other = self.controllers[1]
        lower = ", ".join(
            f"{s['metric']} {s['lower']}/{s['n']}"
            for s in self.summary()
            if s["controller"] == other
        )
        return (
            f"Comparison({len(self.variants)} variants, {' vs '.join(self.controllers)}, "
            f"{len(self.excluded)} excluded; {other} lower in: {lower})"
        )


def compare(
    variants: Iterable[Variant] | None = None,
    controllers: Sequence[str] = ("pc", "cmc"),
    workers: int | None = None,
    progress: bool | None = None,
    duration: float | None = None,
) -> Comparison:
    """Runs every controller on every variant (default: :func:`variants` of ``paper``) with
    :func:`dualarm.run_many`, `workers` at a time (default one per CPU), with a tqdm progress bar
    on stderr (`progress` None: only on a terminal); `duration` (s), when given, replaces every
    run's length. Only the metrics of each run are kept. Ctrl-C stops the runs and returns what
    was computed (the unfinished runs flagged ``interrupted``). Raises ValueError on a bad
    override."""
    chosen = _default_variants() if variants is None else list(variants)
    controllers = tuple(controllers)
    if len(controllers) < 2:
        raise ValueError(f"controllers: need at least two, got {list(controllers)}")
    if workers is None:
        workers = os.cpu_count() or 1
    if workers < 1:
        raise ValueError(f"workers: must be at least 1, got {workers}")
    jobs = [(i, c) for i in range(len(chosen)) for c in controllers]
    scenarios = [chosen[i].scenario(controller=c, duration=duration) for i, c in jobs]
    runs = {c: [_not_run() for _ in chosen] for c in controllers}
    start = time.perf_counter()
    # Batches bound the memory the runs' arrays take (about 20 MB per 12 s run) to a few dozen
    # runs at a time; only the metrics are kept.
    batch = 8 * workers
    bar = progress_bar(len(jobs), "compare", "run", progress)
    try:
        for lo in range(0, len(jobs), batch):
            part = jobs[lo : lo + batch]

            def done(k: int, part: list[tuple[int, str]] = part) -> None:
                i, c = part[k]
                bar.set_postfix_str(f"{chosen[i].name} {c}", refresh=False)
                bar.update(1)

            results = run_many(scenarios[lo : lo + batch], workers=workers, on_done=done)
            interrupted = False
            for (i, c), result in zip(part, results, strict=True):
                runs[c][i] = RunSummary.of(result)
                interrupted |= not result.completed and result.error is None
            if interrupted:
                break
    except KeyboardInterrupt:
        pass  # between two batches: keep what was computed, as run_many does
    finally:
        bar.close()
    return Comparison(
        chosen,
        controllers,
        runs,
        duration=duration,
        wall_s=time.perf_counter() - start,
        metrics=available_metrics(controllers),
    )
