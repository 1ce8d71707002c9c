"""The paper's experiment (``dualarm reproduce``): Table II's columns (:data:`table_ii.VARIANTS`)
run on ``paper`` one after another, then written to a folder as one: each run's result under its
key (``pc.npz`` and ``pc.json``, ...), ``metrics.json`` (every run's metrics, CMC's reductions
against both PC baselines, the table and the paper's values), ``table_ii.md`` and Figs. 7-9.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dualarm import table_ii
from dualarm._core import Scenario
from dualarm.files import deferred_interrupt, write_json, write_text
from dualarm.simulation import Result, Simulator


@dataclass
class Reproduction:
    """What :func:`reproduce` ran and wrote."""

    #: Each variant's result by its key, in the order of :data:`table_ii.VARIANTS`, up to the
    #: first that did not finish.
    runs: dict[str, Result]
    #: What ``metrics.json`` holds.
    summary: dict[str, Any]
    #: Table II in markdown, as ``table_ii.md`` holds it; empty when a run did not finish.
    table: str

    @property
    def unfinished(self) -> table_ii.Variant | None:
        """The variant whose run did not finish (Ctrl-C or a plant failure), or None."""
        return _unfinished(self.runs)


def _unfinished(runs: dict[str, Result]) -> table_ii.Variant | None:
    return next((v for v in table_ii.VARIANTS if v.key in runs and not runs[v.key].completed), None)


def run_variants() -> dict[str, Result]:
    """Runs Table II's variants on ``paper`` in order, up to the first that does not finish
    (Ctrl-C stops the run in progress, keeping what it computed, and the ones after it)."""
    base = Scenario.load("paper")
    runs = {}
    for k, v in enumerate(table_ii.VARIANTS, start=1):
        scenario = base.with_overrides(v.overrides) if v.overrides else base
        label = f"{v.label} {k}/{len(table_ii.VARIANTS)}"
        runs[v.key] = Simulator(scenario).run(
            controller=v.controller, label=label, raise_on_error=False
        )
        if not runs[v.key].completed:
            break
    return runs


def summarize(runs: dict[str, Result], wall_s: float) -> dict[str, Any]:
    """``metrics.json`` of a reproduction whose runs all finished: each run's metrics by its key,
    the variants, CMC's reductions against PC and PC-adaptive (``reduction_pct``,
    ``reduction_pct_vs_pc-adaptive``), Table II's rows, the paper's values and `wall_s`."""
    metrics = {key: run.metrics() for key, run in runs.items()}
    reduction = {
        baseline: {
            name: table_ii.reduction(metrics[baseline][key], metrics["cmc"][key])
            for name, key in table_ii.REDUCTION_KEYS.items()
        }
        for baseline in ("pc", "pc-adaptive")
    }
    return {
        **metrics,
        "variants": {
            v.key: {"controller": v.controller, "overrides": v.overrides, "label": v.label}
            for v in table_ii.VARIANTS
        },
        "reduction_pct": reduction["pc"],
        "reduction_pct_vs_pc-adaptive": reduction["pc-adaptive"],
        "table_ii": table_ii.rows(metrics),
        "paper": table_ii.PAPER,
        "completed": True,
        "wall_s": wall_s,
    }


def reproduce(out: Path, plots: bool = True) -> Reproduction:
    """Runs Table II's variants (:func:`run_variants`) and writes them to the folder `out`, with
    Figs. 7-9 when `plots` (matplotlib). When a run does not finish, the runs made (its partial
    log included) and a ``metrics.json`` of its metrics with ``completed`` false are written, and
    nothing is compared. A Ctrl-C while the folder is written is held until it is complete, then
    raised as :class:`~dualarm.errors.HeldInterrupt`."""
    start = time.perf_counter()
    runs = run_variants()
    unfinished = _unfinished(runs)
    if unfinished is None:
        summary = summarize(runs, time.perf_counter() - start)
        true_mass = float(summary["cmc"]["true_mass_kg"])
        table = table_ii.markdown(summary["table_ii"], true_mass)
    else:
        summary = {unfinished.key: runs[unfinished.key].metrics(), "completed": False}
        table = ""
    with deferred_interrupt():
        for key, run in runs.items():
            run.save(out / key, overwrite=True)
        write_json(out / "metrics.json", summary)
        if table:
            write_text(out / "table_ii.md", table)
        if plots and unfinished is None:
            from dualarm.plots import plot_fig7, plot_fig8, plot_fig9

            pc, cmc = runs["pc"].arrays, runs["cmc"].arrays
            hold = runs["cmc"].scenario.motion_start
            plot_fig7(pc, cmc, out / "fig7.png", hold)
            plot_fig8(pc, cmc, out / "fig8.png", hold)
            plot_fig9(cmc, true_mass, out / "fig9.png", hold, wrist=runs["cmc_wrist"].arrays)
    return Reproduction(runs, summary, table)
