"""Closed-loop runs: ``Simulator(scenario).run()`` returns a :class:`Result`.

Controller kinds: ``vdc`` (one arm carrying a payload), ``pc`` (separate position control of both
arms), ``pc-adaptive`` and ``cmc`` (compliance motion control of the held object). The loop runs
in Rust in chunks with the GIL released; between chunks Python updates the progress bar and
checks for Ctrl-C, which stops the run cleanly and keeps what was computed.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import socket
import threading
import time
import zipfile
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dualarm._core import Run as CoreRun
from dualarm._core import (
    Scenario,
    Snapshot,
    __git_dirty__,
    __git_revision__,
    __version__,
    channel_info,
)
from dualarm.errors import Error, ResultFileError
from dualarm.files import deferred_interrupt, refuse_existing, write_new, write_text
from dualarm.progress import bar as progress_bar
from dualarm.progress import logger

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

#: Ticks per chunk between progress reports and signal checks (0.25 s of simulated time).
CHUNK = 250

#: The layout of a saved result; :meth:`Result.load` reads this and every earlier one.
#: 1: provenance at the top level of the JSON; 2: in its ``manifest``, with time, host and
#: whether the build had local changes; 3: a streamed log's ``chunks`` beside it; 4: each array
#: of shape (ticks, *shape), its channel's declared shape (until 3, each row was kept flat).
FORMAT_VERSION = 4


class SimulationError(Error, RuntimeError):
    """A run that stopped early: the plant failed, or the loop's watch found what makes the rest
    of the run meaningless (a non-finite valve command, a rigid grasp whose closure drifted).

    Says when and where: ``time`` (s), ``arm`` and ``joint`` (0-based, or None), ``quantity``
    and its ``value``; ``result`` is the partial :class:`~dualarm.Result`, its log kept up to
    the tick that failed."""

    def __init__(self, stop: dict, result: Result) -> None:
        self.stop = stop
        self.time: float = stop["time"]
        self.arm: int | None = stop["arm"]
        self.joint: int | None = stop["joint"]
        self.quantity: str = stop["quantity"]
        self.value: float = stop["value"]
        self.reason: str = stop["reason"]
        self.result = result
        where = "".join(
            f", {label} {index + 1}"
            for label, index in (("arm", self.arm), ("joint", self.joint))
            if index is not None
        )
        super().__init__(f"the run stopped at t = {self.time:.3f} s{where}: {self.reason}")

    def __reduce__(self) -> tuple:
        # Through its arguments, so that it crosses to and from a process pool or a cluster.
        return (SimulationError, (self.stop, self.result))


@dataclass(eq=False)
class SavedState:
    """A run that did not finish, at the tick it reached, as exact bits (``Snapshot.bits()``):
    every value that decides its future beyond its scenario, each named. :meth:`Result.save`
    writes it beside the log, and :func:`resume` continues the run from it."""

    tick: int
    names: list[str]
    #: One uint64 per name: a float's bits, a count, a flag.
    words: np.ndarray

    def checksum(self, scenario_toml: str, controller: str) -> str:
        """SHA-256 of the state with the scenario and controller it belongs to, which the result
        keeps, so that a state file edited or swapped is refused."""
        h = hashlib.sha256(f"{scenario_toml}\0{controller}\0{self.tick}\0".encode())
        h.update("\0".join(self.names).encode())
        h.update(np.ascontiguousarray(self.words, dtype="<u8").tobytes())
        return h.hexdigest()


@dataclass
class Result:
    """The arrays, metrics and provenance of one run."""

    scenario_toml: str
    scenario_name: str
    controller: str
    #: Each logged channel's rows, of shape (ticks, *shape), its declared shape
    #: (``dualarm.channel_info()``): (ticks,) for one number, (ticks, 2, 7) for both arms' joints.
    arrays: dict[str, np.ndarray]
    summary: dict[str, float | int | bool | None]
    completed: bool
    error: str | None = None
    seed: int = 0
    version: str = __version__
    git_revision: str = __git_revision__
    estimates: dict[str, dict[str, list[float]]] = field(default_factory=dict)
    #: What went wrong without stopping the run, one sentence each.
    warnings: list[str] = field(default_factory=list)
    #: When the run was made (UTC, ISO 8601) and on which host and platform.
    created: str = ""
    host: str = ""
    platform: str = ""
    #: Whether the build had uncommitted changes to tracked files (None: not known).
    local_changes: bool | None = __git_dirty__
    #: Where and when a run that stopped early stopped (time, arm, joint, quantity, value,
    #: reason), as :class:`SimulationError` carries it; None otherwise.
    stop: dict | None = None
    #: A log streamed to disk: its chunk files, in order, beside the result's JSON (`arrays` is
    #: then empty in the run's own result; :meth:`load` joins them).
    chunks: list[str] = field(default_factory=list)
    #: The state of a run that did not finish (interrupted, stopped, or a :class:`Run` part way)
    #: at its last tick, for :func:`resume`; None for a finished or failed run, or an engine
    #: whose state cannot be saved (rapier).
    state: SavedState | None = None
    #: What made the run besides its scenario, when something did: a ``dualarm.gym`` episode's
    #: action mode, ticks per step, residual bound, reward weights and termination bounds.
    environment: dict | None = None

    def manifest(self) -> dict[str, object]:
        """The run's provenance: format version, time, host, platform, package version, git
        revision and local changes of the build, seed, scenario name and controller (the full
        scenario is :attr:`scenario_toml`), and the :attr:`environment` where there is one."""
        out: dict[str, object] = {
            "format_version": FORMAT_VERSION,
            "created": self.created,
            "host": self.host,
            "platform": self.platform,
            "version": self.version,
            "git_revision": self.git_revision,
            "local_changes": self.local_changes,
            "seed": self.seed,
            "scenario_name": self.scenario_name,
            "controller": self.controller,
        }
        if self.environment is not None:
            out["environment"] = self.environment
        return out

    def to_dataframe(self) -> pd.DataFrame:
        """The time series as a pandas DataFrame indexed by ``time`` (s): one column per entry
        of each channel, named ``channel[i, j]`` for channels with more than one entry; needs
        pandas (the ``pandas`` extra). The metrics are :meth:`metrics`; for many runs, see
        :func:`metrics_table`."""
        import pandas as pd

        columns = {}
        for name, a in self.arrays.items():
            if name == "time":
                continue
            if a.ndim == 1:
                columns[name] = a
                continue
            for index in np.ndindex(a.shape[1:]):
                columns[f"{name}[{', '.join(map(str, index))}]"] = a[(slice(None), *index)]
        frame = pd.DataFrame(columns, index=pd.Index(self.arrays["time"], name="time"))
        frame.attrs["manifest"] = self.manifest()
        return frame

    def metrics(self) -> dict[str, float | int | bool | None]:
        """The run's metrics (the keys of their definitions: dualarm.metric_info())."""
        return dict(self.summary)

    @property
    def scenario(self) -> Scenario:
        """The full scenario the run used."""
        return Scenario.from_toml(self.scenario_toml)

    def plot(self, path: Path | str | None = None) -> Figure:
        """The run's figure (:func:`dualarm.plots.plot_dual_arm` or ``plot_single_arm``), saved
        to `path` when given; needs matplotlib (the ``plot`` extra)."""
        from dualarm import plots

        mass, hold = float(self.summary["true_mass_kg"]), self.scenario.motion_start
        if self.controller == "vdc":
            return plots.plot_single_arm(self.arrays, mass, path, hold=hold)
        return plots.plot_dual_arm(self.arrays, mass, self.controller, path, hold=hold)

    def animate(self, out: Path | str, **options: object) -> Path:
        """Writes an animation of the machine (``.gif``, or ``.mp4`` with ffmpeg) to `out`:
        :func:`dualarm.animate.animate`, whose keywords (fps, every, dpi, seconds, overwrite)
        it passes on; needs matplotlib (the ``plot`` extra)."""
        from dualarm.animate import animate

        return animate(self, out, **options)

    def to_rerun(self, out: Path | str, **options: object) -> Path:
        """Writes a Rerun recording (``.rrd``) of the machine and the time series to `out`:
        :func:`dualarm.view.write_recording` (keywords every, overwrite); needs rerun-sdk (the
        ``rerun`` extra). Open it with ``rerun out.rrd``."""
        from dualarm.view import write_recording

        return write_recording(self, out, **options)

    def __repr__(self) -> str:
        return (
            f"Result(scenario={self.scenario_name!r}, controller={self.controller!r}, "
            f"ticks={len(self.arrays.get('time', ()))}, chunks={len(self.chunks)}, "
            f"completed={self.completed}, "
            f"position_error_max_m={self.summary.get('position_error_max_m')!r})"
        )

    def save(self, path: Path | str, overwrite: bool = False) -> None:
        """Writes ``path.npz`` (the arrays) and ``path.json`` (metrics and provenance); a path
        ending in ``.npz`` or ``.json`` names the pair too, and any other suffix is kept
        (``exp.1`` writes ``exp.1.npz``); a result with a :attr:`state` (a run that did not
        finish) also writes it as ``path.state.npz``, for :func:`resume`, and one without removes
        a state left there. An existing file is replaced only with `overwrite`,
        and then by an atomic rename: never written through, so a symlink there is replaced, not
        followed. Raises :class:`~dualarm.errors.ResultFileError` naming the file.

        A Ctrl-C while it writes waits until both files are written, then raises
        :class:`~dualarm.errors.HeldInterrupt` (a ``KeyboardInterrupt``); a second one stops the
        write at once, and leaves no part of the file it was writing."""
        npz, meta_file = _result_files(path)
        state_file = _state_file(meta_file)
        if not overwrite:
            # All, before any is written.
            refuse_existing(npz, meta_file, *([state_file] if self.state else []))
        meta = {
            "format_version": FORMAT_VERSION,
            "manifest": self.manifest(),
            "completed": self.completed,
            "error": self.error,
            "stop": self.stop,
            "metrics": self.summary,
            "estimates": self.estimates,
            "warnings": self.warnings,
            "scenario": self.scenario_toml,
            # A streamed run's own result points at its chunks; once loaded, the arrays are whole.
            "chunks": self.chunks if not self.arrays else [],
        }
        state = self.state
        if state is not None:
            meta["state"] = {
                "file": state_file.name,
                "tick": state.tick,
                "sha256": state.checksum(self.scenario_toml, self.controller),
            }
        with deferred_interrupt():
            write_new(npz, lambda p: np.savez_compressed(p, **self.arrays), overwrite=True)
            if state is not None:
                write_new(
                    state_file,
                    lambda p: np.savez(p, names=np.array(state.names), words=state.words),
                    overwrite=True,
                )
            else:
                # A state left from the partial run this result completes would resume it again.
                state_file.unlink(missing_ok=True)
            write_text(meta_file, json.dumps(meta, indent=2) + "\n")

    @classmethod
    def load(cls, path: Path | str) -> Result:
        """Reads what :meth:`save` wrote (the same path, with or without ``.npz``/``.json``).
        A file that is missing, damaged or not a result raises
        :class:`~dualarm.errors.ResultFileError` naming it, as does a scenario in it that no
        longer loads."""
        npz, meta_file = _result_files(path)
        try:
            meta = json.loads(meta_file.read_text())
            if isinstance(meta, dict) and isinstance(meta.get("manifest"), dict):
                meta = {**meta["manifest"], **meta}
            keys = ("scenario", "scenario_name", "controller", "metrics", "completed", "error")
            missing = [k for k in keys if k not in meta] if isinstance(meta, dict) else keys
            if missing:
                raise ResultFileError(f"{meta_file}: not a dualarm result (no {missing[0]!r})")
            fmt = meta.get("format_version", 1)
            if not isinstance(fmt, int) or fmt > FORMAT_VERSION:
                raise ResultFileError(
                    f"{meta_file}: format_version {fmt!r} is newer than this dualarm "
                    f"{__version__} reads ({FORMAT_VERSION}); upgrade dualarm"
                )
            Scenario.from_toml(meta["scenario"])
        except (OSError, UnicodeDecodeError, json.JSONDecodeError, TypeError, ValueError) as e:
            if isinstance(e, ResultFileError):
                raise
            raise ResultFileError(f"{meta_file}: {' '.join(str(e).split())}") from e
        chunks = meta.get("chunks") or []
        files = [meta_file.parent / c for c in chunks] if chunks else [npz]
        parts = []
        for f in files:
            try:
                with np.load(f) as data:
                    parts.append({k: data[k] for k in data.files})
            except (OSError, EOFError, ValueError, zipfile.BadZipFile) as e:
                raise ResultFileError(f"{f}: {' '.join(str(e).split())}") from e
        arrays = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]} if parts else {}
        if fmt < 4:
            arrays = _shaped(arrays, meta["controller"])
        state = _load_state(meta_file, meta) if meta.get("state") else None
        if "internal_wrench_excess" not in arrays and "eta_opt" in arrays:
            arrays["internal_wrench_excess"] = arrays["eta"] - arrays["eta_opt"]
        return cls(
            scenario_toml=meta["scenario"],
            scenario_name=meta["scenario_name"],
            controller=meta["controller"],
            arrays=arrays,
            summary=meta["metrics"],
            completed=meta["completed"],
            error=meta["error"],
            seed=meta.get("seed", 0),
            version=meta.get("version", ""),
            git_revision=meta.get("git_revision", ""),
            estimates=meta.get("estimates", {}),
            warnings=meta.get("warnings", []),
            created=meta.get("created", ""),
            host=meta.get("host", ""),
            platform=meta.get("platform", ""),
            local_changes=meta.get("local_changes"),
            stop=meta.get("stop"),
            chunks=list(chunks),
            state=state,
            environment=meta.get("environment"),
        )


