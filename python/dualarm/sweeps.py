"""Sweeps: one scenario run over a grid (or a list) of overrides, here or on a cluster.

``dualarm.sweep("paper", grid={"object.mass": [300, 400, 500]}, controller="cmc")`` runs every
variant and returns a :class:`Sweep`: one row per variant, the varied keys as columns beside
the run's status and every metric, written as CSV (and parquet with pyarrow). Each run is
bit-identical to the same variant run alone, whatever the workers.

Without an executor the runs go through :func:`dualarm.run_many` (threads: the loop releases the
GIL), in batches so that only the batch's logs are in memory at once. With any
``concurrent.futures.Executor`` they go wherever it sends them: a ``ProcessPoolExecutor``, or a
Dask cluster through ``distributed.Client(...).get_executor()``. The scenarios travel as TOML
text (``Scenario`` pickles through it) and the results come back as metrics (and logs, with
``keep_logs``); Ctrl-C cancels the futures not yet run.
"""

from __future__ import annotations

import itertools
import os
import time
from collections.abc import Iterable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from dualarm._core import Scenario
from dualarm.comparison import RunSummary
from dualarm.files import write_csv, write_new
from dualarm.progress import bar as progress_bar
from dualarm.simulation import Result, Simulator, run_many

if TYPE_CHECKING:
    import pandas as pd
    from tqdm import tqdm


@dataclass
class Sweep:
    """What :func:`dualarm.sweep` returns: each variant's overrides, status and metrics."""

    scenario: str
    controller: str | None
    keys: list[str]
    variants: list[dict[str, object]]
    runs: list[RunSummary]
    #: Each variant's full result, in the variants' order, when the sweep kept the logs (else
    #: empty); None for a variant a Ctrl-C left unrun.
    results: list[Result | None] = field(default_factory=list)
    wall_s: float = 0.0

    def rows(self) -> list[dict[str, object]]:
        """One dict per variant: its varied keys, ``status``, then every metric its run reports
        (a metric another variant's run lacks is left empty)."""
        metric_keys = list(dict.fromkeys(k for r in self.runs for k in r.metrics))
        return [
            {
                **{k: v.get(k) for k in self.keys},
                "status": r.status,
                **{k: r.metrics.get(k) for k in metric_keys},
            }
            for v, r in zip(self.variants, self.runs, strict=True)
        ]

    def to_csv(self, path: Path | str) -> Path:
        """Writes :meth:`rows` as CSV, one line per variant."""
        return write_csv(Path(path), self.rows())

    def to_dataframe(self) -> pd.DataFrame:
        """:meth:`rows` as a pandas DataFrame (the ``pandas`` extra)."""
        import pandas as pd

        return pd.DataFrame(self.rows())

    def to_parquet(self, path: Path | str) -> Path:
        """Writes :meth:`rows` as parquet; needs pandas and pyarrow."""
        path = Path(path)
        frame = self.to_dataframe()
        # A list-valued override (a gain vector) is one cell: parquet wants one type per column.
        for k in self.keys:
            if any(isinstance(v, list | dict) for v in frame[k]):
                frame[k] = frame[k].map(str)
        return write_new(path, lambda p: frame.to_parquet(p, index=False), overwrite=True)

    def __repr__(self) -> str:
        done = sum(r.ok for r in self.runs)
        return (
            f"Sweep({self.scenario!r}, controller={self.controller!r}, keys={self.keys}, "
            f"{done}/{len(self.runs)} runs ok, wall {self.wall_s:.1f} s)"
        )


def grid_variants(grid: Mapping[str, Sequence[object]]) -> list[dict[str, object]]:
    """Every combination of the grid's values, the first key varying slowest."""
    keys = list(grid)
    for k in keys:
        if isinstance(grid[k], str | bytes) or not isinstance(grid[k], Sequence) or not grid[k]:
            raise ValueError(f"grid[{k!r}]: needs a non-empty list of values")
    return [dict(zip(keys, values, strict=True)) for values in itertools.product(*grid.values())]


