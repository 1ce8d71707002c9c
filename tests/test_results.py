"""Results that last: every saved result carries its format version and a manifest (time,
host, build, local changes, seed, scenario), older layouts still load, a newer one is refused
naming the file, and the time series and many runs' metrics come out as pandas tables."""

from __future__ import annotations

import json
import socket
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np
import pytest

import dualarm
from dualarm.simulation import FORMAT_VERSION


@pytest.fixture(scope="module")
def short() -> dualarm.Result:
    s = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.2})
    return dualarm.Simulator(s).run("cmc", progress=False)


def test_the_manifest_says_when_where_and_from_what_a_run_was_made(short) -> None:
    m = short.manifest()
    assert m["format_version"] == FORMAT_VERSION == 4
    created = datetime.fromisoformat(m["created"])
    assert abs(datetime.now(UTC) - created) < timedelta(minutes=10)
    assert m["host"] == socket.gethostname() and "Python 3." in m["platform"]
    assert m["version"] == dualarm.__version__
    assert m["git_revision"] == dualarm._core.__git_revision__
    assert m["local_changes"] is dualarm._core.__git_dirty__
    assert (m["seed"], m["scenario_name"], m["controller"]) == (1, "paper", "cmc")


def test_a_saved_result_keeps_its_manifest_and_a_newer_format_is_refused(short, tmp_path) -> None:
    short.save(tmp_path / "r")
    meta = json.loads((tmp_path / "r.json").read_text())
    assert meta["format_version"] == FORMAT_VERSION and meta["manifest"] == short.manifest()
    assert dualarm.Result.load(tmp_path / "r").manifest() == short.manifest()
    meta["format_version"] = FORMAT_VERSION + 1
    (tmp_path / "r.json").write_text(json.dumps(meta))
    with pytest.raises(dualarm.ResultFileError, match=r"r\.json: format_version 5 is newer"):
        dualarm.Result.load(tmp_path / "r")


def test_a_result_of_the_first_format_still_loads(short, tmp_path) -> None:
    """Format 1 kept the provenance at the top level and had no manifest."""
    short.save(tmp_path / "new")
    meta = json.loads((tmp_path / "new.json").read_text())
    flat = {k: v for k, v in meta.items() if k not in ("format_version", "manifest")}
    for k in ("scenario_name", "controller", "seed", "version", "git_revision"):
        flat[k] = meta["manifest"][k]
    (tmp_path / "old.json").write_text(json.dumps(flat))
    (tmp_path / "old.npz").write_bytes((tmp_path / "new.npz").read_bytes())
    back = dualarm.Result.load(tmp_path / "old")
    assert (back.controller, back.seed, back.git_revision) == ("cmc", 1, short.git_revision)
    assert back.created == "" and back.local_changes is None
    np.testing.assert_array_equal(back.arrays["mass_estimate"], short.arrays["mass_estimate"])


def test_a_result_saved_with_flat_rows_loads_shaped(short, tmp_path) -> None:
    """Until format 3 each row was saved flat, (ticks, width), one number per tick as (ticks,)."""
    short.save(tmp_path / "new")
    meta = json.loads((tmp_path / "new.json").read_text())
    meta["format_version"] = meta["manifest"]["format_version"] = 3
    (tmp_path / "old.json").write_text(json.dumps(meta))
    flat = {k: a.reshape(len(a), -1) if a.ndim > 1 else a for k, a in short.arrays.items()}
    assert flat["pressures"].shape == (len(short.arrays["time"]), 28)
    np.savez_compressed(tmp_path / "old.npz", **flat)
    back = dualarm.Result.load(tmp_path / "old")
    assert back.arrays.keys() == short.arrays.keys()
    for name, a in short.arrays.items():
        assert back.arrays[name].shape == a.shape, name
        np.testing.assert_array_equal(back.arrays[name], a, err_msg=name)
    # Arm 2, joint 5, chamber b: entry 7 * 2 + 4 * 2 + 1 of a flat row.
    np.testing.assert_array_equal(back.arrays["pressures"][:, 1, 4, 1], flat["pressures"][:, 23])
    # A file of this format is saved shaped.
    saved = np.load(tmp_path / "new.npz")
    assert saved["pressures"].shape == short.arrays["pressures"].shape


def test_the_time_series_as_a_dataframe(short) -> None:
    frame = short.to_dataframe()
    n = len(short.arrays["time"])
    width = sum(int(np.prod(a.shape[1:])) for k, a in short.arrays.items() if k != "time")
    assert frame.shape == (n, width) and frame.index.name == "time"
    np.testing.assert_array_equal(frame.index.to_numpy(), short.arrays["time"])
    # Entry [1, 4] of the (2, 7) joint angles: arm 2, joint 5.
    np.testing.assert_array_equal(
        frame["joint_angles[1, 4]"].to_numpy(), short.arrays["joint_angles"][:, 1, 4]
    )
    np.testing.assert_array_equal(frame["mass_estimate"], short.arrays["mass_estimate"])
    assert frame.attrs["manifest"]["controller"] == "cmc"


def test_the_metrics_of_many_runs_in_one_table(short) -> None:
    s = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.2})
    pc = dualarm.Simulator(s).run("pc", progress=False)
    table = dualarm.metrics_table([short, pc])
    assert list(table["controller"]) == ["cmc", "pc"]
    assert table.loc[1, "position_error_rms_m"] == pc.metrics()["position_error_rms_m"]
    # PC estimates no object mass: its entry is missing, not zero.
    assert table.loc[0, "mass_estimate_final_kg"] == short.metrics()["mass_estimate_final_kg"]
    assert np.isnan(table.loc[1, "mass_estimate_final_kg"])


def test_progress_is_off_unless_on_a_terminal_or_asked(short, capsys) -> None:
    s = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.5})
    dualarm.Simulator(s).run("pc")
    assert capsys.readouterr().err == ""  # pytest's stderr is not a terminal
    dualarm.Simulator(s).run("pc", progress=True, label="PC 1/2")
    err = capsys.readouterr().err
    assert "PC 1/2" in err and "500/500" in err
    dualarm.run_many([s, s], workers=1, progress=True)
    assert "2/2" in capsys.readouterr().err


def test_the_library_logs_through_logging_and_prints_nothing(caplog, capsys) -> None:
    s = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.05})
    with caplog.at_level("INFO", logger="dualarm"):
        dualarm.Simulator(s).run("pc")
    assert [r.name for r in caplog.records] == ["dualarm"]
    assert "paper (pc): 50 of 50 ticks" in caplog.records[0].getMessage()
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_saved_paths_keep_a_foreign_suffix(short, tmp_path: Path) -> None:
    short.save(tmp_path / "exp.1")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["exp.1.json", "exp.1.npz"]