def metrics_table(results: Iterable[Result]) -> pd.DataFrame:
    """One row per run: scenario, controller, completed, error, then every metric (a metric a
    run does not report is missing, NaN); needs pandas."""
    import pandas as pd

    rows = [
        {
            "scenario": r.scenario_name,
            "controller": r.controller,
            "completed": r.completed,
            "error": r.error,
            **r.metrics(),
        }
        for r in results
    ]
    return pd.DataFrame(rows)


#: Ticks per chunk file of a streamed log (10 s of simulated time at 1 kHz).
STREAM_TICKS = 40 * CHUNK


def _shaped(arrays: dict[str, np.ndarray], controller: str) -> dict[str, np.ndarray]:
    """The arrays of a result saved before format 4, which kept each row flat (ticks, width),
    shaped as `controller`'s run declares its channels; an array its run no longer declares so
    stays as saved."""
    shapes = {
        name: tuple(entry["shape"])
        for name, entries in channel_info().items()
        for entry in entries
        if controller in entry["runs"]
    }
    out = {}
    for name, a in arrays.items():
        shape = shapes.get(name)
        if shape is not None and a.ndim == 2 and a.shape[1] == int(np.prod(shape)):
            a = a.reshape(len(a), *shape)
        out[name] = a
    return out


class _Stream:
    """A log written to `folder` a chunk at a time; it keeps each channel's first and last row
    (the estimate report reads them) and nothing else."""

    def __init__(self, folder: Path, overwrite: bool) -> None:
        if folder.exists() and not folder.is_dir():
            raise ResultFileError(f"{folder}: stream_to needs a folder")
        if folder.exists() and any(folder.iterdir()) and not overwrite:
            raise ResultFileError(f"{folder}: stream_to needs a new or empty folder")
        folder.mkdir(parents=True, exist_ok=True)
        self.folder = folder
        self.overwrite = overwrite
        self.names: list[str] = []
        self.ends: dict[str, np.ndarray] = {}

    def write(self, loop: CoreRun) -> None:
        """Writes the rows the run kept since the last chunk, then drops them from the run (only
        once they are on disk: an interrupted write loses nothing)."""
        part = loop.log_arrays()
        if not part or len(part["time"]) == 0:
            return
        name = f"log-{len(self.names):05d}.npz"
        write_new(
            self.folder / name, lambda p: np.savez_compressed(p, **part), overwrite=self.overwrite
        )
        loop.clear_log()
        self.names.append(name)
        for k, v in part.items():
            first = self.ends[k][0] if k in self.ends else v[0]
            self.ends[k] = np.stack([first, v[-1]])


