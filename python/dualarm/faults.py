"""The built-in faults on a scenario, under PC and CMC, against the fault-free runs.

``dualarm.faults.study()`` (and ``dualarm faults``) runs every case of ``fault_cases()`` (a sensor
noise burst or bias, a frozen sensor, a wrist dropout, a valve losing 30 % of its flow or stuck,
the supply dropping to 150 bar, 50 kg added to the object; the scenario's ``[[faults]]`` entries,
applied around the environment so that the controller is never told) and reports for each the
peak position error and the peak internal force from the fault's start on, against the
fault-free run's over the same time, and the recovery time: from the fault's end (an added mass:
its arrival), the time after which every 1 s window's RMS position error is within 1.2 × the
fault-free run's in the same window. A case is within the bounds of ``crates/sim/tests/faults.rs``
when the peaks stay within 3 × and 2 × and it recovers within 2 s.

`controllers` are registry names or the comparison's configurations (``"cmc-wrist"``: CMC with the
wrist-sensor estimator of the object, :data:`dualarm.comparison.objects.CONFIGURATIONS`); each is
compared with its own fault-free run.

``study(combinations=True)`` (``dualarm faults --combinations``) runs instead the combinations of
``fault_combinations()``, two cases at once (a sensor's fault and a valve's or the supply's), from
the first one's start to the last one's end, against twice the bounds (:data:`COMBINED_FACTOR`).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass

import numpy as np

from dualarm._core import Scenario, fault_cases, fault_combinations
from dualarm.simulation import Result, run_many

#: A window's RMS counts as recovered within this factor of the fault-free run's.
RECOVERY_FACTOR = 1.2
#: The bounds of one fault: peak position error and peak internal force against the fault-free
#: run's, and the recovery time (s).
BOUNDS = (3.0, 2.0, 2.0)
#: Two faults at once are held to this multiple of :data:`BOUNDS`.
COMBINED_FACTOR = 2.0


@dataclass(frozen=True)
class FaultOutcome:
    """One fault case under one controller."""

    case: str
    controller: str
    completed: bool
    #: Whether the run was stopped by Ctrl-C (not completed, and no error).
    interrupted: bool
    peak_error_m: float
    peak_error_ratio: float
    peak_internal_force_n: float
    peak_internal_force_ratio: float
    #: Seconds from the fault's end until every later 1 s window is recovered; None if never.
    recovery_s: float | None
    #: Whether it completed within :data:`BOUNDS` (times :data:`COMBINED_FACTOR` for two faults).
    within_bounds: bool


def _windows(result: Result) -> np.ndarray:
    """RMS of the position error's norm over each whole second of the run."""
    t = result.arrays["time"]
    if len(t) < 2:
        return np.zeros(0)
    per = round(1.0 / (t[1] - t[0]))
    e = np.linalg.norm(result.arrays["position_error"], axis=1)
    n = len(e) // per
    return np.sqrt((e[: per * n] ** 2).reshape(n, per).mean(axis=1))


def _peaks(result: Result, start: float) -> tuple[float, float]:
    """Peak position error norm and internal force component from `start` on (0 if none)."""
    after = result.arrays["time"] >= start
    if not after.any():
        return 0.0, 0.0
    e = np.linalg.norm(result.arrays["position_error"][after], axis=1).max()
    f = np.abs(result.arrays["internal_wrench_excess"][after, :3]).max()
    return float(e), float(f)


def _recovery(windows: np.ndarray, clean: np.ndarray, end: float) -> float | None:
    """Seconds after `end` from which every window is within the factor of the clean run's;
    None if that never happens, or the run ended before the fault-free one did."""
    if len(windows) < len(clean):
        return None
    ok = windows[: len(clean)] <= RECOVERY_FACTOR * clean
    first = int(np.ceil(end))
    for w in range(first, len(windows)):
        if ok[w:].all():
            return max(0.0, w - end)
    return None


def cases(combinations: bool = False) -> list[tuple[str, list[str]]]:
    """The built-in cases as (name, their ``[[faults]]`` entries): each of ``fault_cases()``
    alone, or the combinations of ``fault_combinations()``, named by their cases joined by
    " + "."""
    entries = dict(fault_cases())
    if not combinations:
        return [(name, [entry]) for name, entry in entries.items()]
    return [(" + ".join(pair), [entries[n] for n in pair]) for pair in fault_combinations()]


def _window(entries: list[str]) -> tuple[float, float]:
    """The first fault's start and the last one's end (an added mass: its arrival)."""
    faults = [tomllib.loads(e) for e in entries]
    ends = [f["start"] if f["kind"] == "mass_added" else f["start"] + f["duration"] for f in faults]
    return min(f["start"] for f in faults), max(ends)


