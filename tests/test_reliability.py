"""Inputs that used to crash, hang or mislead, each with the clear error or status it gets now."""

from __future__ import annotations

import _thread
import json
import os
import threading
from pathlib import Path

import numpy as np
import pytest

import dualarm
from dualarm.cli import main


def test_a_cycle_of_extends_is_a_value_error_naming_the_chain(tmp_path: Path) -> None:
    (tmp_path / "self.toml").write_text('extends = "self.toml"\n')
    (tmp_path / "m1.toml").write_text('extends = "m2.toml"\n')
    (tmp_path / "m2.toml").write_text('extends = "m1.toml"\n')
    with pytest.raises(ValueError, match=r"extends: a cycle: .*self\.toml → .*self\.toml"):
        dualarm.Scenario.load(str(tmp_path / "self.toml"))
    with pytest.raises(ValueError, match=r"a cycle: .*m1\.toml → .*m2\.toml → .*m1\.toml"):
        dualarm.Scenario.load(str(tmp_path / "m1.toml"))
    assert main(["run", str(tmp_path / "m1.toml"), "--out", str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()  # refused before anything was written


def test_python_values_that_nest_without_end_are_refused() -> None:
    base = dualarm.Scenario.load("paper")
    circular: dict = {}
    circular["a"] = circular
    with pytest.raises(ValueError, match="object.mass.*deeper than 64"):
        base.with_overrides({"object.mass": circular})
    deep: list = [1.0]
    for _ in range(10_000):
        deep = [deep]
    with pytest.raises(ValueError, match="deeper than 64"):
        base.with_overrides({"object.mass": deep})


@pytest.mark.parametrize("step", [1e-300, 5e-324, 1e-8])
def test_an_integrator_step_that_would_never_finish_a_tick_is_refused(step: float) -> None:
    with pytest.raises(ValueError, match="plant.integrator_step"):
        dualarm.Scenario.load("paper").with_overrides({"plant.integrator_step": step})


def test_a_toml_syntax_error_says_where() -> None:
    with pytest.raises(ValueError, match=r"line 3, column"):
        dualarm.Scenario.from_toml('extends = "paper"\n[object]\nmass = [1,\n')


def short_result() -> dualarm.Result:
    s = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.02})
    return dualarm.Simulator(s).run(controller="cmc", progress=False)


def test_save_keeps_a_suffix_it_did_not_add_and_refuses_to_overwrite(tmp_path: Path) -> None:
    a, b = short_result(), short_result()
    b.summary["marker"] = 2.0
    a.save(tmp_path / "exp.1")
    b.save(tmp_path / "exp.2")
    assert (tmp_path / "exp.1.npz").exists() and (tmp_path / "exp.2.json").exists()
    assert "marker" not in dualarm.Result.load(tmp_path / "exp.1").metrics()
    assert dualarm.Result.load(tmp_path / "exp.2.json").metrics()["marker"] == 2.0
    with pytest.raises(dualarm.ResultFileError, match=r"exp\.1\.npz: exists"):
        b.save(tmp_path / "exp.1")
    b.save(tmp_path / "exp.1", overwrite=True)
    assert dualarm.Result.load(tmp_path / "exp.1").metrics()["marker"] == 2.0
    # No temporary file is left behind.
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "exp.1.json",
        "exp.1.npz",
        "exp.2.json",
        "exp.2.npz",
    ]


def test_save_replaces_a_symlink_instead_of_writing_through_it(tmp_path: Path) -> None:
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    (tmp_path / "run.npz").symlink_to(target)
    short_result().save(tmp_path / "run", overwrite=True)
    assert target.read_text() == "keep me"
    assert not (tmp_path / "run.npz").is_symlink()


@pytest.mark.parametrize(
    "damage",
    ["truncated npz", "empty json", "not json", "no metrics", "json list", "broken scenario"],
)
def test_loading_a_damaged_result_names_the_file(tmp_path: Path, damage: str) -> None:
    short_result().save(tmp_path / "r")
    npz, meta = tmp_path / "r.npz", tmp_path / "r.json"
    data = json.loads(meta.read_text())
    if damage == "truncated npz":
        npz.write_bytes(npz.read_bytes()[:100])
        bad = npz
    elif damage == "empty json":
        meta.write_text("")
        bad = meta
    elif damage == "not json":
        meta.write_text("{oops")
        bad = meta
    elif damage == "no metrics":
        del data["metrics"]
        meta.write_text(json.dumps(data))
        bad = meta
    elif damage == "json list":
        meta.write_text("[1, 2]")
        bad = meta
    else:
        data["scenario"] = data["scenario"].replace("mass = 402.726", "mass = -1.0")
        meta.write_text(json.dumps(data))
        bad = meta
    with pytest.raises(dualarm.ResultFileError, match=str(bad.name)):
        dualarm.Result.load(tmp_path / "r")


def test_a_non_finite_valve_command_stops_the_run_and_says_so() -> None:
    gains = [1.0e-4, 1e308, 6.0e-5, 3.0e-3, 4.0e-5, 2.0e-3, 5.0e-5]
    s = dualarm.Scenario.load("paper").with_overrides(
        {"controller.arm.rate_gains": gains, "trajectory.duration": 0.5}
    )
    with pytest.raises(dualarm.SimulationError) as stopped:
        dualarm.Simulator(s).run(controller="cmc", progress=False)
    e = stopped.value
    assert e.quantity == "valve_commands_unsaturated" and e.arm in (0, 1) and e.joint is not None
    assert not np.isfinite(e.value) and 0.0 <= e.time < 0.5
    assert str(e).startswith(f"the run stopped at t = {e.time:.3f} s, arm {e.arm + 1}, joint")
    result = e.result
    assert not result.completed and result.stop["quantity"] == e.quantity
    assert result.error is not None and result.error.startswith("valve_commands_unsaturated")
    assert len(result.arrays["time"]) > 0
    # Without raising, the same partial result comes back.
    again = dualarm.Simulator(s).run(controller="cmc", progress=False, raise_on_error=False)
    assert again.stop == result.stop and len(again.arrays["time"]) == len(result.arrays["time"])