def _bound_warnings(estimates: dict) -> list[str]:
    """A warning for every actuator estimate kind (friction, cylinder, valve) with entries
    resting on a bound at the end. The body parameters are left out: many of them legitimately
    end on their bounds, where the projection holds them."""
    out = []
    for name, e in estimates.items():
        if name != "body_estimates" and e["on_bound"]:
            out.append(
                f"{len(e['on_bound'])} of the {len(e['final'])} {name.replace('_', ' ')} ended on "
                "a bound of their adaptation: the truth may lie outside it"
            )
    return out


def _state_file(meta_file: Path) -> Path:
    """Where a result's :class:`SavedState` goes: ``run.state.npz`` beside ``run.json``."""
    return meta_file.with_suffix(".state.npz")


def _load_state(meta_file: Path, meta: dict) -> SavedState:
    """The saved state `meta` (a result's JSON, read from `meta_file`) points at, checked
    against its checksum."""
    entry = meta["state"]
    f = meta_file.parent / str(entry.get("file", ""))
    try:
        with np.load(f) as data:
            names, words = [str(n) for n in data["names"]], data["words"]
        state = SavedState(int(entry["tick"]), names, words)
        good = words.dtype == np.uint64 and state.checksum(
            meta["scenario"], meta["controller"]
        ) == entry.get("sha256")
    except (OSError, EOFError, KeyError, TypeError, ValueError, zipfile.BadZipFile) as e:
        raise ResultFileError(f"{f}: {' '.join(str(e).split())}") from e
    if not good:
        raise ResultFileError(
            f"{f}: does not match {meta_file} (its checksum differs): edited, or of another run"
        )
    return state


