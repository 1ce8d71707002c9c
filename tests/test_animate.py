"""The animation's geometry against the arm model and the run's log, and the files it writes."""

import os
import sys

import matplotlib.animation
import numpy as np
import pytest
from PIL import Image

import dualarm
from dualarm.animate import animate, machine_frames, rotation_quaternion, rotation_rpy

TICKS = [0, 250, 599]


def test_rpy_follows_the_scenario_convention():
    """Three angles none of which is a multiple of 90°, so that every product in the matrix
    counts, against the matrix the model builds from the same table."""
    rpy = [-80.0, 15.0, 25.0]
    flange = {"xyz": [0.0, 0.35, 0.0], "rpy_deg": rpy}
    scenario = dualarm.Scenario.load("paper").with_overrides({"arm.flange": flange})
    pose = dualarm.ArmModel.from_scenario(scenario).description()["flange"]
    np.testing.assert_allclose(rotation_rpy(*np.radians(rpy)), pose[:3, :3], atol=1e-12)


def test_quaternion_is_w_first():
    half = np.sqrt(0.5)
    np.testing.assert_allclose(
        rotation_quaternion([half, 0, 0, half]), [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-12
    )


def test_arms_follow_the_models_kinematics(moving_cmc):
    frames = machine_frames(moving_cmc, TICKS)
    q = moving_cmc.arrays["joint_angles"]
    assert frames["joints"].shape == (3, 2, 9, 3)
    np.testing.assert_array_equal(frames["time"], moving_cmc.arrays["time"][TICKS])
    for a, arm in enumerate(("left", "right")):
        model = dualarm.ArmModel.from_scenario(moving_cmc.scenario, arm=arm)
        description = model.description()
        for k, tick in enumerate(TICKS):
            flange = model.forward_kinematics(q[tick, a])
            np.testing.assert_allclose(frames["flanges"][k, a], flange, atol=1e-12)
            np.testing.assert_allclose(frames["joints"][k, a, -1], flange[:3, 3], atol=1e-12)
            np.testing.assert_allclose(frames["joints"][k, a, 0], description["base"][:3, 3])
            # The pins are the cylinder's ends: their distance is its length.
            lengths = np.linalg.norm(np.diff(frames["pins"][k, a], axis=1)[:, 0], axis=1)
            np.testing.assert_allclose(lengths, model.cylinder_lengths(q[tick, a]), atol=1e-12)
            # Each pin stays where the model puts it on its link, off the joint's axis.
            for pins, table in ((0, "barrel_pins"), (1, "rod_pins")):
                lever = np.linalg.norm(
                    frames["pins"][k, a, :, pins] - frames["pivots"][k, a], axis=1
                )
                np.testing.assert_allclose(
                    lever, np.linalg.norm(description[table], axis=1), atol=1e-12
                )
            barrel = np.linalg.norm(
                frames["barrel_ends"][k, a] - frames["pins"][k, a, :, 0], axis=1
            )
            np.testing.assert_allclose(barrel, description["lengths_at_zero_stroke"], atol=1e-12)
        # docs/model.md: upper arm 1.0 m (J2 to J4), forearm 0.95 m (J4 to J6), wrist 0.35 m.
        joints = frames["joints"][:, a]
        for i, j, length in ((2, 4, 1.0), (4, 6, 0.95), (6, 8, 0.35)):
            np.testing.assert_allclose(
                np.linalg.norm(joints[:, i] - joints[:, j], axis=1), length, atol=1e-12
            )


def test_object_and_grasps_sit_in_the_flanges(moving_cmc):
    """The grasp is a weld: {T1} and {T2}, placed from the logged pose of {O}, are the flanges."""
    frames = machine_frames(moving_cmc, TICKS)
    np.testing.assert_allclose(frames["grasps"], frames["flanges"], atol=1e-6)
    # The run moved: the check is not of one pose three times.
    assert np.linalg.norm(frames["object"][2, :3, 3] - frames["object"][0, :3, 3]) > 1e-3
    centre = frames["box"].mean(axis=1)
    np.testing.assert_allclose(centre, moving_cmc.arrays["object_position"][TICKS], atol=1e-12)
    rotation = frames["object"][:, :3, :3]
    local = np.einsum("kji,kcj->kci", rotation, frames["box"] - centre[:, None])
    np.testing.assert_allclose(np.abs(local), np.broadcast_to([0.4, 0.2, 0.08], local.shape))
    # {T1} at the box's −x end face, {T2} at its +x end face (paper's grasp_left: x = −0.4).
    ends = np.einsum("kji,kgj->kgi", rotation, frames["grasps"][:, :, :3, 3] - centre[:, None])
    np.testing.assert_allclose(ends[..., 0], [[-0.4, 0.4]] * 3, atol=1e-12)


def test_single_arm_frames(moving_vdc):
    frames = machine_frames(moving_vdc, TICKS)
    assert frames["joints"].shape == (3, 1, 9, 3)
    assert "box" not in frames and "grasps" not in frames
    np.testing.assert_allclose(
        frames["joints"][:, 0, -1], moving_vdc.arrays["flange_position"][TICKS], atol=1e-9
    )


def test_ticks_out_of_the_run_are_refused(moving_cmc):
    with pytest.raises(ValueError, match=r"ticks"):
        machine_frames(moving_cmc, [600])


def _frames(path):
    with Image.open(path) as im:
        return im.n_frames, im.size, im.info["duration"]


def test_gif_plays_at_real_time(moving_cmc, tmp_path):
    out = tmp_path / "run.gif"
    # 10 frames a second of a 1 kHz run: every 100th tick, 6 frames over 0.6 s.
    assert animate(moving_cmc, out, fps=10, dpi=40) == out
    assert _frames(out) == (6, (320, 240), 100)
    assert os.listdir(tmp_path) == ["run.gif"]
    animate(moving_cmc, tmp_path / "first.gif", every=50, seconds=0.3, dpi=40)
    assert _frames(tmp_path / "first.gif")[0] == 6


def test_single_arm_draws(moving_vdc, tmp_path):
    out = animate(moving_vdc, tmp_path / "one.gif", fps=10, dpi=40, seconds=0.2)
    assert _frames(out)[:2] == (2, (320, 240))


def test_existing_file_is_kept_unless_overwrite(moving_cmc, tmp_path):
    out = tmp_path / "run.gif"
    out.write_bytes(b"mine")
    with pytest.raises(dualarm.ResultFileError, match="run.gif"):
        animate(moving_cmc, out, fps=10, dpi=20, seconds=0.1)
    assert out.read_bytes() == b"mine"
    # A symlink is replaced by the new file, never written through.
    link = tmp_path / "link.gif"
    link.symlink_to(out)
    with pytest.raises(dualarm.ResultFileError, match="link.gif"):
        animate(moving_cmc, link, fps=10, dpi=20, seconds=0.1)
    animate(moving_cmc, link, fps=10, dpi=20, seconds=0.1, overwrite=True)
    assert not link.is_symlink() and out.read_bytes() == b"mine"
    assert _frames(link)[0] == 1
    assert sorted(os.listdir(tmp_path)) == ["link.gif", "run.gif"]


def test_bad_output_and_arguments(moving_cmc, tmp_path, monkeypatch):
    with pytest.raises(ValueError, match=r"'\.png'"):
        animate(moving_cmc, tmp_path / "run.png")
    # Neither a system ffmpeg nor imageio-ffmpeg's.
    monkeypatch.setattr(matplotlib.animation.writers, "is_available", lambda name: False)
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(ValueError, match=r"ffmpeg.*\.gif"):
        animate(moving_cmc, tmp_path / "run.mp4")
    for bad in ({"fps": 0}, {"every": 0}, {"seconds": -1.0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            animate(moving_cmc, tmp_path / "run.gif", **bad)
    assert os.listdir(tmp_path) == []


def test_a_failed_write_leaves_nothing(moving_cmc, tmp_path, monkeypatch):
    grab, grabbed = matplotlib.animation.PillowWriter.grab_frame, []

    def fail_after_one(self, **kwargs):
        if grabbed:
            raise RuntimeError("disk full")
        grabbed.append(grab(self, **kwargs))

    monkeypatch.setattr(matplotlib.animation.PillowWriter, "grab_frame", fail_after_one)
    with pytest.raises(RuntimeError, match="disk full"):
        animate(moving_cmc, tmp_path / "run.gif", fps=10, dpi=20)
    assert os.listdir(tmp_path) == []


def test_mp4(moving_cmc, tmp_path, monkeypatch):
    out = animate(moving_cmc, tmp_path / "run.mp4", fps=10, dpi=40)
    assert out.read_bytes()[4:8] == b"ftyp" and out.stat().st_size > 1000
    # Without a system ffmpeg, imageio-ffmpeg's binary writes it (CI installs the package).
    monkeypatch.setattr(matplotlib.animation.writers, "is_available", lambda name: name != "ffmpeg")
    again = animate(moving_cmc, tmp_path / "bundled.mp4", fps=10, dpi=40)
    assert again.read_bytes()[4:8] == b"ftyp" and again.stat().st_size > 1000