def study(
    base: str = "paper",
    controllers: tuple[str, ...] = ("pc", "cmc"),
    workers: int | None = None,
    progress: bool | None = None,
    combinations: bool = False,
) -> list[FaultOutcome]:
    """Runs every built-in fault case on `base` under each controller (a registry name or a
    comparison configuration such as ``"cmc-wrist"``; or, with `combinations`, every combination
    of two), and the fault-free runs; `progress` shows a bar of the runs (None: only on a
    terminal)."""
    from dualarm.comparison.objects import configuration

    chosen = cases(combinations)
    scenarios = [Scenario.load(base)] + [
        Scenario.from_toml(f'extends = "{base}"\n' + "".join(f"[[faults]]\n{e}\n" for e in entries))
        for _, entries in chosen
    ]
    bounds = [(COMBINED_FACTOR if combinations else 1.0) * b for b in BOUNDS]
    out = []
    for controller in controllers:
        kind, overrides = configuration(controller)
        runs = [s.with_overrides(overrides) for s in scenarios] if overrides else scenarios
        results = run_many(runs, kind, workers, progress=progress)
        clean, clean_windows = results[0], _windows(results[0])
        for (name, entries), r in zip(chosen, results[1:], strict=True):
            start, end = _window(entries)
            peaks, clean_peaks = _peaks(r, start), _peaks(clean, start)
            ratios = (peaks[0] / clean_peaks[0], peaks[1] / clean_peaks[1])
            recovery = _recovery(_windows(r), clean_windows, end)
            out.append(
                FaultOutcome(
                    case=name,
                    controller=controller,
                    completed=r.completed,
                    interrupted=not r.completed and r.error is None,
                    peak_error_m=peaks[0],
                    peak_error_ratio=ratios[0],
                    peak_internal_force_n=peaks[1],
                    peak_internal_force_ratio=ratios[1],
                    recovery_s=recovery,
                    within_bounds=r.completed
                    and ratios[0] <= bounds[0]
                    and ratios[1] <= bounds[1]
                    and recovery is not None
                    and recovery <= bounds[2],
                )
            )
    return out


def _label(controller: str) -> str:
    """How the table and the figure name a controller or configuration: PC, CMC, CMC (wrist)."""
    from dualarm.comparison.objects import LABELS

    return LABELS.get(controller, controller.upper())


def markdown(outcomes: list[FaultOutcome]) -> str:
    """The table ``dualarm faults`` prints: fault | PC | CMC, each its peak error, peak internal
    force (with their ratios to the fault-free run's) and recovery time."""
    controllers = list(dict.fromkeys(o.controller for o in outcomes))
    cases = list(dict.fromkeys(o.case for o in outcomes))
    by = {(o.case, o.controller): o for o in outcomes}
    what = "peak error, peak internal force, recovery"
    head = " | ".join(f"{_label(c)}: {what}" for c in controllers)
    lines = [f"| fault | {head} |", "|---|" + "---|" * len(controllers)]
    for case in cases:
        cells = []
        for c in controllers:
            o = by[case, c]
            rec = "not within 1.2× by the end" if o.recovery_s is None else f"{o.recovery_s:.1f} s"
            done = "" if o.completed else " (stopped)"
            cells.append(
                f"{1e3 * o.peak_error_m:.2f} mm ({o.peak_error_ratio:.2f}×), "
                f"{o.peak_internal_force_n:.0f} N ({o.peak_internal_force_ratio:.2f}×), {rec}{done}"
            )
        lines.append(f"| {case} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot(  # noqa: ANN201 (a Figure)
    outcomes: list[FaultOutcome], path: str | None = None, factor: float = 1.0
):
    """Peak position error and peak internal force of every case against the fault-free run's,
    one bar per controller; the bounds (3× and 2×, times `factor`) dashed."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    controllers = list(dict.fromkeys(o.controller for o in outcomes))
    cases = list(dict.fromkeys(o.case for o in outcomes))
    by = {(o.case, o.controller): o for o in outcomes}
    fig = Figure(figsize=(10, 5.5))
    axes = fig.subplots(1, 2, sharey=True)
    y = np.arange(len(cases))
    height = 0.8 / len(controllers)
    for ax, field, bound, label in (
        (axes[0], "peak_error_ratio", factor * BOUNDS[0], "peak position error / fault-free"),
        (
            axes[1],
            "peak_internal_force_ratio",
            factor * BOUNDS[1],
            "peak internal force / fault-free",
        ),
    ):
        for k, c in enumerate(controllers):
            values = [getattr(by[case, c], field) for case in cases]
            ax.barh(y + k * height, values, height, label=_label(c))
        ax.axvline(1.0, color="k", lw=0.6)
        ax.axvline(bound, color="k", ls="--", lw=0.8)
        ax.set_xlabel(label)
    axes[0].set_yticks(y + 0.4 - height / 2, cases)
    axes[0].invert_yaxis()
    axes[0].legend()
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
