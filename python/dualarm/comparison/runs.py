"""The runs of a comparison: each controller on each variant (:func:`run_summaries`), what is kept
of each run (:class:`RunSummary`), and what they measure together (:class:`ComparisonRuns`: which
variants count, the reductions, the rows and the summary, as CSV)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dualarm.comparison.metrics import METRICS, MetricSpec
from dualarm.comparison.objects import Variant
from dualarm.files import write_csv
from dualarm.progress import bar as progress_bar
from dualarm.simulation import Result, run_many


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


@dataclass
class ComparisonRuns:
    """The runs of a comparison: PC against CMC (the first controller against each other one)
    over many variants, and what they measure (:class:`Comparison` adds the reports).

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


def run_summaries(
    chosen: Sequence[Variant],
    controllers: Sequence[str],
    workers: int,
    progress: bool | None,
    duration: float | None,
) -> dict[str, list[RunSummary]]:
    """Runs every controller on every variant of `chosen` with :func:`dualarm.run_many`, `workers`
    at a time, `duration` (s) replacing every run's length when given, and keeps each run's
    :class:`RunSummary` (by controller, in the variants' order). Ctrl-C stops the runs; those
    not finished or not started are kept ``interrupted``."""
    jobs = [(i, c) for i in range(len(chosen)) for c in controllers]
    scenarios = [chosen[i].scenario(controller=c, duration=duration) for i, c in jobs]
    runs = {c: [_not_run() for _ in chosen] for c in controllers}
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
    return runs
