"""The ``dualarm`` command line: its arguments, and each command's call of the module that does
the work (:mod:`dualarm.reproduce`, :mod:`dualarm.comparison`, :mod:`dualarm.design_report`, ...),
with what it prints and its exit status."""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
import tomllib
from pathlib import Path

from dualarm import reference
from dualarm._core import Scenario, __version__, controllers, metric_info
from dualarm.comparison.objects import CONFIGURATIONS
from dualarm.demo import demo
from dualarm.design_report import design_report
from dualarm.errors import HeldInterrupt
from dualarm.files import deferred_interrupt, refuse_existing, write_json, write_new, write_text
from dualarm.reproduce import Reproduction, reproduce
from dualarm.simulation import Result


def _value(text: str) -> object:
    """A --set value: TOML syntax (numbers, booleans, arrays, quoted strings), else a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def _overrides(sets: list[str]) -> dict[str, object]:
    overrides = {}
    for item in sets:
        key, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--set {item!r}: expected KEY=VALUE")
        overrides[key.strip()] = _value(value.strip())
    return overrides


def _scenario(name: str, sets: list[str]) -> Scenario:
    scenario = Scenario.load(name)
    overrides = _overrides(sets)
    return scenario.with_overrides(overrides) if overrides else scenario


#: Exit statuses: bad input, a run that stopped early (a plant failure), Ctrl-C (128 + SIGINT),
#: a closed output pipe (128 + SIGPIPE).
BAD_INPUT, STOPPED, INTERRUPTED, BROKEN_PIPE = 2, 1, 130, 141


def _stopped(result: Result) -> int:
    """Says why a run stopped early and returns its exit status (0 if it did not)."""
    if result.completed:
        return 0
    times = result.arrays.get("time", ())
    # The stop's own time; the last logged row may be earlier (log.every) or absent (streamed).
    t = result.stop["time"] if result.stop else float(times[-1]) if len(times) else 0.0
    if result.error:
        print(f"the run stopped at t = {t:.3f} s: {result.error}; the log keeps what was computed")
        return STOPPED
    print(f"interrupted at t = {t:.3f} s; the log keeps what was computed")
    return INTERRUPTED


def _check_figure_path(path: Path, overwrite: bool) -> None:
    """Refuses, before the work that makes the figure, a path matplotlib would not write as
    PNG, SVG or PDF, and an existing file unless `overwrite`."""
    if path.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise ValueError(
            f"{path}: cannot write {path.suffix or 'no suffix'!r}; use .png, .svg or .pdf"
        )
    if not overwrite:
        refuse_existing(path)


def _held(written: Path, folder: bool = True) -> int:
    """Says that a Ctrl-C came while the output was written (the output folder, or the one file
    `written`) and was held until it was, and returns the status of an interrupt: the user asked
    to stop, even though nothing was lost."""
    if folder:
        print(f"interrupted after the run: results written to {written}/")
    else:
        print(f"interrupted while writing: {written} written")
    return INTERRUPTED


def _run_metrics(
    metrics: dict, completed: bool, error: str | None, warnings: list[str]
) -> dict[str, object]:
    """The metrics.json of `dualarm run`."""
    return {**metrics, "completed": completed, "error": error, "warnings": warnings}


def _run(
    scenario: Scenario | None,
    controller: str | None,
    out: Path,
    plots: bool,
    stream: bool = False,
) -> tuple[dict, int]:
    """Runs `scenario` into `out`, or with no scenario continues the run saved in `out`."""
    from dualarm.simulation import Simulator, resume

    if scenario is None:
        stream = bool(Result.load(out / "run").chunks)
    if stream:
        # The chunks and run.json go straight into the folder; a whole log is never in memory.
        try:
            result = (
                resume(out / "run", raise_on_error=False)
                if scenario is None
                else Simulator(scenario).run(
                    controller=controller,
                    raise_on_error=False,
                    stream_to=out,
                    stream_overwrite=True,
                )
            )
        except HeldInterrupt:
            # Held while run.json was written: it is whole, and metrics.json is made from it.
            meta = json.loads((out / "run.json").read_text())
            summary = _run_metrics(
                meta["metrics"], meta["completed"], meta["error"], meta["warnings"]
            )
            write_json(out / "metrics.json", summary)
            raise
        plots = False
    elif scenario is None:
        result = resume(out / "run", raise_on_error=False)
    else:
        result = Simulator(scenario).run(controller=controller, raise_on_error=False)
    metrics = _run_metrics(result.metrics(), result.completed, result.error, result.warnings)
    with deferred_interrupt():
        if not stream:
            result.save(out / "run", overwrite=True)
        write_json(out / "metrics.json", metrics)
        for w in result.warnings:
            print(f"warning: {w}")
        if plots and len(result.arrays["time"]):
            result.plot(out / "run.png")
    return metrics, _stopped(result)


def _reproduced(done: Reproduction, out: Path) -> int:
    """Reports what `dualarm reproduce` made and returns its exit status."""
    unfinished = done.unfinished
    if unfinished is not None:
        print(f"the {unfinished.label} run did not finish; its partial log is in {out}/")
        return _stopped(done.runs[unfinished.key])
    print(done.table)
    cmc = done.summary["cmc"]
    print(
        f"mass estimate at 12 s: {cmc['mass_estimate_final_kg']:.2f} kg "
        f"({cmc['mass_estimate_error_pct']:+.2f} %), converged: {cmc['mass_converged']}"
    )
    return 0


def _saved_run(path: Path) -> Result:
    """The result a folder of `dualarm run` holds (its run.npz/run.json), or the one saved at
    `path` itself (`docs/reproduce/cmc` for cmc.npz/cmc.json)."""
    return Result.load(path / "run" if (path / "run.json").is_file() else path)


def _new_folder(stem: str) -> Path:
    """A folder in the working directory that does not exist yet."""
    out, k = Path(stem), 1
    while out.exists():
        k += 1
        out = Path(f"{stem}-{k}")
    return out


#: The output folders this command created: removed again if it fails before writing to them.
_created: list[Path] = []


def _output_folder(out: Path | None, stem: str, force: bool) -> Path:
    """The folder a command writes into, checked before any work: a new one by default; an
    existing one only if empty or with `force` (its files are then replaced, never written
    through a symlink)."""
    if out is None:
        out = _new_folder(stem)
    if not out.exists():
        _created.append(out)
    if out.exists() and not out.is_dir():
        raise OSError(f"--out {out}: exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not force:
        raise OSError(f"--out {out}: exists and is not empty; --force replaces its files")
    out.mkdir(parents=True, exist_ok=True)
    if not os.access(out, os.W_OK):
        raise OSError(f"--out {out}: not writable")
    return out


def _compare(out: Path, workers: int | None, duration: float | None, plots: bool) -> None:
    from dualarm.comparison import compare

    result = compare(workers=workers, duration=duration)
    with deferred_interrupt():
        result.to_csv(out / "compare.csv")
        result.summary_csv(out / "compare-summary.csv")
        write_text(out / "compare.md", result.to_markdown())
        if plots:
            result.plot(out / "compare.png")
    print(result.summary_markdown(), end="")


def _grid(items: list[str]) -> dict[str, list[object]]:
    """`KEY=V1,V2,...` items as a grid; the values are TOML (`[1, 2],[3, 4]` is two arrays)."""
    grid = {}
    for item in items:
        key, sep, values = item.partition("=")
        if not sep or not values.strip():
            raise ValueError(f"--grid {item!r}: expected KEY=V1,V2,...")
        try:
            grid[key.strip()] = tomllib.loads(f"v = [{values}]")["v"]
        except tomllib.TOMLDecodeError:
            grid[key.strip()] = [_value(v.strip()) for v in values.split(",")]
    return grid


def _sweep(args: argparse.Namespace, out: Path) -> int:
    from dualarm.sweeps import sweep

    result = sweep(
        _scenario(args.scenario, []),
        grid=_grid(args.grid),
        controller=args.controller,
        workers=args.workers,
        keep_logs=args.logs,
    )
    with deferred_interrupt():
        result.to_csv(out / "sweep.csv")
        written = ["sweep.csv"]
        try:
            result.to_parquet(out / "sweep.parquet")
            written.append("sweep.parquet")
        except ImportError:
            pass  # pandas or pyarrow absent: the CSV holds the same table
        for k, r in enumerate(result.results):
            if r is not None:
                r.save(out / "logs" / f"variant-{k:04d}", overwrite=True)
    shown = [*result.keys, "status", "position_error_rms_m", "internal_force_rms_n"]
    print(" | ".join(shown))
    for row in result.rows():
        print(" | ".join(f"{row.get(k)}" for k in shown))
    print(f"{result!r}; wrote {', '.join(written)}{' and logs/' if args.logs else ''} in {out}/")
    failed = [r for r in result.runs if not r.ok]
    if any(r.status == "interrupted" for r in failed):
        return INTERRUPTED
    return STOPPED if failed else 0


def _faults(
    out: Path, workers: int | None, plots: bool, combinations: bool, names: list[str]
) -> int:
    from dualarm import faults

    outcomes = faults.study(controllers=tuple(names), workers=workers, combinations=combinations)
    text = faults.markdown(outcomes)
    with deferred_interrupt():
        write_text(out / "faults.md", text)
        write_json(out / "faults.json", [o.__dict__ for o in outcomes])
        if plots:
            factor = faults.COMBINED_FACTOR if combinations else 1.0
            faults.plot(outcomes, str(out / "faults.png"), factor)
    print(text, end="")
    if any(o.interrupted for o in outcomes):
        print("interrupted: the runs not finished are marked (stopped)", file=sys.stderr)
        return INTERRUPTED
    return STOPPED if any(not o.completed for o in outcomes) else 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``dualarm`` command."""
    parser = argparse.ArgumentParser(
        prog="dualarm",
        description="Simulation and virtual decomposition control of hydraulic dual-arm "
        "manipulators carrying an object together.",
    )
    parser.add_argument("--version", action="version", version=f"dualarm {__version__}")
    parser.add_argument(
        "-v", "--verbose", action="store_true", help="log each run's progress to stderr"
    )
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="hydraulic demo: step response of a crane cylinder")
    demo.add_argument("--out", type=Path, default=Path("dualarm-demo"))
    demo.add_argument("--no-plots", action="store_true")
    design = sub.add_parser(
        "design-report", help="kinematic and static sizing check of a scenario's arms"
    )
    design.add_argument("scenario", nargs="?", default="paper")
    design.add_argument("--out", type=Path, default=Path("dualarm-design"))
    design.add_argument("--no-plots", action="store_true")
    run = sub.add_parser("run", help="run a scenario's closed loop, write its log and metrics")
    run.add_argument(
        "scenario", nargs="?", default=None, help="a built-in scenario name or a TOML file"
    )
    run.add_argument(
        "--controller",
        choices=tuple(controllers()),
        default=None,
        help="overrides the scenario's controller.kind",
    )
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a dotted key, VALUE in TOML syntax (object.mass=480, "
        "arm.joints[0].link.mass=90); repeatable",
    )
    run.add_argument("--out", type=Path, default=None, help="output folder (default: a new one)")
    run.add_argument("--no-plots", action="store_true")
    run.add_argument(
        "--stream",
        action="store_true",
        help="write the log to --out in 10 s chunks instead of keeping it (long runs; no plot)",
    )
    run.add_argument(
        "--resume",
        type=Path,
        default=None,
        metavar="DIR",
        help="continue the interrupted run saved in DIR (an --out of dualarm run) to its "
        "scenario's end, writing its results there",
    )
    reproduce = sub.add_parser("reproduce", help="the paper's experiment: PC and CMC, Table II")
    reproduce.add_argument("--out", type=Path, default=None, help="output folder (default: new)")
    reproduce.add_argument("--no-plots", action="store_true")
    comp = sub.add_parser(
        "compare",
        help="PC against CMC, with the paper's and the wrist-sensor estimator, over a built-in "
        "set of object variants, in parallel",
    )
    comp.add_argument("--out", type=Path, default=None, help="output folder (default: a new one)")
    comp.add_argument("--workers", type=int, default=None, help="parallel runs (default: CPUs)")
    comp.add_argument(
        "--duration", type=float, default=None, help="each run's length in s (default 12)"
    )
    comp.add_argument("--no-plots", action="store_true")
    flt = sub.add_parser(
        "faults", help="the built-in faults on paper under PC and CMC, against fault-free runs"
    )
    flt.add_argument("--out", type=Path, default=None, help="output folder (default: a new one)")
    flt.add_argument("--workers", type=int, default=None, help="parallel runs (default: CPUs)")
    flt.add_argument("--no-plots", action="store_true")
    flt.add_argument(
        "--combinations",
        action="store_true",
        help="two faults at once (a sensor's, a valve's or the supply's), against twice the bounds",
    )
    flt.add_argument(
        "--controllers",
        nargs="+",
        default=["pc", "cmc"],
        choices=(*controllers(), *CONFIGURATIONS),
        help="controllers (dualarm.controllers()) or configurations (cmc-wrist: CMC with the "
        "wrist-sensor estimator); default: pc cmc",
    )
    swp = sub.add_parser("sweep", help="a scenario over a grid of overrides: one row per variant")
    swp.add_argument("scenario", help="a built-in name or a .toml file")
    swp.add_argument(
        "--grid",
        action="append",
        default=[],
        required=True,
        metavar="KEY=V1,V2,...",
        help="a key and its values (TOML syntax); several --grid make every combination",
    )
    swp.add_argument("--controller", default=None, help="overrides controller.kind")
    swp.add_argument("--out", type=Path, default=None, help="output folder (default: a new one)")
    swp.add_argument("--workers", type=int, default=None, help="parallel runs (default: CPUs)")
    swp.add_argument("--logs", action="store_true", help="also save every run's log")
    bench = sub.add_parser("bench", help="the speed report: controller, plant, closed loop")
    bench.add_argument("--scenario", default="paper", help="a built-in name or a .toml file")
    bench.add_argument("--controller", default="cmc")
    bench.add_argument(
        "--repeats",
        type=int,
        default=7,
        help="timed batches per figure; with --mujoco also the pairs of whole runs",
    )
    bench.add_argument("--runs", type=int, default=3, help="whole runs timed")
    bench.add_argument("--no-reproduce", action="store_true", help="skip timing reproduce")
    bench.add_argument("--json", action="store_true", help="one JSON object instead of text")
    bench.add_argument(
        "--mujoco", action="store_true", help="also time MuJoCo's step on the MJCF export"
    )
    bench.add_argument(
        "--no-gym", action="store_true", help="skip timing the Gymnasium environment"
    )
    bench.add_argument(
        "--instructions",
        action="store_true",
        help="also count instructions per period and tick under callgrind (needs valgrind)",
    )
    export = sub.add_parser("export", help="the machine in another tool's format")
    export.add_argument(
        "format",
        choices=["mjcf", "urdf", "fmu"],
        help="mjcf: both arms and the object; fmu: an FMI 2.0 co-simulation FMU (docs/fmi.md)",
    )
    export.add_argument("--scenario", default="paper", help="a built-in name or a .toml file")
    export.add_argument("--arm", choices=["left", "right"], default="left", help="urdf: which arm")
    export.add_argument(
        "--controller",
        help="fmu: the FMU of this dual-arm controller (cmc, pc, pc-adaptive) instead of the plant",
    )
    export.add_argument("--out", type=Path, required=True, help="the file to write")
    export.add_argument("--force", action="store_true", help="replace an existing --out")
    modes = sub.add_parser(
        "modes", help="the closed loop linearised at a time: its least damped modes"
    )
    modes.add_argument("scenario", help="a built-in name or a .toml file")
    modes.add_argument("--controller", default=None, help="overrides controller.kind")
    modes.add_argument("--at", type=float, required=True, help="the time to linearise at (s)")
    modes.add_argument("--top", type=int, default=10, help="how many modes to list (default 10)")
    modes.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    modes.add_argument("--json", action="store_true", help="one JSON object instead of text")
    modes.add_argument(
        "--plot",
        type=Path,
        default=None,
        metavar="FILE",
        help="also draw the --top poles, frequency against damping (.png, .svg or .pdf)",
    )
    modes.add_argument("--force", action="store_true", help="replace an existing --plot")
    sub.add_parser("scenarios", help="the built-in scenarios, each with its description")
    show = sub.add_parser(
        "show", help="a scenario resolved (extends, --set) as TOML with units and sources"
    )
    show.add_argument("scenario", help="a built-in name or a .toml file")
    show.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    keys = sub.add_parser("keys", help="every scenario key: type, unit, default, range, meaning")
    keys.add_argument(
        "scenario", nargs="?", default=None, help="also each key's value in this scenario"
    )
    keys.add_argument("--markdown", action="store_true", help="as docs/scenario-reference.md")
    sub.add_parser("metrics", help="every metric: unit, the runs that report it, definition")
    anim = sub.add_parser("animate", help="an animation of a saved run's machine (.gif, .mp4)")
    anim.add_argument("run", type=Path, help="a run's folder (dualarm run) or a saved result path")
    anim.add_argument("--out", type=Path, required=True, help="the .gif or .mp4 to write")
    anim.add_argument("--fps", type=float, default=25.0)
    anim.add_argument("--seconds", type=float, default=None, help="only the first S seconds")
    anim.add_argument("--dpi", type=int, default=80)
    view = sub.add_parser("view", help="a Rerun recording (.rrd) of a saved run")
    view.add_argument("run", type=Path, help="a run's folder (dualarm run) or a saved result path")
    view.add_argument("--out", type=Path, required=True, help="the .rrd to write")
    view.add_argument("--every", type=int, default=10, help="log every N ticks (default 10)")
    for command in (anim, view):
        command.add_argument("--force", action="store_true", help="replace an existing --out")
    for command in (run, reproduce, comp, flt, swp):
        command.add_argument(
            "--force", action="store_true", help="write into an --out folder that is not empty"
        )
    args = parser.parse_args(argv)
    _created.clear()
    if args.verbose:
        logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    try:
        return _dispatch(args)
    except BrokenPipeError:
        # The reader of our output left (`dualarm show paper | head`): no traceback, and no
        # second error when Python flushes stdout at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return BROKEN_PIPE
    except (ValueError, OSError, ImportError) as e:
        # Bad input (a scenario key, a file): its message names it; a traceback would bury it.
        # One line: the scenario errors quote the key again on a line of their own.
        print(f"dualarm {args.command}: error: {' '.join(str(e).split())}", file=sys.stderr)
        for folder in _created:
            if folder.is_dir() and not any(folder.iterdir()):
                folder.rmdir()
        return BAD_INPUT


