"""The MJCF export loads in MuJoCo as the same machine: its joint-space mass matrix at the start
posture (mj_fullM) equals ours of the arms lumped the same way, the flange sites are our forward
kinematics, the object's grasp sites coincide with them (the welds hold at the start), and the
lumping is an approximation of the exact arm of a stated size. `dualarm export` writes it."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import dualarm
from dualarm.cli import main


@pytest.fixture(scope="module")
def machine():
    s = dualarm.Scenario.load("paper")
    model = mujoco.MjModel.from_xml_string(s.to_mjcf())
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    return s, model, data


def site(model, data, name):
    k = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
    return data.site_xpos[k], data.site_xmat[k].reshape(3, 3)


def test_the_mass_matrix_is_ours_of_the_lumped_arms(machine) -> None:
    s, model, data = machine
    assert (model.nq, model.nv) == (7 + 7 + 7, 7 + 7 + 6)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    for a, side in enumerate(("left", "right")):
        arm = dualarm.ArmModel.from_scenario(s, arm=side)
        q = data.qpos[7 * a : 7 * a + 7].copy()
        ours = arm.lumped(q).mass_matrix(q)
        block = full[7 * a : 7 * a + 7, 7 * a : 7 * a + 7]
        np.testing.assert_allclose(block, ours, atol=1e-9 * np.abs(ours).max())
        # Lumping neglects the barrels' and rods' own rotation: measured 1.05 of 168 kg·m².
        gap = np.abs(arm.mass_matrix(q) - ours).max()
        assert 0.1 < gap < 0.02 * np.abs(ours).max(), gap
    # The arms are separate trees: MuJoCo couples them only through the welds (constraints).
    assert np.all(full[:7, 7:14] == 0.0)
    # The object's free body: its mass on the translational diagonal.
    np.testing.assert_allclose(np.diag(full)[14:17], 402.726, rtol=1e-12)


def test_the_grasp_frames_are_the_flanges(machine) -> None:
    s, model, data = machine
    for a, side in enumerate(("left", "right")):
        fk = dualarm.ArmModel.from_scenario(s, arm=side).forward_kinematics(
            data.qpos[7 * a : 7 * a + 7]
        )
        p, r = site(model, data, f"T{a + 1}")
        np.testing.assert_allclose(p, fk[:3, 3], atol=1e-12)
        np.testing.assert_allclose(r, fk[:3, :3], atol=1e-12)
        p, r = site(model, data, f"object_T{a + 1}")
        np.testing.assert_allclose(p, fk[:3, 3], atol=1e-9)
        np.testing.assert_allclose(r, fk[:3, :3], atol=1e-9)
    # The object starts where the path starts.
    np.testing.assert_allclose(data.qpos[14:17], [0.0, 1.5, 1.05], atol=1e-12)


def test_the_cli_exports_mjcf_and_urdf(tmp_path, capsys) -> None:
    out = tmp_path / "paper.xml"
    assert main(["export", "mjcf", "--out", str(out)]) == 0
    assert mujoco.MjModel.from_xml_path(str(out)).nbody == 1 + 2 * 8 + 1
    assert main(["export", "mjcf", "--out", str(out)]) == 2
    assert f"{out}: exists" in capsys.readouterr().err
    urdf = tmp_path / "left.urdf"
    assert main(["export", "urdf", "--arm", "left", "--out", str(urdf)]) == 0
    assert urdf.read_text().startswith("<?xml")