def test_the_cli_checks_out_before_the_run(tmp_path: Path, capsys) -> None:
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "old.txt").write_text("x")
    args = ["run", "paper", "--set", "trajectory.duration=0.05", "--no-plots", "--out", str(busy)]
    assert main(args) == 2
    assert "--force" in capsys.readouterr().err
    assert sorted(os.listdir(busy)) == ["old.txt"]
    assert main([*args, "--force"]) == 0
    assert json.loads((busy / "metrics.json").read_text())["completed"] is True
    file_out = tmp_path / "a-file"
    file_out.write_text("")
    assert main(["reproduce", "--no-plots", "--out", str(file_out)]) == 2


def test_ctrl_c_in_the_cli_exits_130_and_records_an_incomplete_run(
    tmp_path: Path, capsys, ctrl_c_handled
) -> None:
    out = tmp_path / "run"
    timer = threading.Timer(1.5, _thread.interrupt_main)
    timer.start()
    try:
        status = main(["run", "paper", "--set", "trajectory.duration=120", "--out", str(out)])
    finally:
        timer.cancel()
    assert status == 130
    assert "interrupted at t = " in capsys.readouterr().out
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["completed"] is False
    log = np.load(out / "run.npz")
    assert 0 < len(log["time"]) < 120_000


def test_a_run_that_goes_wrong_without_stopping_warns(tmp_path: Path, capsys) -> None:
    heavy = dualarm.Scenario.load("paper").with_overrides(
        {"object.mass": 4000.0, "trajectory.duration": 1.0}
    )
    result = dualarm.Simulator(heavy).run(controller="cmc", progress=False)
    assert result.completed
    # Measured: 34.9 % saturated; θ̂_O's mass at its upper bound, 4 × the 322.18 kg guess.
    assert any(w.startswith("the valves saturated in") for w in result.warnings)
    assert any("mass estimate ended on its upper bound (1288.72 kg" in w for w in result.warnings)
    # The loop's watch: the rest state already needs 409 bar in the elbow's rod side.
    assert any(
        w.startswith("a chamber pressure left [cavitation, relief + 10 %]: first p_b of arm 1 J4")
        for w in result.warnings
    )
    result.save(tmp_path / "heavy")
    assert dualarm.Result.load(tmp_path / "heavy").warnings == result.warnings
    calm = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 1.0})
    assert dualarm.Simulator(calm).run(controller="cmc", progress=False).warnings == []
    out = tmp_path / "cli"
    args = ["run", "paper", "--no-plots", "--out", str(out), "--set", "object.mass=4000"]
    assert main([*args, "--set", "trajectory.duration=1.0"]) == 0
    assert "warning: the valves saturated" in capsys.readouterr().out
    # And the sensor monitor's: the overloaded machine's start moves each J7 vane chamber's
    # pressure increment by 115 bar in its second period, beyond the pressure check's 10 bar, and
    # its J6 and J7 valves, saturated, pass 69-80 % of their models' flows for 10 periods from
    # 0.66 s on (docs/theory.md §2.6 and §2.7: the checks assume a machine within its envelope).
    warnings = json.loads((out / "metrics.json").read_text())["warnings"]
    monitor = [w for w in warnings if w.startswith("sensor monitor")]
    chambers = [w for w in monitor if " J7 chamber " in w and "at 0.002 s" in w]
    valves = [w for w in monitor if " valve passed " in w]
    assert len(chambers) == 2 and len(monitor) == len(chambers) + len(valves)
    assert sorted(w.split(" valve ")[0][-8:] for w in valves) == [
        "arm 1 J6",
        "arm 1 J7",
        "arm 2 J6",
        "arm 2 J7",
    ]
    assert len(warnings) == 3 + len(monitor)


def test_scenario_errors_are_value_errors_of_the_package_family() -> None:
    with pytest.raises(dualarm.ScenarioError, match=r"^object\.mass: ") as caught:
        dualarm.Scenario.load("paper").with_overrides({"object.mass": -1.0})
    assert isinstance(caught.value, ValueError) and isinstance(caught.value, dualarm.Error)
    for bad in (lambda: dualarm.Scenario.load("nope"), lambda: dualarm.Simulator("nope")):
        with pytest.raises(dualarm.ScenarioError):
            bad()
    with pytest.raises(TypeError):
        dualarm.Scenario.from_toml(b'extends = "paper"')  # a Python value of the wrong type


def test_actuator_estimates_resting_on_a_bound_are_warned_of() -> None:
    # The valves 70 % weaker than the controller believes: its valve estimates run to their
    # bounds (measured at 2 s: 19 of 28, and 19 of the 49 friction estimates).
    # (Left to run on, the controller's command turns NaN at 2.324 s: the loop stops it there.)
    s = dualarm.Scenario.load("single-arm-circle").with_overrides(
        {"controller.uncertainty.valve_flow": 0.3, "trajectory.duration": 2.0}
    )
    warnings = dualarm.Simulator(s).run(progress=False).warnings
    assert any(
        w.endswith(
            "valve estimates ended on a bound of their adaptation: the truth may lie outside it"
        )
        for w in warnings
    )
    # The shipped run ends with none on a bound (one friction estimate touches one at 3 s).
    assert dualarm.Simulator("single-arm-circle").run(progress=False).warnings == []
