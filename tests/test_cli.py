"""The command line: the demo and the design report write what they promise; bad input is one
line of error, not a traceback."""

import json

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
    assert "smallest Jacobian singular value" in capsys.readouterr().out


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