def _saved_state(loop: CoreRun) -> SavedState | None:
    """The state of `loop` to save, when it can go on: not finished, not failed, over an engine
    whose state can be saved."""
    if loop.finished or loop.error is not None:
        return None
    try:
        names, words = loop.snapshot().bits()
    except ValueError:
        # An engine whose state cannot be saved (rapier): resume() says so.
        return None
    return SavedState(loop.ticks, names, words)


def _result_files(path: Path | str) -> tuple[Path, Path]:
    """The ``.npz`` and ``.json`` of a result's path: its own ``.npz``/``.json`` suffix replaced,
    any other suffix kept."""
    path = Path(path)
    if path.suffix in (".npz", ".json"):
        path = path.with_suffix("")
    return Path(f"{path}.npz"), Path(f"{path}.json")


def _estimate_report(run: CoreRun, arrays: dict[str, np.ndarray]) -> dict:
    """Initial and final value of every arm estimate, and which sit on a bound at the end, each
    list flat (entry by entry in the channel's row-major order)."""
    report: dict[str, dict[str, list[float]]] = {}
    for name, (lower, upper) in run.estimate_bounds().items():
        series = arrays[name]
        lo, hi, final = lower.ravel(), upper.ravel(), series[-1].ravel()
        adapted = hi > lo
        on_bound = adapted & ((final <= lo) | (final >= hi))
        report[name] = {
            "initial": series[0].ravel().tolist(),
            "final": final.tolist(),
            "lower": lo.tolist(),
            "upper": hi.tolist(),
            "on_bound": np.flatnonzero(on_bound).tolist(),
            "adapted": int(adapted.sum()),
        }
    return report


