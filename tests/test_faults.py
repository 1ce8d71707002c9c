"""The built-in faults: the recovery rule on a hand-made series, and `dualarm faults` end to end."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import dualarm
from dualarm import faults
from dualarm.cli import main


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
    assert len(cases) == 12
    for name, entry in cases:
        s = dualarm.Scenario.from_toml(f'extends = "paper"\n[[faults]]\n{entry}\n')
        assert "[[faults]]" in s.to_toml(), name


def test_the_faults_command_runs_every_case_under_pc_and_cmc(tmp_path: Path, capsys) -> None:
    assert main(["faults", "--no-plots", "--out", str(tmp_path)]) == 0
    rows = json.loads((tmp_path / "faults.json").read_text())
    assert len(rows) == 24 and all(r["completed"] for r in rows)
    by = {(r["case"], r["controller"]): r for r in rows}
    # As crates/sim/tests/faults.rs measures: a noise burst leaves no trace; a 100 ms frozen
    # encoder is the worst case under both (3.15x and 4.02x the peak error).
    for c in ("pc", "cmc"):
        burst = by["encoder noise burst", c]
        assert burst["peak_error_ratio"] == pytest.approx(1.0, abs=0.01)
        assert burst["recovery_s"] is not None and burst["recovery_s"] <= 3.0
        assert by["encoder frozen", c]["peak_error_ratio"] > 3.0
    table = capsys.readouterr().out
    rows_shown = [line for line in table.splitlines() if line.startswith("| ")]
    assert len(rows_shown) == 13 and any(line.startswith("| valve stuck |") for line in rows_shown)
