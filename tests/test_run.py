"""`dualarm run` on the single-arm scenario: files, keys, metric definitions from the log."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import dualarm
from dualarm.cli import main
from dualarm.simulation import run
from metric_keys import SHARED
from reference.rotation_ref import angle_deg

KEYS = SHARED | {
    "position_error_step_window_max_m",
    "position_error_max_excl_step_m",
    "payload_mass_estimate_final_kg",
    "ramp_in_s",
}


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("run")
    assert main(["run", "single-arm-circle", "--out", str(out)]) == 0
    return out


def test_run_writes_the_log_and_the_shared_metric_keys(cli_run: Path) -> None:
    metrics = json.loads((cli_run / "metrics.json").read_text())
    assert KEYS <= metrics.keys()
    log = np.load(cli_run / "run.npz")
    assert log["time"].shape == (12000,)
    for name in ("desired_flange_position", "flange_position", "joint_angles", "strokes"):
        assert log[name].shape[0] == 12000
    assert log["pressures"].shape == (12000, 7, 2)
    assert log["body_estimates"].shape == (12000, 13, 13)
    # The single arm's goals (docs/results.md): 0.83 mm RMS, 1.9 mm maximum outside the step window.
    assert metrics["position_error_rms_m"] < 1e-3
    assert metrics["position_error_max_excl_step_m"] < 3e-3
    assert abs(metrics["payload_mass_estimate_final_kg"] / 201.363 - 1.0) < 0.05
    assert metrics["valve_saturation_fraction"] < 0.01


def test_metrics_follow_their_definitions_from_the_logged_poses(cli_run: Path) -> None:
    metrics = json.loads((cli_run / "metrics.json").read_text())
    log = np.load(cli_run / "run.npz")
    e = log["desired_flange_position"] - log["flange_position"]
    np.testing.assert_allclose(e, log["position_error"], atol=1e-15)
    t = log["time"]
    step = (t >= 2.0) & (t < 2.5)
    assert np.abs(e).max() == pytest.approx(metrics["position_error_max_m"], rel=1e-12)
    assert np.abs(e[step]).max() == pytest.approx(
        metrics["position_error_step_window_max_m"], rel=1e-12
    )
    assert np.abs(e[~step]).max() == pytest.approx(
        metrics["position_error_max_excl_step_m"], rel=1e-12
    )
    rms = np.sqrt(np.mean(np.sum(e**2, axis=1)))
    assert rms == pytest.approx(metrics["position_error_rms_m"], rel=1e-12)
    u = log["valve_commands_unsaturated"]
    assert np.mean(np.abs(u) >= 1.0) == pytest.approx(metrics["valve_saturation_fraction"])
    # Orientation error from the quaternions, independently: the angle of R_d R^T.
    ang = angle_deg(log["desired_flange_quaternion"], log["flange_quaternion"])
    assert ang.max() == pytest.approx(
        np.linalg.norm(log["orientation_error_deg"], axis=1).max(), rel=1e-6
    )


def test_run_keeps_the_scenario_and_the_estimate_report(cli_run: Path) -> None:
    meta = json.loads((cli_run / "run.json").read_text())
    body = meta["estimates"]["body_estimates"]
    # The last body starts at 0.9 x (link + payload) and its mass estimate grows.
    assert body["final"][6 * 13] > body["initial"][6 * 13] + 10.0
    # The run's count of estimates left on a bound is the report's, entry by entry.
    on_bound = sum(len(e["on_bound"]) for e in meta["estimates"].values())
    assert on_bound > 0 and meta["metrics"]["estimates_on_bounds_final"] == on_bound
    scenario = dualarm.Scenario.from_toml(meta["scenario"])
    assert scenario.name == "single-arm-circle"
    manifest = meta["manifest"]
    assert manifest["controller"] == "vdc" and manifest["version"] == dualarm.__version__


def test_an_unknown_controller_kind_is_refused() -> None:
    with pytest.raises(ValueError, match="controller"):
        run("paper", controller="lqr", progress=False)


def test_a_single_arm_kind_needs_its_table() -> None:
    with pytest.raises(ValueError, match="single_arm"):
        run("paper", controller="vdc", progress=False)
