"""The built-in faults: the recovery rule on a hand-made series, and `dualarm faults` end to end."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import dualarm
from dualarm import faults
from dualarm.cli import main
from dualarm.simulation import run


def test_recovery_is_the_first_window_from_which_every_later_one_is_within_the_factor() -> None:
    clean = np.ones(12)
    hit = clean.copy()
    hit[4:7] = 3.0  # the fault's aftermath
    hit[8] = 1.3  # a relapse: recovery only after it
    assert faults._recovery(hit, clean, end=4.5) == pytest.approx(4.5)
    hit[8] = 1.1
    assert faults._recovery(hit, clean, end=4.5) == pytest.approx(2.5)
    hit[-1] = 2.0
    assert faults._recovery(hit, clean, end=4.5) is None


def test_every_case_is_a_valid_fault_entry() -> None:
    cases = dualarm._core.fault_cases()
    assert len(cases) == 14
    for name, entry in cases:
        s = dualarm.Scenario.from_toml(f'extends = "paper"\n[[faults]]\n{entry}\n')
        assert "[[faults]]" in s.to_toml(), name


def test_the_faults_command_runs_every_case_under_pc_and_cmc(tmp_path: Path, capsys) -> None:
    assert main(["faults", "--no-plots", "--out", str(tmp_path)]) == 0
    rows = json.loads((tmp_path / "faults.json").read_text())
    assert len(rows) == 28 and all(r["completed"] for r in rows)
    by = {(r["case"], r["controller"]): r for r in rows}
    # As crates/sim/tests/faults.rs measures: a noise burst leaves no trace; a 100 ms frozen
    # encoder, replaced by its stroke 10 ms in, none either (6.8x and 14.3x the peak error without
    # the sensor monitor); the valve's flow loss, found 45-47 ms in by the valve check, stays
    # within the bounds (1.76x and 1.88x; 3.57x and 3.67x without the check).
    for c in ("pc", "cmc"):
        for case in ("encoder noise burst", "encoder frozen"):
            assert by[case, c]["peak_error_ratio"] == pytest.approx(1.0, abs=0.01), case
            assert by[case, c]["recovery_s"] is not None and by[case, c]["recovery_s"] <= 1.0
        loss = by["valve flow -30 %", c]
        assert 1.5 < loss["peak_error_ratio"] < 2.2 and loss["within_bounds"]
        assert loss["recovery_s"] == pytest.approx(0.0)
        # A frozen chamber pressure transducer, replaced 10 ms in by the pressure the required
        # force implies, leaves no trace.
        assert by["pressure sensor frozen", c]["peak_error_ratio"] == pytest.approx(1.0, abs=0.01)
    table = capsys.readouterr().out
    rows_shown = [line for line in table.splitlines() if line.startswith("| ")]
    assert len(rows_shown) == 15 and any(line.startswith("| valve stuck |") for line in rows_shown)


def test_the_faults_command_runs_two_at_once_against_twice_the_bounds(
    tmp_path: Path, capsys
) -> None:
    assert main(["faults", "--combinations", "--no-plots", "--out", str(tmp_path)]) == 0
    rows = json.loads((tmp_path / "faults.json").read_text())
    assert len(rows) == 6 and all(r["completed"] for r in rows)
    by = {(r["case"], r["controller"]): r for r in rows}
    # As crates/sim/tests/faults.rs measures: every pair within twice the bounds (CMC's frozen
    # encoder with the valve's flow loss did not recover before the valve check).
    assert [r["case"] for r in rows if not r["within_bounds"]] == []
    for c in ("pc", "cmc"):
        # The frozen encoder, replaced 10 ms in, adds little to the flow loss (1.76x and 1.88x
        # alone: the valve check reads the stroke and the pressures, not the encoder); the
        # frozen stroke and the stuck valve leave no trace.
        assert 1.6 < by["encoder frozen + valve flow -30 %", c]["peak_error_ratio"] < 2.1
        pair = by["stroke sensor frozen + valve stuck", c]
        assert pair["peak_error_ratio"] == pytest.approx(1.0, abs=0.02)
        assert pair["peak_internal_force_ratio"] == pytest.approx(1.0, abs=0.02)
    table = capsys.readouterr().out
    assert sum(line.startswith("| ") for line in table.splitlines()) == 4


@pytest.mark.parametrize(
    ("scenario", "controller"),
    [("paper", "pc"), ("paper", "cmc"), ("single-arm-circle", "vdc")],
)
def test_the_sensor_monitor_raises_nothing_with_sensor_noise(
    scenario: str, controller: str
) -> None:
    # docs/results.md's false-alarm check: the disagreement's largest standard deviation is about
    # 2.1e-4 rad (J6's stroke noise over its shortest lever), a tenth of the threshold. The single
    # arm is paper's left arm, its monitor the same.
    noisy = dualarm.Scenario.load(scenario).with_overrides(
        {
            "sensors.encoder_noise": 2e-5,
            "sensors.stroke_noise": 2e-5,
            "sensors.pressure_noise": 0.5e5,
            "sensors.force_noise": 20.0,
            "sensors.torque_noise": 5.0,
        }
    )
    r = run(noisy, controller)
    assert r.completed
    arms = (7,) if controller == "vdc" else (2, 7)
    assert r.arrays["sensor_flags"].shape == (12000, *arms)
    assert not np.any(r.arrays["sensor_flags"])
    if controller != "vdc":
        assert r.arrays["wrist_flags"].shape == (12000, 2)
        assert not np.any(r.arrays["wrist_flags"])
    assert not [w for w in r.warnings if w.startswith("sensor monitor")]


def test_a_frozen_encoder_is_named_in_the_result_s_warnings_10_ms_in() -> None:
    entry = dict(dualarm._core.fault_cases())["encoder frozen"]
    s = dualarm.Scenario.from_toml(f'extends = "paper"\n[[faults]]\n{entry}\n')
    r = run(s.with_overrides({"trajectory.duration": 4.5}), "pc")
    flagged = r.arrays["time"][r.arrays["sensor_flags"].reshape(len(r.arrays["time"]), -1).any(1)]
    assert flagged[0] == pytest.approx(4.010, abs=1e-9) and flagged[-1] < 4.1
    (w,) = [w for w in r.warnings if w.startswith("sensor monitor")]
    assert "at 4.010 s arm 1 J2 encoder stopped changing" in w and "until 4.100 s" in w


def test_the_wrist_estimator_recovers_from_the_added_mass_and_rides_out_a_dead_wrist() -> None:
    # docs/results.md, "The unknown-object estimator under the faults": CMC with the wrist-sensor
    # estimator weighs the 50 kg (recovered in 1.0 s, where the paper's law does not recover), and
    # the wrist check keeps its dropout within the bounds (3.00x the peak error without it).
    rows = faults.study(controllers=("cmc-wrist",), workers=2)
    by = {r.case: r for r in rows}
    assert len(rows) == 14 and all(r.completed for r in rows)
    added = by["50 kg added"]
    assert added.within_bounds and added.recovery_s == pytest.approx(1.0)
    dropout = by["wrist sensor dropout"]
    assert dropout.within_bounds and dropout.peak_error_ratio < 2.0
    # The valve check finds the flow loss 47 ms in and rescales the valve's model (2.38x, 1.90x,
    # recovered at once; 4.05x, 3.23x and no recovery before it).
    assert by["valve flow -30 %"].within_bounds


def test_the_sensor_monitor_raises_nothing_on_the_fault_free_runs_of_the_issue() -> None:
    # docs/results.md's false-alarm list: compare's 25 variants (their sensor noise on alternate
    # ones) under PC, CMC and CMC with the wrist-sensor estimator, pick-carry-place's table
    # contacts (its wrists jump by kilonewtons in a period) under PC and CMC, and paper under
    # PC-adaptive: no flag, angle, pressure or wrist.
    from dualarm.comparison.objects import configuration, variants
    from dualarm.simulation import run_many

    base = dualarm.Scenario.load("paper")
    jobs = {
        label: [base.with_overrides({**v.overrides, **configuration(label)[1]}) for v in variants()]
        for label in ("pc", "cmc", "cmc-wrist")
    }
    results = {label: run_many(s, configuration(label)[0], workers=2) for label, s in jobs.items()}
    place = dualarm.Scenario.load("pick-carry-place")
    results["pick-carry-place"] = [run(place, c) for c in ("pc", "cmc")]
    results["pc-adaptive"] = [run(base, "pc-adaptive")]
    flagged = []
    for label, runs in results.items():
        for k, r in enumerate(runs):
            assert r.completed, (label, k)
            if [w for w in r.warnings if w.startswith("sensor monitor")]:
                flagged.append((label, k))
            assert not np.any(r.arrays["sensor_flags"]) and not np.any(r.arrays["wrist_flags"])
    assert len(results["cmc"]) == 25 and flagged == []