class Simulator:
    """Runs a scenario's closed loop: ``Simulator("paper").run(controller="pc")``."""

    def __init__(self, scenario: Scenario | str) -> None:
        self.scenario = Scenario.load(scenario) if isinstance(scenario, str) else scenario

    def __repr__(self) -> str:
        return f"Simulator({self.scenario!r})"

    def run(
        self,
        controller: str | None = None,
        progress: bool | None = None,
        stop: threading.Event | None = None,
        label: str | None = None,
        raise_on_error: bool = True,
        stream_to: Path | str | None = None,
        stream_overwrite: bool = False,
    ) -> Result:
        """Runs to the scenario's end, or to Ctrl-C, a set `stop` event or a plant failure
        (keeping what was computed), and returns its :class:`Result`.

        `controller` overrides the scenario's ``controller.kind``: ``vdc`` (one arm carrying a
        payload, on ``single-arm-circle``), ``pc`` (the paper's separate position control),
        ``pc-adaptive`` (PC whose arms also adapt their payload) or ``cmc`` (compliance motion
        control of the object); ``dualarm.controllers()`` lists them with their descriptions.
        The result's metrics are defined in ``dualarm.metric_info()`` (``dualarm metrics``).

        `progress` shows a bar (None: only when stderr is a terminal); `label` names it.
        `stop` ends the run between chunks from another thread, as Ctrl-C does from the main
        thread. A run the plant or the loop's watch stops raises
        :class:`SimulationError` (when, where, why, and the partial result), or
        with `raise_on_error` false returns that result (``error`` and ``stop`` set).

        `stream_to` (a new or empty folder; any folder with `stream_overwrite`) streams the log
        to disk instead of keeping it: every 10 s of simulated time its rows go to a chunk file
        there and are dropped, so that the log's memory in use is one chunk whatever the run's
        length (the room for the whole log is still reserved, untouched); the run's result is
        saved there as ``run`` (its ``arrays`` empty; ``Result.load(folder / "run")`` joins the
        chunks). A Ctrl-C while the last chunk and ``run`` are written is held until they are,
        then raised as :class:`~dualarm.errors.HeldInterrupt`."""
        loop = CoreRun(self.scenario, controller)
        created = datetime.now(UTC).isoformat(timespec="seconds")
        stream = _Stream(Path(stream_to), stream_overwrite) if stream_to is not None else None
        return self._drive(loop, created, progress, stop, label, raise_on_error, stream, None)

    def _drive(
        self,
        loop: CoreRun,
        created: str,
        progress: bool | None,
        stop: threading.Event | None,
        label: str | None,
        raise_on_error: bool,
        stream: _Stream | None,
        before: Result | None,
    ) -> Result:
        """Runs `loop` on as :meth:`run` describes; `before` is the saved part of a resumed run,
        whose log comes first."""
        completed = True
        start = time.perf_counter()
        name = label or f"{self.scenario.name} ({loop.controller})"
        bar = progress_bar(loop.total_ticks, name, "tick", progress)
        bar.update(loop.ticks)
        try:
            while not loop.finished and loop.error is None:
                if stop is not None and stop.is_set():
                    completed = False
                    break
                advanced = loop.advance(CHUNK)
                if advanced == 0:
                    break
                bar.update(advanced)
                if stream is not None and loop.ticks % STREAM_TICKS == 0:
                    stream.write(loop)
        except KeyboardInterrupt:
            completed = False
        finally:
            bar.close()
        logger.info(
            "%s: %d of %d ticks in %.2f s%s",
            name,
            loop.ticks,
            loop.total_ticks,
            time.perf_counter() - start,
            f", stopped: {loop.error}" if loop.error else "",
        )
        if stream is None:
            result = self._result(loop, created, completed, None, before)
        else:
            # The log's last rows and the result that lists its chunks are written as one.
            with deferred_interrupt():
                stream.write(loop)
                result = self._result(loop, created, completed, stream, before)
                result.save(stream.folder / "run", overwrite=before is not None)
        if raise_on_error and loop.stop is not None:
            raise SimulationError(loop.stop, result)
        return result

    def _result(
        self,
        loop: CoreRun,
        created: str,
        completed: bool,
        stream: _Stream | None,
        before: Result | None = None,
    ) -> Result:
        """The result of `loop`, whose log is in memory or, with `stream`, in its chunk files;
        `before` the saved part of a resumed run, whose rows come first."""
        arrays = {} if stream is not None else loop.log_arrays()
        if before is not None and stream is None:
            arrays = {k: np.concatenate([before.arrays[k], a]) for k, a in arrays.items()}
        ends = stream.ends if stream is not None else arrays
        estimates = _estimate_report(loop, ends) if loop.ticks and ends else {}
        return Result(
            scenario_toml=self.scenario.to_toml(),
            scenario_name=self.scenario.name,
            controller=loop.controller,
            arrays=arrays,
            summary=dict(loop.metrics() or {}),
            completed=completed and loop.finished,
            error=loop.error,
            seed=self.scenario.seed,
            estimates=estimates,
            warnings=loop.warnings() + _bound_warnings(estimates),
            created=created,
            host=socket.gethostname(),
            platform=f"{platform.platform()}, {platform.machine()}, Python "
            f"{platform.python_version()}",
            stop=loop.stop,
            chunks=stream.names if stream is not None else [],
            state=_saved_state(loop),
        )


