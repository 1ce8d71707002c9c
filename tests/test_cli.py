"""The command line: the demo and the design report write what they promise; bad input is one
line of error, not a traceback."""

import json
from pathlib import Path

import pytest

import dualarm
from dualarm.cli import main


def test_demo_writes_its_summary(tmp_path):
    assert main(["demo", "--out", str(tmp_path), "--no-plots"]) == 0
    summary = json.loads((tmp_path / "step_response.json").read_text())
    assert 0.1 < summary["extend_velocity_m_s"] < 0.3
    assert -0.3 < summary["retract_velocity_m_s"] < -0.1
    assert (tmp_path / "step_response.npz").exists()


def test_design_report_meets_the_sizing_rules(tmp_path, capsys):
    assert main(["design-report", "paper", "--out", str(tmp_path), "--no-plots"]) == 0
    report = json.loads((tmp_path / "design_report.json").read_text())
    for side in ("left", "right"):
        arm = report[side]
        assert arm["min_singular_value_m"] >= 0.15
        assert arm["max_reach_ratio"] < 0.85
        assert min(arm["joint_margin_deg"]) >= 10.0
        assert min(arm["stroke_margin_fraction"]) >= 0.05
        assert all(r is None or r >= 2.0 for r in arm["capacity_ratio"])
        kinds = [a["kind"] for a in arm["actuators"]]
        assert kinds == ["rotary", "cylinder"] * 3 + ["rotary"]
        assert all(a["bore"] <= 0.1 for a in arm["actuators"] if a["kind"] == "cylinder")
        assert all(a["valve_flow_lpm_at_70bar"] <= 100.0 + 1e-9 for a in arm["actuators"])
    out = capsys.readouterr().out
    assert "smallest Jacobian singular value" in out
    # The arms' closest approach along the path (the two last links, welded to the box's ends,
    # left out); no support in paper.
    c = report["clearance"]
    assert c["links"] != [7, 7] and 0.8 < c["arms_m"] < 1.5, c
    assert c["object_m"] > 0.0 and c["supports_m"] is None
    assert "closest approach of the arms" in out


def test_design_report_finds_the_table_of_pick_carry_place(tmp_path, capsys):
    assert main(["design-report", "pick-carry-place", "--out", str(tmp_path), "--no-plots"]) == 0
    c = json.loads((tmp_path / "design_report.json").read_text())["clearance"]
    assert 0.0 < c["supports_m"] < 0.3, c
    assert "to the supports" in capsys.readouterr().out


def test_bad_input_is_one_line_naming_the_key_and_exit_status_2(tmp_path, capsys):
    status = main(["run", "paper", "--set", "object.mas=3", "--out", str(tmp_path / "r")])
    err = capsys.readouterr().err
    assert status == 2
    assert err.startswith("dualarm run: error: object.mas: unknown field")
    assert "Traceback" not in err and not (tmp_path / "r").exists()
    assert main(["run", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "m")]) == 2
    assert "missing.toml" in capsys.readouterr().err
    for bad in ("object.mass", "object.mass=abc"):
        assert main(["run", "paper", "--set", bad, "--out", str(tmp_path / "b")]) == 2
        err = capsys.readouterr().err
        assert err.startswith("dualarm run: error: ") and "object.mass" in err, err
        assert err.count("\n") == 1, err


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"dualarm {dualarm.__version__}"


def test_discovery_commands_list_scenarios_keys_and_metrics(capsys) -> None:
    import dualarm
    from dualarm.reference import scenario_reference

    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    for name in dualarm.Scenario.builtin_names():
        assert f"{name} " in out and dualarm.Scenario.load(name).description in out
    assert main(["keys"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == len(dualarm.scenario_keys())
    assert lines[1].startswith("object.mass [kg]: number")
    assert main(["metrics"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == len(dualarm.metric_info())
    # The committed reference is what the declarations generate: the docs cannot drift.
    committed = Path(__file__).resolve().parent.parent / "docs" / "scenario-reference.md"
    assert committed.read_text() == scenario_reference()


def test_a_controller_the_scenario_does_not_describe_is_an_error_naming_the_fix(
    capsys, tmp_path, monkeypatch
) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["run", "single-arm-circle", "--controller", "cmc", "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "controller.kind" in err and '"vdc"' in err
    assert main(["run", "paper", "--controller", "vdc", "--no-plots"]) == 2
    assert "single-arm-circle" in capsys.readouterr().err
    # The default output folders it made before the error are gone again.
    assert list(tmp_path.iterdir()) == []


def test_show_prints_the_resolved_scenario_with_units_sources_and_overrides(capsys) -> None:
    import tomllib

    assert main(["show", "paper", "--set", "object.mass=480", "--set", "plant.engine=exact"]) == 0
    text = capsys.readouterr().out
    mass = next(line for line in text.splitlines() if line.startswith("mass = 480"))
    assert mass.endswith("# kg · set by override (object.mass)"), mass
    period = next(line for line in text.splitlines() if line.startswith("period = "))
    assert period.endswith("# s · [P] T = 10 s"), period
    # It is the scenario: it loads back equal to the one the overrides make.
    expected = dualarm.Scenario.load("paper").with_overrides(
        {"object.mass": 480, "plant.engine": "exact"}
    )
    shown = dualarm.Scenario.from_toml(text)
    assert tomllib.loads(shown.to_toml()) == tomllib.loads(expected.to_toml())
    assert main(["show", "paper", "--set", "object.mass=-1"]) == 2
    assert "object.mass" in capsys.readouterr().err


def test_keys_of_a_scenario_give_each_keys_value(capsys) -> None:
    assert main(["keys", "paper"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == len(dualarm.scenario_keys())
    assert lines[1].startswith("object.mass = 402.726 [kg]: number")
    # A key the scenario leaves out shows its default only.
    engine = next(line for line in lines if line.startswith("plant.engine"))
    assert engine.startswith("plant.engine: ") and 'default "exact"' in engine


def test_animate_and_view_a_saved_run(tmp_path, capsys) -> None:
    import rerun as rr
    from PIL import Image

    run = tmp_path / "run"
    args = ["run", "paper", "--set", "trajectory.duration=0.3", "--no-plots", "--out", str(run)]
    assert main(args) == 0
    gif = tmp_path / "paper.gif"
    assert main(["animate", str(run), "--out", str(gif), "--fps", "10", "--dpi", "30"]) == 0
    with Image.open(gif) as image:
        assert image.n_frames == 3  # 0.3 s at 10 frames per simulated second
    # An existing file is kept without --force, with one line naming it.
    assert main(["animate", str(run), "--out", str(gif), "--dpi", "30"]) == 2
    assert f"{gif}: exists" in capsys.readouterr().err
    rrd = tmp_path / "paper.rrd"
    assert main(["view", str(run), "--out", str(rrd), "--every", "100"]) == 0
    times = set()
    for chunk in rr.chunk.RrdReader(rrd).stream().to_chunks():
        batch = chunk.to_record_batch()
        if "sim_time" in batch.schema.names:
            times |= {t for t in batch.column("sim_time").to_pylist() if t is not None}
    assert len(times) == 3  # ticks 0, 100, 200
    assert main(["view", str(tmp_path / "nothing"), "--out", str(rrd), "--force"]) == 2
    assert "nothing.json" in capsys.readouterr().err
