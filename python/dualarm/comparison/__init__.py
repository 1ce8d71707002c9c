"""The comparison over many objects: PC against CMC, with each of its estimators of the object, on a
built-in set of object variants.

``dualarm.compare()`` runs every controller on every :class:`Variant` of :func:`variants` (object
masses of 200-600 kg with the inertia scaled with the mass, centres of mass up to 5 cm off {O},
initial guesses at 50-150 % of each variant's truth, sensor noise off and on with different
seeds) in parallel with :func:`dualarm.run_many` (by default PC, CMC and ``cmc-wrist``: CMC with
the wrist-sensor estimator, a label of :data:`.objects.CONFIGURATIONS`), and returns a
:class:`Comparison`: one row per variant, and per metric in how many variants CMC is lower than
PC, the median reduction ``1 - cmc / pc`` and its spread (25th and 75th percentiles). It writes
them as CSV and markdown and draws one panel per metric, PC against CMC per variant with the
diagonal.

``dualarm compare --out DIR`` does the same from the command line.

The comparison is three parts: what is compared (:mod:`.objects`: the variants), the runs
(:mod:`.runs`: each controller on each variant, and what they measure) and the reports
(:mod:`.reports`: markdown and the figure); :mod:`.metrics` names the metrics compared.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterable, Sequence

from dualarm.comparison.metrics import METRICS, MetricSpec, available_metrics
from dualarm.comparison.objects import NOISE, Variant
from dualarm.comparison.objects import variants as default_variants
from dualarm.comparison.reports import Comparison
from dualarm.comparison.runs import ComparisonRuns, RunSummary, run_summaries

#: The built-in variants (`compare`'s own argument of that name shadows it there).
variants = default_variants

__all__ = [
    "METRICS",
    "NOISE",
    "Comparison",
    "ComparisonRuns",
    "MetricSpec",
    "RunSummary",
    "Variant",
    "available_metrics",
    "compare",
    "variants",
]


def compare(
    variants: Iterable[Variant] | None = None,
    controllers: Sequence[str] = ("pc", "cmc", "cmc-wrist"),
    workers: int | None = None,
    progress: bool | None = None,
    duration: float | None = None,
) -> Comparison:
    """Runs every controller (a registry name or a :data:`.objects.CONFIGURATIONS` label; the
    first is the baseline) on every variant (default: :func:`variants` of ``paper``) with
    :func:`dualarm.run_many`, `workers` at a time (default one per CPU), with a tqdm progress bar
    on stderr (`progress` None: only on a terminal); `duration` (s), when given, replaces every
    run's length. Only the metrics of each run are kept. Ctrl-C stops the runs and returns what
    was computed (the unfinished runs flagged ``interrupted``). Raises ValueError on a bad
    override."""
    chosen = default_variants() if variants is None else list(variants)
    controllers = tuple(controllers)
    if len(controllers) < 2:
        raise ValueError(f"controllers: need at least two, got {list(controllers)}")
    if workers is None:
        workers = os.cpu_count() or 1
    if workers < 1:
        raise ValueError(f"workers: must be at least 1, got {workers}")
    start = time.perf_counter()
    runs = run_summaries(chosen, controllers, workers, progress, duration)
    return Comparison(
        chosen,
        controllers,
        runs,
        duration=duration,
        wall_s=time.perf_counter() - start,
        metrics=available_metrics(controllers),
    )