class Run:
    """One closed loop of a scenario, advanced from Python: the loop :meth:`Simulator.run`
    drives, for stepping it, taking :class:`Snapshot` s of it and restoring them.

    ``run = dualarm.Run("paper", controller="cmc"); run.advance(1500); s = run.snapshot()``;
    ``run.restore(s)`` sets every part of the loop (plant, sensors' noise, faults, controller,
    path, metric accumulators, the log's counts) back, so that it continues bit for bit as it did
    from ``s``. ``s.vector`` holds the continuous states in SI units, named by ``s.names``
    (``arm1.J2.p_a``, ``object.rotation[x]``, ``cmc.theta_O[0]``); ``s.with_vector(v)`` is a
    perturbed copy to restore.
    """

    def __init__(self, scenario: Scenario | str, controller: str | None = None) -> None:
        self.scenario = Scenario.load(scenario) if isinstance(scenario, str) else scenario
        self._loop = CoreRun(self.scenario, controller)
        self._created = datetime.now(UTC).isoformat(timespec="seconds")

    def __repr__(self) -> str:
        return (
            f"Run({self.scenario.name!r}, controller={self.controller!r}, "
            f"t={self.time:.3f} s, {self.ticks} of {self.total_ticks} ticks)"
        )

    @property
    def controller(self) -> str:
        """The controller in effect."""
        return self._loop.controller

    @property
    def time(self) -> float:
        """Simulated time at the start of the next tick (s)."""
        return self._loop.time

    @property
    def ticks(self) -> int:
        """Control periods run so far."""
        return self._loop.ticks

    @property
    def total_ticks(self) -> int:
        """Control periods of the whole run."""
        return self._loop.total_ticks

    @property
    def finished(self) -> bool:
        """Whether the scenario's duration has been run."""
        return self._loop.finished

    @property
    def error(self) -> str | None:
        """The failure that stopped the run, or None."""
        return self._loop.error

    def advance(self, ticks: int) -> int:
        """Runs up to `ticks` more control periods (the GIL released) and returns how many ran:
        fewer at the run's end or a failure. A Ctrl-C stops it between chunks of ticks, the run
        consistent at the tick it reached."""
        done = 0
        while done < ticks:
            n = self._loop.advance(min(CHUNK, ticks - done))
            if n == 0:
                break
            done += n
        return done

    def snapshot(self) -> Snapshot:
        """Everything that decides the run's future (its log's rows aside)."""
        return self._loop.snapshot()

    def restore(self, snapshot: Snapshot) -> None:
        """Sets the run to `snapshot` (of this run, or of a run of the same scenario and
        controller); the log drops the rows after the snapshot's tick where it holds them."""
        self._loop.restore(snapshot)

    def set_residual(self, residual: np.ndarray) -> None:
        """Adds `residual` (14 entries: arm 1's J1…J7, then arm 2's) to the controller's valve
        commands before the valves' clip to ±1, from the next tick on; an entry exactly zero
        leaves its command bit for bit as the controller gave it. The log shows the
        controller's commands."""
        self._loop.set_residual(np.asarray(residual, dtype=np.float64))

    def hold_valves(self, commands: np.ndarray) -> None:
        """Gives the valves `commands` (14, arm-major, clipped to ±1) from the next tick on; the
        controller runs on, its commands unheard."""
        self._loop.hold_valves(np.asarray(commands, dtype=np.float64))

    def release_valves(self) -> None:
        """Gives the valves the controller's commands again."""
        self._loop.release_valves()

    def result(self) -> Result:
        """The :class:`Result` of the ticks run so far (``completed`` once the run is finished)."""
        return Simulator(self.scenario)._result(self._loop, self._created, True, None)