def _dispatch(args: argparse.Namespace) -> int:
    if args.command == "demo":
        summary = demo(args.out, plots=not args.no_plots)
        for key, value in summary.items():
            print(f"{key:>24}: {value:.4g}")
        print(f"wrote {args.out}/")
    elif args.command == "design-report":
        _, text = design_report(args.scenario, args.out, plots=not args.no_plots)
        print(text, end="")
        print(f"wrote {args.out}/")
    elif args.command == "run":
        if args.resume is not None:
            given = [
                flag
                for flag, value in (
                    ("SCENARIO", args.scenario),
                    ("--set", args.set),
                    ("--controller", args.controller),
                    ("--out", args.out),
                    ("--stream", args.stream),
                )
                if value
            ]
            if given:
                raise ValueError(
                    f"--resume continues the saved run as it was: without {', '.join(given)}"
                )
            scenario, out = None, args.resume
        elif args.scenario is None:
            raise ValueError("run: give a SCENARIO, or --resume DIR")
        else:
            scenario = _scenario(args.scenario, args.set)
            out = _output_folder(args.out, f"dualarm-run-{Path(args.scenario).stem}", args.force)
        try:
            metrics, status = _run(
                scenario, args.controller, out, plots=not args.no_plots, stream=args.stream
            )
        except HeldInterrupt:
            return _held(out)
        for key, value in metrics.items():
            print(f"{key:>34}: {value:.6g}" if isinstance(value, float) else f"{key:>34}: {value}")
        print(f"wrote {out}/")
        return status
    elif args.command == "reproduce":
        out = _output_folder(args.out, "dualarm-reproduce", args.force)
        try:
            done = reproduce(out, plots=not args.no_plots)
        except HeldInterrupt:
            return _held(out)
        status = _reproduced(done, out)
        print(f"wrote {out}/")
        return status
    elif args.command == "compare":
        out = _output_folder(args.out, "dualarm-compare", args.force)
        try:
            _compare(out, args.workers, args.duration, plots=not args.no_plots)
        except HeldInterrupt:
            return _held(out)
        print(f"wrote {out}/")
    elif args.command == "sweep":
        out = _output_folder(args.out, f"dualarm-sweep-{Path(args.scenario).stem}", args.force)
        try:
            return _sweep(args, out)
        except HeldInterrupt:
            return _held(out)
    elif args.command == "bench":
        from dualarm import bench

        r = bench.report(
            args.scenario,
            args.controller,
            args.repeats,
            args.runs,
            not args.no_reproduce,
            mujoco=args.mujoco,
            gym=not args.no_gym,
            instructions=args.instructions,
        )
        print(json.dumps(r, indent=2) + "\n" if args.json else bench.text(r), end="")
    elif args.command == "modes":
        from dualarm import linear

        scenario = _scenario(args.scenario, args.set)
        if args.plot is not None:
            _check_figure_path(args.plot, args.force)
        modes = linear.linearize(scenario, args.controller, at=args.at).modes()
        if args.json:
            print(json.dumps(linear.modes_report(modes, scenario.name, args.top), indent=2))
        else:
            print(linear.modes_text(modes, args.top), end="")
        if args.plot is not None:
            from dualarm import plots

            figure = plots.plot_modes(modes, top=args.top)
            try:
                write_new(args.plot, figure.savefig, overwrite=args.force)
            except HeldInterrupt:
                return _held(args.plot, folder=False)
            if not args.json:
                print(f"wrote {args.plot}")
    elif args.command == "export":
        from dualarm._core import ArmModel

        scenario = Scenario.load(args.scenario)
        if args.controller is not None and args.format != "fmu":
            raise ValueError("--controller: only for `dualarm export fmu`")
        if args.format == "fmu":
            controller = args.controller

            def write(p: Path) -> None:
                scenario.to_fmu(p, controller)

        else:
            if args.format == "mjcf":
                text = scenario.to_mjcf()
            else:
                text = ArmModel.from_scenario(scenario, arm=args.arm).to_urdf()

            def write(p: Path) -> None:
                p.write_text(text)

        try:
            write_new(args.out, write, overwrite=args.force)
        except HeldInterrupt:
            return _held(args.out, folder=False)
        print(f"wrote {args.out}")
    elif args.command == "scenarios":
        for name in Scenario.builtin_names():
            print(f"{name:20} {Scenario.load(name).description}")
    elif args.command == "show":
        print(Scenario.annotated(args.scenario, _overrides(args.set)), end="")
    elif args.command == "keys":
        if args.markdown:
            print(reference.scenario_reference(), end="")
        else:
            scenario = Scenario.load(args.scenario) if args.scenario else None
            for line in reference.key_lines(scenario):
                print(line)
    elif args.command == "metrics":
        for key, m in metric_info().items():
            print(f"{key} [{m['unit']}] ({', '.join(m['runs'])}): {m['definition']}")
    elif args.command == "animate":
        result = _saved_run(args.run)
        try:
            out = result.animate(
                args.out, fps=args.fps, seconds=args.seconds, dpi=args.dpi, overwrite=args.force
            )
        except HeldInterrupt:
            return _held(args.out, folder=False)
        print(f"wrote {out}")
    elif args.command == "view":
        try:
            out = _saved_run(args.run).to_rerun(args.out, every=args.every, overwrite=args.force)
        except HeldInterrupt:
            return _held(args.out, folder=False)
        print(f"wrote {out}; open it with: rerun {out}")
    elif args.command == "faults":
        out = _output_folder(args.out, "dualarm-faults", args.force)
        try:
            status = _faults(
                out,
                args.workers,
                plots=not args.no_plots,
                combinations=args.combinations,
                names=args.controllers,
            )
        except HeldInterrupt:
            return _held(out)
        print(f"wrote {out}/")
        return status
    return 0


if __name__ == "__main__":
    sys.exit(main())