def sweep(
    scenario: Scenario | str,
    grid: Mapping[str, Sequence[object]] | None = None,
    variants: Iterable[Mapping[str, object]] | None = None,
    controller: str | None = None,
    executor: Executor | None = None,
    workers: int | None = None,
    keep_logs: bool = False,
    progress: bool | None = None,
) -> Sweep:
    """Runs `scenario` once per variant: the combinations of `grid` (dotted key → values) or the
    override dicts of `variants`, each validated before any run starts (a bad one raises
    ``ScenarioError`` naming its key). `controller` overrides ``controller.kind``.

    `executor` (any ``concurrent.futures.Executor``, a Dask ``Client.get_executor()`` included)
    runs them wherever it sends them; without one, `workers` threads here (default one per
    CPU). `keep_logs` keeps each run's full :class:`~dualarm.Result` (memory: about 20 MB per
    12 s run); otherwise only the metrics. `progress` shows the runs done and the ETA (None:
    only on a terminal). Ctrl-C stops the sweep; the variants not run are ``interrupted``."""
    if (grid is None) == (variants is None):
        raise ValueError("sweep: give exactly one of grid= and variants=")
    chosen = grid_variants(grid) if grid is not None else [dict(v) for v in variants or []]
    if not chosen:
        raise ValueError("sweep: no variants")
    base = Scenario.load(scenario) if isinstance(scenario, str) else scenario
    scenarios = [base.with_overrides(v) for v in chosen]
    keys = list(dict.fromkeys(k for v in chosen for k in v))
    runs = [RunSummary(False, None, {}) for _ in chosen]
    results: list[Result | None] = [None] * len(chosen)
    start = time.perf_counter()
    bar = progress_bar(len(chosen), f"sweep {base.name}", "run", progress)
    with bar:
        if executor is None:
            _run_here(scenarios, controller, workers, runs, results, keep_logs, bar)
        else:
            _run_on(executor, scenarios, controller, runs, results, keep_logs, bar)
    return Sweep(
        scenario=base.name,
        controller=controller,
        keys=keys,
        variants=chosen,
        runs=runs,
        results=results if keep_logs else [],
        wall_s=time.perf_counter() - start,
    )


def run_variant(
    scenario: Scenario, controller: str | None, keep_log: bool
) -> tuple[RunSummary, Result | None]:
    """One variant's run as an executor runs it (a top-level function, so that it pickles): its
    summary, and its result when `keep_log`."""
    result = Simulator(scenario).run(controller, progress=False, raise_on_error=False)
    return RunSummary.of(result), result if keep_log else None


def _run_here(
    scenarios: list[Scenario],
    controller: str | None,
    workers: int | None,
    runs: list[RunSummary],
    results: list[Result | None],
    keep_logs: bool,
    bar: tqdm,
) -> None:
    # Batches bound the logs in memory to a few dozen runs; only the metrics outlive a batch.
    batch = 8 * (workers or os.cpu_count() or 1)
    for lo in range(0, len(scenarios), batch):
        part = run_many(
            scenarios[lo : lo + batch],
            controller,
            workers,
            on_done=lambda _: bar.update(1),
        )
        for k, result in enumerate(part):
            runs[lo + k] = RunSummary.of(result)
            if keep_logs:
                results[lo + k] = result
        if any(not r.completed and r.error is None for r in part):
            return  # Ctrl-C: run_many stopped the batch


def _run_on(
    executor: Executor,
    scenarios: list[Scenario],
    controller: str | None,
    runs: list[RunSummary],
    results: list[Result | None],
    keep_logs: bool,
    bar: tqdm,
) -> None:
    futures = {
        executor.submit(run_variant, s, controller, keep_logs): i for i, s in enumerate(scenarios)
    }
    pending = set(futures)
    try:
        while pending:
            # Short waits: a wait without a timeout would hold Ctrl-C until it returns.
            done, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
            for f in done:
                runs[futures[f]], results[futures[f]] = f.result()
                bar.update(1)
    except KeyboardInterrupt:
        for f in pending:
            f.cancel()