def resume(
    path: Path | str,
    progress: bool | None = None,
    stop: threading.Event | None = None,
    raise_on_error: bool = True,
) -> Result:
    """Continues the run saved at `path` (:meth:`Result.save` of a run that did not finish: one
    interrupted, stopped, or a :class:`Run` part way) to its scenario's end, and returns the
    whole run's :class:`Result`: its log and metrics are those the uninterrupted run would have
    had, bit for bit (the wall time counts on). The run is built anew from the saved scenario
    and controller and takes the saved state (:attr:`Result.state`). A streamed run (its chunks
    beside it) streams on into its folder and saves its result there again (``run``);
    otherwise the caller saves the result. Interrupted again, the result keeps the new state.

    Raises :class:`~dualarm.errors.ResultFileError` for a result without a state (finished,
    failed, or over the rapier engine, whose state cannot be saved) or a state that does not
    match it; `progress`, `stop` and `raise_on_error` are those of :meth:`Simulator.run`."""
    saved = Result.load(path)
    where = _result_files(path)[1]
    sim = Simulator(saved.scenario)
    loop = CoreRun(sim.scenario, saved.controller)
    try:
        if saved.state is None:
            if saved.completed or saved.error:
                why = "the run finished" if saved.completed else f"it failed: {saved.error}"
                raise ResultFileError(f"{where}: no saved state to resume ({why})")
            # Why the run could not save one (its engine), or that it did not.
            loop.snapshot().bits()
            raise ResultFileError(f"{where}: no saved state to resume")
        loop.restore(loop.snapshot().with_bits(saved.state.names, saved.state.words))
    except ValueError as e:
        if isinstance(e, ResultFileError):
            raise
        raise ResultFileError(f"{where}: {e}") from e
    stream = None
    if saved.chunks:
        stream = _Stream(where.parent, overwrite=True)
        stream.names = list(saved.chunks)
        stream.ends = {k: np.stack([a[0], a[-1]]) for k, a in saved.arrays.items() if len(a)}
    return sim._drive(loop, saved.created, progress, stop, None, raise_on_error, stream, saved)


