"""A Ctrl-C while results are written: held until they are whole, then reported as an interrupt;
a second one aborts the write and leaves no part of a file. The interrupt is sent from inside the
writer (numpy's savez_compressed, or the rename that ends every write), not by timing."""

from __future__ import annotations

import csv
import io
import json
import os
import signal
import threading
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import dualarm
from dualarm.cli import main
from dualarm.errors import HeldInterrupt
from dualarm.files import deferred_interrupt

SHORT = {"trajectory.duration": 0.2}


def interrupting(write: Callable, times: int = 1) -> Callable:
    """`write` that first sends itself `times` Ctrl-Cs (only on its first call)."""
    calls = []

    def hooked(*args: object, **kwargs: object) -> object:
        if not calls:
            for _ in range(times):
                signal.raise_signal(signal.SIGINT)
        calls.append(args)
        return write(*args, **kwargs)

    return hooked


@pytest.fixture(scope="module")
def short_cmc() -> dualarm.Result:
    scenario = dualarm.Scenario.load("paper").with_overrides(SHORT)
    return dualarm.Simulator(scenario).run(controller="cmc", progress=False)


def assert_same_arrays(saved: dict[str, np.ndarray], result: dualarm.Result) -> None:
    assert sorted(saved) == sorted(result.arrays) and len(result.arrays["time"]) == 200
    for name, a in result.arrays.items():
        np.testing.assert_array_equal(saved[name], a, err_msg=name)


def test_save_holds_a_ctrl_c_until_both_files_are_written(
    tmp_path: Path, monkeypatch, ctrl_c_handled, short_cmc
) -> None:
    monkeypatch.setattr(np, "savez_compressed", interrupting(np.savez_compressed))
    with pytest.raises(HeldInterrupt):
        short_cmc.save(tmp_path / "r")
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert sorted(os.listdir(tmp_path)) == ["r.json", "r.npz"]
    with np.load(tmp_path / "r.npz") as saved:
        assert_same_arrays(dict(saved), short_cmc)
    meta = json.loads((tmp_path / "r.json").read_text())
    assert meta["completed"] is True and meta["metrics"] == short_cmc.summary


def test_a_second_ctrl_c_aborts_the_save_and_leaves_no_part_file(
    tmp_path: Path, monkeypatch, ctrl_c_handled, short_cmc
) -> None:
    monkeypatch.setattr(np, "savez_compressed", interrupting(np.savez_compressed, times=2))
    with pytest.raises(KeyboardInterrupt) as caught:
        short_cmc.save(tmp_path / "r")
    assert not isinstance(caught.value, HeldInterrupt)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert os.listdir(tmp_path) == []


def test_a_ctrl_c_while_the_cli_writes_a_run_keeps_it_whole(
    tmp_path: Path, monkeypatch, capsys, ctrl_c_handled, short_cmc
) -> None:
    out = tmp_path / "i"
    monkeypatch.setattr(np, "savez_compressed", interrupting(np.savez_compressed))
    args = ["run", "paper", "--controller", "cmc", "--set", "trajectory.duration=0.2"]
    assert main([*args, "--no-plots", "--out", str(out)]) == 130
    assert capsys.readouterr().out == f"interrupted after the run: results written to {out}/\n"
    assert sorted(os.listdir(out)) == ["metrics.json", "run.json", "run.npz"]
    with np.load(out / "run.npz") as saved:
        assert_same_arrays(dict(saved), short_cmc)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["completed"] is True and metrics["error"] is None
    assert metrics["position_error_max_m"] == short_cmc.summary["position_error_max_m"]


def test_a_second_ctrl_c_while_the_cli_writes_aborts_without_a_part_file(
    tmp_path: Path, monkeypatch, ctrl_c_handled
) -> None:
    out = tmp_path / "i"
    monkeypatch.setattr(np, "savez_compressed", interrupting(np.savez_compressed, times=2))
    args = ["run", "paper", "--set", "trajectory.duration=0.2", "--no-plots", "--out", str(out)]
    with pytest.raises(KeyboardInterrupt) as caught:
        main(args)
    assert not isinstance(caught.value, HeldInterrupt)
    assert os.listdir(out) == []


def test_a_ctrl_c_after_a_streamed_run_still_writes_its_metrics(
    tmp_path: Path, monkeypatch, capsys, ctrl_c_handled, short_cmc
) -> None:
    out = tmp_path / "s"
    # The streamed run's only chunk is its last, written after the loop.
    monkeypatch.setattr(np, "savez_compressed", interrupting(np.savez_compressed))
    args = ["run", "paper", "--controller", "cmc", "--set", "trajectory.duration=0.2", "--stream"]
    assert main([*args, "--out", str(out)]) == 130
    assert capsys.readouterr().out == f"interrupted after the run: results written to {out}/\n"
    assert sorted(os.listdir(out)) == ["log-00000.npz", "metrics.json", "run.json", "run.npz"]
    assert_same_arrays(dualarm.Result.load(out / "run").arrays, short_cmc)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["completed"] is True
    assert metrics["internal_force_max_n"] == short_cmc.summary["internal_force_max_n"]


@pytest.mark.parametrize(
    ("command", "files"),
    [
        (
            ["compare", "--duration", "0.2", "--workers", "2", "--no-plots"],
            ["compare-summary.csv", "compare.csv", "compare.md"],
        ),
        (
            ["sweep", "paper", "--grid", "trajectory.duration=0.1,0.2", "--workers", "2"],
            ["sweep.csv", "sweep.parquet"],
        ),
    ],
)
def test_a_ctrl_c_while_a_command_writes_is_held_until_its_folder_is_complete(
    tmp_path: Path, monkeypatch, capsys, ctrl_c_handled, command: list[str], files: list[str]
) -> None:
    whole = tmp_path / "whole"
    assert main([*command, "--out", str(whole)]) == 0
    capsys.readouterr()
    out = tmp_path / "held"
    # The rename that ends every write: the interrupt comes as the first file is written.
    monkeypatch.setattr(os, "replace", interrupting(os.replace))
    assert main([*command, "--out", str(out)]) == 130
    assert capsys.readouterr().out == f"interrupted after the run: results written to {out}/\n"
    assert sorted(os.listdir(out)) == files
    for name in files:
        if name.endswith((".csv", ".md")):
            assert without_wall_time(out / name) == without_wall_time(whole / name), name


def without_wall_time(table: Path) -> list[list[str]]:
    """A CSV or markdown table's cells, the runs' wall times (wall_s, which vary) left out."""
    text = table.read_text()
    if table.suffix == ".csv":
        rows = list(csv.reader(io.StringIO(text)))
    else:
        rows = [line.split("|") for line in text.split("\n")]
    wall = [k for k, cell in enumerate(rows[0]) if cell.strip() == "wall_s"]
    return [[c for k, c in enumerate(row) if k not in wall] for row in rows]


def test_deferral_leaves_other_threads_and_an_ignored_sigint_alone(ctrl_c_handled) -> None:
    seen = []

    def in_a_worker() -> None:
        with deferred_interrupt():
            seen.append(signal.getsignal(signal.SIGINT))

    worker = threading.Thread(target=in_a_worker)
    worker.start()
    worker.join()
    assert seen == [signal.default_int_handler]
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with deferred_interrupt():
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    signal.signal(signal.SIGINT, signal.default_int_handler)
    with deferred_interrupt():
        holding = signal.getsignal(signal.SIGINT)
        with deferred_interrupt():
            # A block within another is part of it: the outer one alone holds and raises.
            assert signal.getsignal(signal.SIGINT) is holding
    assert holding is not signal.default_int_handler
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
