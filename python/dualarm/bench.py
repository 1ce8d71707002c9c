"""The speed report (``dualarm bench``), in the manner of MuJoCo's ``testspeed``: how fast this
machine runs the controller, the plant and the closed loop, with what a user compares engines by.

The timings come from Rust (``_core.speed_report``: batches of controller ticks and of plant
periods, and whole runs, each timed with the GIL released; ``_core.closed_loop_tick_us`` for the
runs paired with MuJoCo's); around them this adds the Python
``Simulator.run`` of the same run, the wall time of ``dualarm reproduce --no-plots``, the
process's peak memory and the machine. The project's own figures are criterion's medians
(docs/speed.md); this report is for the user's machine.
"""

from __future__ import annotations

import os
import resource
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from dualarm._core import (
    Scenario,
    __build__,
    __git_dirty__,
    __git_revision__,
    __version__,
    closed_loop_tick_us,
    speed_report,
)
from dualarm.instructions import count as count_instructions
from dualarm.reproduce import reproduce as reproduce_paper
from dualarm.simulation import Simulator


def cpu_model() -> str:
    """The CPU's model name (Linux's /proc/cpuinfo), or the platform's machine type."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    import platform

    return platform.machine()


def report(
    scenario: Scenario | str = "paper",
    controller: str = "cmc",
    repeats: int = 7,
    runs: int = 3,
    reproduce: bool = True,
    mujoco: bool = False,
    instructions: bool = False,
    gym: bool = True,
) -> dict[str, object]:
    """The speed report of `controller` on `scenario` as one flat dict (µs, s, MB): the
    medians ``control_tick_us``, ``plant_period_us``, ``closed_loop_tick_us`` with their
    ``_min``/``_max`` over the repeats, ``realtime_factor``, ``evaluations_per_period`` (rapier
    steps per period on the rapier engine), ``engine``,
    ``python_run_s`` against ``rust_run_s``, ``reproduce_wall_s`` (None without `reproduce`),
    ``peak_rss_mb``, and the machine and build. With `mujoco`, :func:`mujoco_comparison`'s
    ``mujoco_step_us`` (MuJoCo's rigid step on the MJCF export) and ``mujoco_ratio``, our full
    closed-loop tick over it (the project's target: at most 2), from `repeats` paired timings.
    With `instructions`, :func:`dualarm.instructions.count`'s callgrind counts
    (``plant_period_instructions``, ``control_tick_instructions``,
    ``closed_loop_tick_instructions``, None with ``instructions_reason`` without valgrind), of
    the build this package loads (``build``) where valgrind runs it (``instructions_build``).
    With `gym` (and Gymnasium installed; None otherwise), :func:`gym_speed`'s figures."""
    s = Scenario.load(scenario) if isinstance(scenario, str) else scenario
    core = speed_report(s, controller, repeats, runs)
    out: dict[str, object] = {}
    for name in ("control_tick_us", "plant_period_us", "closed_loop_tick_us"):
        t = core[name]
        out[name] = t["median"]
        out[f"{name}_min"], out[f"{name}_max"] = t["min"], t["max"]
    out["realtime_factor"] = core["realtime_factor"]
    out["evaluations_per_period"] = core["evaluations_per_period"]
    out["engine"] = core["engine"]
    out["rust_run_s"] = core["run_s"]["median"]
    start = time.perf_counter()
    Simulator(s).run(controller, progress=False, raise_on_error=False)
    out["python_run_s"] = time.perf_counter() - start
    out["reproduce_wall_s"] = _reproduce_wall() if reproduce else None
    if mujoco:
        out.update(mujoco_comparison(s, controller, repeats))
    out.update(gym_speed(s, controller, float(out["closed_loop_tick_us"]), gym))
    if instructions:
        out.update(count_instructions(s, controller))
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    out.update(
        scenario=s.name,
        controller=controller,
        ticks=core["ticks"],
        repeats=repeats,
        runs=runs,
        cpu=cpu_model(),
        cores=os.cpu_count(),
        build=__build__,
        version=__version__,
        revision=__git_revision__,
        local_changes=__git_dirty__,
    )
    return out


def _mujoco_stepper(scenario: Scenario, seconds: float) -> tuple[Callable[[], float], str]:
    """A timer of MuJoCo's step on the scenario's MJCF export (``Scenario.to_mjcf``: the rigid arms
    with their cylinders lumped and the object welded, implicitfast at the control period, no
    hydraulics and no controller): each call steps it from the start keyframe over `seconds` of
    simulated time and returns µs per step. With MuJoCo's version. Needs the ``mujoco`` extra."""
    try:
        import mujoco
    except ImportError as e:
        raise ImportError("the MuJoCo timing needs mujoco: pip install 'dualarm[mujoco]'") from e

    model = mujoco.MjModel.from_xml_string(scenario.to_mjcf())
    data = mujoco.MjData(model)
    steps = max(1, round(seconds / model.opt.timestep))

    def timed() -> float:
        mujoco.mj_resetDataKeyframe(model, data, 0)
        start = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(model, data)
        return 1e6 * (time.perf_counter() - start) / steps

    return timed, mujoco.__version__


def _spread(samples: list[float]) -> dict[str, float]:
    return {"median": float(statistics.median(samples)), "min": min(samples), "max": max(samples)}


def mujoco_comparison(
    scenario: Scenario, controller: str = "cmc", repeats: int = 7, seconds: float = 12.0
) -> dict:
    """Our closed loop against MuJoCo's step, in `repeats` pairs: one whole run of ours
    (``_core.closed_loop_tick_us``) and MuJoCo over `seconds` of simulated time, back to back and
    each first in turn, so that both timings of a pair see the machine in the same state (on a
    shared machine its speed can change twofold within minutes). ``mujoco_ratio`` is the median
    of the pairs' ratios, with its ``_min`` and ``_max``; ``mujoco_step_us`` the median of
    MuJoCo's timings; ``mujoco_pairs`` every pair (ours, MuJoCo's, µs per tick or step)."""
    timed, version = _mujoco_stepper(scenario, seconds)
    pairs = []
    for k in range(max(1, repeats)):
        # Alternating which goes first cancels a drift of the machine's speed within a pair.
        if k % 2 == 0:
            ours = closed_loop_tick_us(scenario, controller)
            pairs.append((ours, timed()))
        else:
            mj = timed()
            pairs.append((closed_loop_tick_us(scenario, controller), mj))
    step = _spread([m for _, m in pairs])
    ratio = _spread([o / m for o, m in pairs])
    return {
        "mujoco_step_us": step["median"],
        "mujoco_step_us_min": step["min"],
        "mujoco_step_us_max": step["max"],
        "mujoco_version": version,
        "mujoco_ratio": ratio["median"],
        "mujoco_ratio_min": ratio["min"],
        "mujoco_ratio_max": ratio["max"],
        "mujoco_pairs": pairs,
    }


GYM_KEYS = (
    "gym_steps_per_s",
    "gym_vector2_steps_per_s",
    "gym_vector8_steps_per_s",
    "gym_overhead_us",
    "gym_overhead_us_own_ticks",
    "gym_reset_ms",
    "gym_randomized_reset_ms",
)


def gym_speed(
    scenario: Scenario, controller: str, tick_us: float, enabled: bool = True
) -> dict[str, object]:
    """``dualarm.gym``'s speed on `scenario` (zero residuals on `controller`, whole episodes):
    ``gym_steps_per_s`` of one environment by ticks per step ({"1": …, "10": …}),
    ``gym_vector2_steps_per_s`` and ``gym_vector8_steps_per_s`` (environment steps per second
    of the vector environment, 10 ticks a step, 2 threads), and ``gym_overhead_us``: the time
    per step of 10 ticks beyond 10 × `tick_us` (this process's ``closed_loop_tick_us``);
    ``gym_overhead_us_own_ticks`` the same beyond the ticks' own time in the run;
    ``gym_reset_ms`` a reset that restores the start's snapshot and ``gym_randomized_reset_ms``
    one that rebuilds the run with everything randomised (medians of 5). All None without
    Gymnasium or `enabled`."""
    try:
        if not enabled:
            raise ImportError
        from dualarm.gym import CarryEnv, CarryVectorEnv
    except ImportError:
        return dict.fromkeys(GYM_KEYS)
    out: dict[str, object] = {"gym_steps_per_s": {}}
    for ticks in (1, 10):
        env = CarryEnv(scenario, controller=controller, ticks_per_step=ticks)
        env.reset(seed=0)
        zero = np.zeros(14)
        ticks_wall = env._run._loop.wall_s
        start, steps, done = time.perf_counter(), 0, False
        while not done:
            _, _, terminated, truncated, _ = env.step(zero)
            done, steps = terminated or truncated, steps + 1
        wall = time.perf_counter() - start
        out["gym_steps_per_s"][str(ticks)] = steps / wall
        if ticks == 10:
            out["gym_overhead_us"] = 1e6 * wall / steps - 10 * tick_us
            own = env._run._loop.wall_s - ticks_wall
            out["gym_overhead_us_own_ticks"] = 1e6 * (wall - own) / steps
    env = CarryEnv(scenario, controller=controller)
    for key, options in (("gym_reset_ms", None), ("gym_randomized_reset_ms", {"randomize": True})):
        times = [1e3 * env.reset(seed=k, options=options)[1]["reset_s"] for k in range(5)]
        out[key] = float(statistics.median(times))
    for n in (2, 8):
        vec = CarryVectorEnv(n, threads=2, scenario=scenario, controller=controller)
        vec.reset(seed=0)
        zeros = np.zeros((n, 14))
        start, steps, done = time.perf_counter(), 0, False
        while not done:
            _, _, terminated, truncated, _ = vec.step(zeros)
            done, steps = bool((terminated | truncated).all()), steps + 1
        out[f"gym_vector{n}_steps_per_s"] = n * steps / (time.perf_counter() - start)
    return out


def _reproduce_wall() -> float:
    """Wall time of ``dualarm reproduce --no-plots`` (its output into a temporary folder)."""
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        reproduce_paper(Path(tmp), plots=False)
        return time.perf_counter() - start


def text(r: dict[str, object]) -> str:
    """The report as a user reads it."""
    changes = {True: "yes", False: "no", None: "unknown"}[r["local_changes"]]

    def line(label: str, key: str, note: str = "") -> str:
        spread = f"(min {r[f'{key}_min']:.2f}, max {r[f'{key}_max']:.2f})"
        return f"  {label:<22}{r[key]:>9.2f} µs  {spread}{note}"

    overhead = 100 * (float(r["python_run_s"]) / float(r["rust_run_s"]) - 1)
    lines = [
        f"dualarm {r['version']} (revision {str(r['revision'])[:7] or '?'}, local changes: "
        f"{changes}, {r['build']} build) on {r['cpu']}, {r['cores']} cores",
        f"{r['scenario']} under {r['controller']}: {r['ticks']} ticks; medians over "
        f"{r['repeats']} batches (1000 ticks, 200 periods) and {r['runs']} runs",
        line("controller tick", "control_tick_us"),
        line(
            f"plant period ({r['engine']})",
            "plant_period_us",
            f"  {r['evaluations_per_period']} "
            + ("rapier steps" if r["engine"] == "rapier" else "evaluations"),
        ),
        line("closed-loop tick", "closed_loop_tick_us"),
        f"  {'real-time factor':<22}{r['realtime_factor']:>9.2f}",
        f"  {'run, Rust loop':<22}{r['rust_run_s']:>9.3f} s",
        f"  {'run, Simulator.run':<22}{r['python_run_s']:>9.3f} s  ({overhead:+.1f} %)",
    ]
    if "mujoco_step_us" in r:
        lines.append(
            line("MuJoCo step", "mujoco_step_us", f"  mujoco {r['mujoco_version']}, rigid, welded")
        )
        lines.append(
            f"  {'ours / MuJoCo':<22}{r['mujoco_ratio']:>9.2f}   (min {r['mujoco_ratio_min']:.2f}, "
            f"max {r['mujoco_ratio_max']:.2f}; median over {len(r['mujoco_pairs'])} pairs "
            "of our run and MuJoCo's, each timed back to back)"
        )
    if r.get("gym_overhead_us") is not None:
        per_s = r["gym_steps_per_s"]
        lines.append(
            f"  {'gym steps/s':<22}{per_s['10']:>9.0f}   (10 ticks a step; 1 tick: "
            f"{per_s['1']:.0f}; vector of 2: {r['gym_vector2_steps_per_s']:.0f}, of 8: "
            f"{r['gym_vector8_steps_per_s']:.0f})"
        )
        lines.append(f"  {'gym overhead':<22}{r['gym_overhead_us']:>9.2f} µs a step")
        lines.append(
            f"  {'gym reset':<22}{r['gym_reset_ms']:>9.2f} ms   (randomised, rebuilt: "
            f"{r['gym_randomized_reset_ms']:.1f} ms)"
        )
    if "closed_loop_tick_instructions" in r:
        if r["closed_loop_tick_instructions"] is None:
            lines.append(f"  {'instructions':<22}not counted: {r['instructions_reason']}")
        else:
            for label, key in (
                ("controller tick", "control_tick_instructions"),
                ("plant period", "plant_period_instructions"),
                ("closed-loop tick", "closed_loop_tick_instructions"),
            ):
                lines.append(
                    f"  {label:<22}{r[key]:>9,} instructions (callgrind, "
                    f"{r['instructions_build']} build)"
                )
            if r["instructions_reason"] is not None:
                lines.append(f"  {'':<22}{r['instructions_reason']}")
    if r["reproduce_wall_s"] is not None:
        lines.append(f"  {'reproduce --no-plots':<22}{r['reproduce_wall_s']:>9.2f} s")
    lines.append(f"  {'peak memory':<22}{r['peak_rss_mb']:>9.1f} MB")
    return "\n".join(lines) + "\n"
