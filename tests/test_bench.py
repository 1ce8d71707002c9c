"""The speed report: every figure the issue names is there, positive and consistent with the
others (a closed-loop tick costs at least a controller tick; the real-time factor is simulated
over wall time), with the machine and the build; `dualarm bench --json` prints one object.
Timings are not asserted against targets: speed is measured by criterion (docs/speed.md)."""

from __future__ import annotations

import json
import math
import shutil

import pytest

import dualarm
from dualarm import _native, bench, instructions
from dualarm.cli import main

KEYS = {
    "control_tick_us",
    "plant_period_us",
    "closed_loop_tick_us",
    "realtime_factor",
    "reproduce_wall_s",
    "peak_rss_mb",
    "evaluations_per_period",
    "engine",
    "python_run_s",
    "rust_run_s",
    "cpu",
    "cores",
    "build",
    "version",
    "revision",
}


def test_the_report_holds_every_figure_and_they_agree() -> None:
    short = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 1.0})
    r = bench.report(short, "cmc", repeats=2, runs=1, reproduce=False)
    assert KEYS <= r.keys() and r["reproduce_wall_s"] is None
    for k in ("control_tick_us", "plant_period_us", "closed_loop_tick_us"):
        assert 0 < r[f"{k}_min"] <= r[k] <= r[f"{k}_max"], k
    assert r["closed_loop_tick_us"] > r["control_tick_us"]
    assert r["ticks"] == 1000
    assert abs(r["realtime_factor"] - 1.0 / r["rust_run_s"]) < 1e-9 * r["realtime_factor"]
    # paper: one RK4 step of 1 ms a period: its first stage is the last period's sensor read (the
    # spools' rates redone for the new commands), then three stages and this period's read.
    assert r["evaluations_per_period"] == 4
    assert r["build"] == _native.choose()
    assert r["version"] == dualarm.__version__ and r["cores"] >= 1
    assert "controller tick" in bench.text(r) and "µs" in bench.text(r)
    # The Gymnasium figures: positive numbers (speed is measured, never asserted).
    per_s = r["gym_steps_per_s"]
    assert set(per_s) == {"1", "10"} and all(v > 0 for v in per_s.values())
    for k in ("gym_vector2_steps_per_s", "gym_vector8_steps_per_s"):
        assert isinstance(r[k], float) and r[k] > 0, k
    for k in ("gym_overhead_us", "gym_overhead_us_own_ticks"):
        assert isinstance(r[k], float) and math.isfinite(r[k]), k
    # Beyond the ticks' own time the step does work: overhead, not a difference of timings.
    assert r["gym_overhead_us_own_ticks"] > 0
    assert 0 < r["gym_reset_ms"] and 0 < r["gym_randomized_reset_ms"]
    assert "gym steps/s" in bench.text(r) and "gym reset" in bench.text(r)


def test_the_report_times_the_engine_the_scenario_names() -> None:
    short = dualarm.Scenario.load("paper").with_overrides(
        {"trajectory.duration": 0.2, "plant.engine": "rapier", "plant.rapier.step": 1.25e-4}
    )
    r = bench.report(short, "cmc", repeats=1, runs=1, reproduce=False, gym=False)
    # Eight 0.125 ms rapier steps per 1 ms period, where the exact engine counts 4 evaluations.
    assert r["engine"] == "rapier" and r["evaluations_per_period"] == 8
    assert "plant period (rapier)" in bench.text(r) and "rapier steps" in bench.text(r)


def test_the_mujoco_comparison_times_its_step_on_the_export() -> None:
    short = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 1.0})
    r = bench.report(short, "cmc", repeats=3, runs=1, reproduce=False, mujoco=True, gym=False)
    assert 0 < r["mujoco_step_us_min"] <= r["mujoco_step_us"] <= r["mujoco_step_us_max"]
    # The ratio is the median over pairs of our run and MuJoCo's, each pair timed back to back.
    pairs = r["mujoco_pairs"]
    assert len(pairs) == 3 and all(ours > 0 and mj > 0 for ours, mj in pairs)
    ratios = sorted(ours / mj for ours, mj in pairs)
    assert r["mujoco_ratio"] == ratios[1]
    assert (r["mujoco_ratio_min"], r["mujoco_ratio_max"]) == (ratios[0], ratios[2])
    assert r["mujoco_step_us"] == sorted(mj for _, mj in pairs)[1]
    # Our timing in a pair is a whole closed-loop run, as the report's own closed-loop tick: the
    # same quantity, within twice the twofold swing of a shared machine's speed.
    tick = r["closed_loop_tick_us"]
    assert all(tick / 4 < ours < 4 * tick for ours, _ in pairs)
    assert "ours / MuJoCo" in bench.text(r) and "3 pairs" in bench.text(r)


def test_the_cli_prints_one_json_object(capsys) -> None:
    # The Gymnasium timings are tested on a short scenario (the first test), not on the whole path.
    args = ["bench", "--json", "--repeats", "1", "--runs", "1", "--no-reproduce", "--no-gym"]
    # The report times a dual-arm controller: a single-arm scenario is refused, naming the fix.
    assert main([*args, "--scenario", "single-arm-circle", "--controller", "cmc"]) == 2
    assert 'run it with "vdc"' in capsys.readouterr().err
    assert main(args) == 0
    r = json.loads(capsys.readouterr().out)
    assert KEYS <= r.keys() and r["scenario"] == "paper" and r["controller"] == "cmc"
    assert all(r[k] is None for k in bench.GYM_KEYS)


INSTRUCTIONS = (
    "plant_period_instructions",
    "control_tick_instructions",
    "closed_loop_tick_instructions",
)


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not on PATH")
def test_callgrind_counts_a_period_and_the_ticks() -> None:
    r = instructions.count("paper", "cmc")
    # The build counted is the one loaded, unless valgrind cannot run it, which the reason says.
    if r["instructions_build"] == dualarm._core.__build__:
        assert r["instructions_reason"] is None
    else:
        assert r["instructions_build"] == "portable"
        assert "the portable core was counted" in r["instructions_reason"]
    plant, control, closed = (r[k] for k in INSTRUCTIONS)
    # docs/speed.md's counts: about 182 k, 68 k and 265 k. A closed-loop tick is a plant period,
    # a controller tick (in other states here) and the watch and the log.
    assert 1e5 < plant < 1e6 and 2e4 < control < 5e5
    assert 0.9 * (plant + control) < closed < 2 * plant + control


def test_without_valgrind_the_counts_are_none_and_say_why(monkeypatch) -> None:
    monkeypatch.setattr(instructions.shutil, "which", lambda _: None)
    r = instructions.count("paper", "cmc")
    assert all(r[k] is None for k in INSTRUCTIONS)
    assert r["instructions_reason"] == "valgrind is not on PATH"
    short = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.2})
    report = bench.report(
        short, "cmc", repeats=1, runs=1, reproduce=False, instructions=True, gym=False
    )
    assert "not counted: valgrind is not on PATH" in bench.text(report)


def test_a_bad_quantity_names_its_field() -> None:
    with pytest.raises(ValueError, match="what"):
        dualarm._core.instruction_batch(dualarm.Scenario.load("paper"), "cmc", "tick", 1)