def run(
    scenario: Scenario | str, controller: str | None = None, progress: bool | None = None
) -> Result:
    """``Simulator(scenario).run(controller, progress)``."""
    return Simulator(scenario).run(controller=controller, progress=progress)


def run_many(
    scenarios: Iterable[Scenario | str],
    controller: str | None = None,
    workers: int | None = None,
    on_done: Callable[[int], None] | None = None,
    progress: bool | None = False,
) -> list[Result]:
    """Runs every scenario, `workers` at a time (default: one per CPU), and returns their results
    in the order given. The runs share nothing and the loop releases the GIL, so threads run them
    in parallel; each result is bit-identical to a run of its own. Ctrl-C stops every run at its
    next chunk and returns what was computed: the runs in progress partly, the ones not started
    with no ticks (``completed`` false for both).

    `on_done`, when given, is called in the calling thread with the index (in the order given) of
    each run as it finishes, once per run, in the order they finish (for a progress bar); after
    Ctrl-C it is not called again. An exception it raises stops the other runs and propagates.
    `progress` shows a bar of the runs done with their ETA (None: only on a terminal)."""
    jobs = [Simulator(s) for s in scenarios]
    if workers is None:
        workers = os.cpu_count() or 1
    if workers < 1:
        raise ValueError(f"workers: must be at least 1, got {workers}")
    # Signals reach only the main thread: it relays Ctrl-C to the workers through `stop`.
    stop = threading.Event()
    bar = progress_bar(len(jobs), "runs", "run", progress)
    with ThreadPoolExecutor(max_workers=workers) as pool, bar:
        # A run that fails is a result of the batch, not an exception that would end it.
        futures = [
            pool.submit(job.run, controller, False, stop, raise_on_error=False) for job in jobs
        ]
        index = {f: i for i, f in enumerate(futures)}
        pending = set(futures)
        try:
            # Waits in short slices: a wait without a timeout would hold Ctrl-C until it returns.
            while pending:
                done, pending = wait(pending, timeout=0.1)
                bar.update(len(done))
                if on_done is not None:
                    for i in sorted(index[f] for f in done):
                        on_done(i)
        except KeyboardInterrupt:
            stop.set()
        except BaseException:
            stop.set()
            raise
        return [f.result() for f in futures]
