"""The Rerun recording read back: its series against the log, its machine against the model."""

import os
import sys

import numpy as np
import pyarrow as pa
import pytest
import rerun as rr

import dualarm
from dualarm.view import write_recording

EVERY = 100
TICKS = np.arange(0, 600, EVERY)


def read(path):
    """entity → {"time": ns (rows,), component: [row values]} of the temporal rows, sorted by
    time, and entity → {component: value} of the static ones."""
    temporal, static = {}, {}
    for chunk in rr.chunk.RrdReader(path).stream().to_chunks():
        batch = chunk.to_record_batch()
        names = [n for n in batch.schema.names if ":" in n]
        if chunk.is_static:
            static.setdefault(chunk.entity_path, {}).update(
                {n: batch.column(n).to_pylist()[-1] for n in names}
            )
            continue
        rows = temporal.setdefault(chunk.entity_path, {"time": []})
        rows["time"] += batch.column("sim_time").cast(pa.int64()).to_pylist()
        for n in names:
            rows.setdefault(n, []).extend(batch.column(n).to_pylist())
    for rows in temporal.values():
        order = np.argsort(rows["time"], kind="stable")
        for n, values in rows.items():
            rows[n] = [values[i] for i in order]
    return temporal, static


@pytest.fixture(scope="module")
def recording(moving_cmc, tmp_path_factory):
    out = tmp_path_factory.mktemp("rrd") / "run.rrd"
    assert write_recording(moving_cmc, out, every=EVERY) == out
    assert os.listdir(out.parent) == ["run.rrd"]
    return read(out)


def scalars(rows):
    return np.array([r for r in rows["Scalars:scalars"]])


def test_series_are_the_logged_arrays(moving_cmc, recording):
    temporal, static = recording
    a = moving_cmc.arrays
    series = temporal["/series/position_error_mm"]
    # One row per recorded tick, at the tick's simulated time.
    np.testing.assert_array_equal(series["time"], np.round(a["time"][TICKS] * 1e9).astype(int))
    np.testing.assert_allclose(scalars(series), 1e3 * a["position_error"][TICKS], rtol=1e-12)
    force = scalars(temporal["/series/internal_force_N"])
    excess = a["internal_wrench_excess"][TICKS]
    np.testing.assert_allclose(force[:, :3], excess[:, :3], rtol=1e-12)
    np.testing.assert_allclose(force[:, 3], np.linalg.norm(excess[:, :3], axis=1), rtol=1e-12)
    moment = scalars(temporal["/series/internal_moment_Nm"])
    np.testing.assert_allclose(moment[:, :3], excess[:, 3:], rtol=1e-12)
    wrenches = a["true_grasp_wrenches"][TICKS]
    np.testing.assert_allclose(
        scalars(temporal["/series/grasp_force_N/T2"]), wrenches[:, 1, :3], rtol=1e-12
    )
    np.testing.assert_allclose(
        scalars(temporal["/series/grasp_moment_Nm/T1"]), wrenches[:, 0, 3:], rtol=1e-12
    )
    mass = scalars(temporal["/series/mass_estimate_kg"])
    np.testing.assert_allclose(mass[:, 0], a["mass_estimate"][TICKS], rtol=1e-12)
    assert static["/series/internal_force_N"]["SeriesLines:names"] == ["x", "y", "z", "norm"]


def test_machine_is_the_models(moving_cmc, recording):
    """Positions go through Rerun as float32: 1e-6 m covers its rounding on a 2 m scene."""
    temporal, static = recording
    q = moving_cmc.arrays["joint_angles"]
    frames = np.array(temporal["/world/frames"]["Arrows3D:origins"])
    axes = np.array(temporal["/world/frames"]["Arrows3D:vectors"])
    assert frames.shape == (len(TICKS), 6, 3)
    for a, arm in enumerate(("left", "right")):
        model = dualarm.ArmModel.from_scenario(moving_cmc.scenario, arm=arm)
        links = temporal[f"/world/arms/{arm}/links"]["LineStrips3D:strips"]
        rods = temporal[f"/world/arms/{arm}/rods"]["LineStrips3D:strips"]
        assert len(links) == len(TICKS)
        for k, tick in enumerate(TICKS):
            flange = model.forward_kinematics(q[tick, a])
            np.testing.assert_allclose(links[k][0][-1], flange[:3, 3], atol=1e-6)
            # {Ti}'s arrows start at the flange and run along its axes.
            np.testing.assert_allclose(frames[k, 3 * a : 3 * a + 3], [flange[:3, 3]] * 3, atol=1e-6)
            np.testing.assert_allclose(
                axes[k, 3 * a : 3 * a + 3], 0.15 * flange[:3, :3].T, atol=1e-6
            )
            lengths = np.linalg.norm(np.diff(np.array(rods[k]), axis=1)[:, 0], axis=1)
            np.testing.assert_allclose(lengths, model.cylinder_lengths(q[tick, a]), atol=1e-6)
    box = temporal["/world/object"]
    np.testing.assert_allclose(
        np.array(box["Boxes3D:centers"])[:, 0],
        moving_cmc.arrays["object_position"][TICKS],
        atol=1e-6,
    )
    wxyz = moving_cmc.arrays["object_quaternion"][TICKS]
    np.testing.assert_allclose(
        np.array(box["Boxes3D:quaternions"])[:, 0], wxyz[:, [1, 2, 3, 0]], atol=1e-6
    )
    np.testing.assert_allclose(static["/world/object"]["Boxes3D:half_sizes"], [[0.4, 0.2, 0.08]])
    desired = np.array(static["/world/path/desired"]["LineStrips3D:strips"][0])
    np.testing.assert_allclose(desired, moving_cmc.arrays["desired_object_position"], atol=1e-6)


def test_single_arm_recording(moving_vdc, tmp_path):
    out = write_recording(moving_vdc, tmp_path / "one.rrd", every=EVERY)
    temporal, _ = read(out)
    assert "/world/object" not in temporal and "/world/arms/right/links" not in temporal
    mass = scalars(temporal["/series/mass_estimate_kg"])
    np.testing.assert_allclose(mass[:, 0], moving_vdc.arrays["payload_mass_estimate"][TICKS])
    origins = np.array(temporal["/world/frames"]["Arrows3D:origins"])
    np.testing.assert_allclose(
        origins[:, 0], moving_vdc.arrays["flange_position"][TICKS], atol=1e-6
    )
    assert rr.chunk.RrdReader(out).blueprints()


def test_existing_file_is_kept_unless_overwrite(moving_cmc, tmp_path):
    out = tmp_path / "run.rrd"
    out.write_bytes(b"mine")
    with pytest.raises(dualarm.ResultFileError, match="run.rrd"):
        write_recording(moving_cmc, out, every=EVERY)
    assert out.read_bytes() == b"mine"
    write_recording(moving_cmc, out, every=300, overwrite=True)
    assert len(read(out)[0]["/series/position_error_mm"]["time"]) == 2
    assert os.listdir(tmp_path) == ["run.rrd"]


def test_bad_arguments(moving_cmc, tmp_path):
    with pytest.raises(ValueError, match=r"'\.gif'"):
        write_recording(moving_cmc, tmp_path / "run.gif")
    with pytest.raises(ValueError, match="every"):
        write_recording(moving_cmc, tmp_path / "run.rrd", every=0)
    assert os.listdir(tmp_path) == []


def test_missing_rerun_says_what_to_install(moving_cmc, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "rerun", None)
    with pytest.raises(ImportError, match=r"pip install 'dualarm\[rerun\]'"):
        write_recording(moving_cmc, tmp_path / "run.rrd")
