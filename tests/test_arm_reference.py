"""Compare ``dualarm._core.ArmModel`` with the independent NumPy reference ``reference.arm_ref``.

States are drawn by a seeded NumPy RNG: q uniform within the joint limits, q̇ ~ N(0, 1) rad/s,
q̈ ~ N(0, 4) rad/s², ``N_STATES`` per arm, for both arms.

Tolerances (all far below the effect of a real bug; ``test_every_body_and_term_is_visible``
checks that each body's share of M is >= 1e9 times the M tolerance, and that the velocity
terms, the cylinder bodies' gravity and the gyroscopic term are >= 1e6..1e8 times the torque
tolerance):

* poses (flange, 13 body frames), rotation and translation entries: 1e-12 absolute (m, -);
* Jacobians vs reference: 1e-12 absolute; vs central differences of the library's FK
  (h = 1e-6, rotation from the skew part of R(q+h)R(q-h)ᵀ): 1e-8 absolute;
* mass matrices: ``max|M - M_ref| <= 1e-12 max|M_ref|``; symmetry to the same tolerance;
* inverse dynamics and gravity: ``|tau - tau_ref| <= 1e-11 scale`` per joint, with scale the
  sum of the magnitudes of the terms, ``|M| |q̈| + |C q̇| + sum_b m_b |g| |Jv_b column|``. The
  reference's velocity terms and dV/dq are derived by complex step (exact to rounding), hence
  the tight bound; the two reference formulations of C q̇ (Newton–Euler projection and
  Christoffel symbols of M) are both held to it; gravity vs central differences of V: 1e-7;
* cylinder lengths: 1e-12 m; length rates vs reference 1e-12 m/s, vs central differences 1e-8;
* kinetic energy from central differences of body_poses (h = 1e-5): 1e-8 times (body's share
  + total energy) per body, 1e-8 relative for the sums;
* URDF-rebuilt mass matrix: 1e-10 relative (the URDF prints 18 significant digits);
* mirror: poses 1e-12 absolute, M 1e-11, G 1e-10 absolute; det R = 1 and RᵀR = I to 1e-12.

Mirror note: conjugation by S = diag(-1, 1, 1, 1) maps the left arm's flange and link frames
to the right arm's, but the barrel and rod frames (x axis toward the rod pin by definition)
map to S T S Rz(pi); that follows from the conventions, it is not a library defect.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from dualarm._core import ArmModel, Scenario
from reference import arm_ref as ref

N_STATES = 30
ARMS = ("left", "right")

POSE_TOL = 1e-12
JAC_TOL = 1e-12
JAC_FD_TOL = 1e-8
JAC_FD_STEP = 1e-6
M_REL = 1e-12
TAU_REL = 1e-11
LEN_TOL = 1e-12
RATE_FD_TOL = 1e-8
KE_FD_STEP = 1e-5
KE_REL = 1e-8
URDF_REL = 1e-10

S4 = np.diag([-1.0, 1.0, 1.0, 1.0])
RZ_PI = np.diag([-1.0, -1.0, 1.0, 1.0])


@pytest.fixture(scope="module", params=ARMS)
def side(request):
    return request.param


@pytest.fixture(scope="module")
def arm(side):
    return ArmModel.load("paper", arm=side)


@pytest.fixture(scope="module")
def model(arm):
    return ref.ArmRef(arm.description())


def states(arm, n=N_STATES, seed=0):
    """n (q, q̇, q̈) triples, q within the limits; the first q is the arm's posture."""
    rng = np.random.default_rng(seed + (0 if arm.arm == "left" else 1000))
    lo, hi = np.asarray(arm.limits, dtype=float).T
    out = []
    for i in range(n):
        q = np.asarray(arm.posture, dtype=float) if i == 0 else rng.uniform(lo, hi)
        out.append((q, rng.normal(0.0, 1.0, 7), rng.normal(0.0, 2.0, 7)))
    return out


def assert_allclose_abs(got, want, tol, what):
    got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    assert got.shape == want.shape, f"{what}: shape {got.shape} != {want.shape}"
    assert np.all(np.isfinite(got)), f"{what}: library gave non-finite values"
    err = np.max(np.abs(got - want))
    assert err <= tol, f"{what}: max abs diff {err:.3e} > {tol:.1e}\nlib\n{got}\nref\n{want}"


def assert_rel_to_max(got, want, rel, what):
    got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    assert got.shape == want.shape, f"{what}: shape {got.shape} != {want.shape}"
    err = np.max(np.abs(got - want))
    bound = rel * np.max(np.abs(want))
    assert err <= bound, f"{what}: max diff {err:.3e} > {bound:.3e}\nlib\n{got}\nref\n{want}"


def assert_scaled(got, want, scale, rel, what):
    got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    assert got.shape == want.shape, f"{what}: shape {got.shape} != {want.shape}"
    err = np.abs(got - want)
    ok = err <= rel * scale + 1e-300
    assert np.all(ok), (
        f"{what}: |diff| / scale = {np.max(err / scale):.3e} > {rel:.1e}\n"
        f"lib {got}\nref {want}\nscale {scale}"
    )


def fd_twist(f, q, direction, h):
    """Central difference of a pose map along direction: (v of origin, ω), world axes.

    ω from the skew part of R(q + h d) R(q - h d)ᵀ (a small rotation by 2h ω).
    """
    tp, tm = np.asarray(f(q + h * direction)), np.asarray(f(q - h * direction))
    v = (tp[..., :3, 3] - tm[..., :3, 3]) / (2 * h)
    rr = tp[..., :3, :3] @ np.swapaxes(tm[..., :3, :3], -1, -2)
    w = 0.5 * np.stack(
        [
            rr[..., 2, 1] - rr[..., 1, 2],
            rr[..., 0, 2] - rr[..., 2, 0],
            rr[..., 1, 0] - rr[..., 0, 1],
        ],
        axis=-1,
    )
    return v, w / (2 * h)


# --------------------------------------------------------------------------------------------
# 0. The description is what docs/model.md says, and the reference itself is consistent


def test_description_shapes_and_pins(arm):
    d = arm.description()
    assert np.asarray(d["base"]).shape == (4, 4)
    assert np.asarray(d["placements"]).shape == (7, 4, 4)
    assert np.asarray(d["flange"]).shape == (4, 4)
    assert np.asarray(d["masses"]).shape == (13,)
    assert np.asarray(d["coms"]).shape == (13, 3)
    assert np.asarray(d["inertias"]).shape == (13, 3, 3)
    np.testing.assert_array_equal(d["gravity"], [0.0, 0.0, -9.81])
    assert list(d["cylinder_joints"]) == list(arm.cylinder_joints)
    a, b = np.asarray(d["barrel_pins"]), np.asarray(d["rod_pins"])
    assert a.shape == b.shape == (3, 3)
    np.testing.assert_array_equal(a[:, 2], b[:, 2])  # the triangle is planar
    assert np.all(np.asarray(d["masses"]) > 0)
    for inertia in np.asarray(d["inertias"]):
        np.testing.assert_array_equal(inertia, inertia.T)
        assert np.all(np.linalg.eigvalsh(inertia) > 0)
    assert np.asarray(arm.posture).shape == (7,)
    lo, hi = np.asarray(arm.limits).T
    assert np.all(lo < hi) and np.all(lo <= arm.posture) and np.all(arm.posture <= hi)


def test_reference_body_jacobians_match_its_own_poses_by_complex_step(arm, model):
    """Self-check: COM velocity and ω Jacobians == complex-step derivatives of body_poses."""
    h = ref.CS_STEP
    coms = model.coms
    for q, qd, _ in states(arm, n=8):
        p, rot, jv, jw = model.body_jacobians(q)
        poses = model.body_poses(q + 1j * h * qd)
        for b in range(13):
            pose = poses[b]
            com = pose[:3, 3] + pose[:3, :3] @ coms[b]
            v = com.imag / h
            w = ref.skew_vector((pose[:3, :3].imag / h) @ rot[b].T)
            np.testing.assert_allclose(v, jv[b] @ qd, rtol=0, atol=1e-13)
            np.testing.assert_allclose(w, jw[b] @ qd, rtol=0, atol=1e-13)
            np.testing.assert_allclose(com.real, p[b], rtol=0, atol=1e-15)


# --------------------------------------------------------------------------------------------
# 1. Forward kinematics


def test_forward_kinematics_and_body_poses(arm, model):
    for q, _, _ in states(arm):
        assert_allclose_abs(arm.forward_kinematics(q), model.flange(q), POSE_TOL, "flange")
        poses = np.asarray(arm.body_poses(q))
        assert poses.shape == (13, 4, 4)
        want = model.body_poses(q)
        for b in range(13):
            assert_allclose_abs(poses[b], want[b], POSE_TOL, f"body {b} at q={q}")
        # The flange is also the last link pose times the flange offset.
        assert_allclose_abs(
            arm.forward_kinematics(q), poses[6] @ model.flange_offset, POSE_TOL, "flange"
        )


# --------------------------------------------------------------------------------------------
# 2. Jacobian


@pytest.mark.parametrize("frame", ["world", "flange"])
def test_jacobian_vs_reference_and_finite_differences(arm, model, frame):
    for q, _, _ in states(arm):
        jac = np.asarray(arm.jacobian(q, frame=frame))
        assert_allclose_abs(jac, model.flange_jacobian(q, frame), JAC_TOL, f"J {frame}")
        r = np.asarray(arm.forward_kinematics(q))[:3, :3]
        fd = np.zeros((6, 7))
        for i, e in enumerate(np.eye(7)):
            v, w = fd_twist(arm.forward_kinematics, q, e, JAC_FD_STEP)
            if frame == "flange":
                v, w = r.T @ v, r.T @ w
            fd[:3, i], fd[3:, i] = v, w
        assert_allclose_abs(jac, fd, JAC_FD_TOL, f"J {frame} vs central differences")


def test_jacobian_default_frame_is_world(arm):
    q = np.asarray(arm.posture)
    np.testing.assert_array_equal(arm.jacobian(q), arm.jacobian(q, frame="world"))


# --------------------------------------------------------------------------------------------
# 3. Mass matrix


@pytest.mark.parametrize("cylinders", [True, False])
def test_mass_matrix(arm, model, cylinders):
    for q, _, _ in states(arm):
        m = np.asarray(arm.mass_matrix(q, cylinders=cylinders))
        assert_rel_to_max(m, model.mass_matrix(q, cylinders), M_REL, f"M cyl={cylinders}")
        assert_rel_to_max(m, m.T, M_REL, "M symmetry")
        np.linalg.cholesky(0.5 * (m + m.T))  # positive definite
        assert np.min(np.linalg.eigvalsh(m)) > 0


def test_mass_matrix_default_includes_cylinders(arm):
    q = np.asarray(arm.posture)
    np.testing.assert_array_equal(arm.mass_matrix(q), arm.mass_matrix(q, cylinders=True))
    np.testing.assert_array_equal(arm.gravity(q), arm.gravity(q, cylinders=True))


# --------------------------------------------------------------------------------------------
# 4. Inverse dynamics, gravity


@pytest.mark.parametrize("cylinders", [True, False])
def test_inverse_dynamics(arm, model, cylinders):
    for q, qd, qdd in states(arm):
        tau = np.asarray(arm.inverse_dynamics(q, qd, qdd, cylinders=cylinders))
        want, scale = model.inverse_dynamics(q, qd, qdd, cylinders)
        assert_scaled(tau, want, scale, TAU_REL, f"tau cyl={cylinders} q={q}")
        # Second, independent formulation of the velocity terms (Christoffel symbols of M).
        m = model.mass_matrix(q, cylinders)
        g = model.gravity_complex_step(q, cylinders)
        want2 = m @ qdd + model.bias_christoffel(q, qd, cylinders) + g
        assert_scaled(tau, want2, scale, TAU_REL, f"tau (Christoffel) cyl={cylinders}")


@pytest.mark.parametrize("cylinders", [True, False])
def test_inverse_dynamics_splits_into_m_qdd_plus_bias(arm, model, cylinders):
    """Library self-consistency: tau(q, 0, 0) = G, tau(q, 0, qdd) - G = M qdd."""
    for q, _, qdd in states(arm, n=8):
        g = np.asarray(arm.gravity(q, cylinders=cylinders))
        m = np.asarray(arm.mass_matrix(q, cylinders=cylinders))
        zero = np.zeros(7)
        tau0 = np.asarray(arm.inverse_dynamics(q, zero, zero, cylinders=cylinders))
        scale = model.gravity_scale(q, cylinders) + np.abs(m) @ np.abs(qdd)
        assert_scaled(tau0, g, scale, TAU_REL, "tau(q, 0, 0) vs gravity")
        tau1 = np.asarray(arm.inverse_dynamics(q, zero, qdd, cylinders=cylinders))
        assert_scaled(tau1 - g, m @ qdd, scale, TAU_REL, "tau(q, 0, qdd) - G vs M qdd")


@pytest.mark.parametrize("cylinders", [True, False])
def test_gravity_is_gradient_of_potential(arm, model, cylinders):
    for q, _, _ in states(arm):
        g = np.asarray(arm.gravity(q, cylinders=cylinders))
        want = model.gravity_complex_step(q, cylinders)  # dV/dq, V = -sum m g·p
        scale = model.gravity_scale(q, cylinders)
        assert_scaled(g, want, scale, TAU_REL, f"G cyl={cylinders}")
        assert_scaled(model.gravity(q, cylinders), want, scale, TAU_REL, "G analytic")
        # Central differences of the reference potential, as an independent cross-check.
        h = 1e-6
        fd = np.array(
            [
                (model.potential(q + h * e, cylinders) - model.potential(q - h * e, cylinders))
                / (2 * h)
                for e in np.eye(7)
            ]
        )
        assert_scaled(g, fd, scale, 1e-7, "G vs central differences of V")


# --------------------------------------------------------------------------------------------
# 5. Cylinders


def test_cylinder_lengths_and_rates(arm, model):
    d = arm.description()
    joints = list(d["cylinder_joints"])
    l0 = np.asarray(d["lengths_at_zero_stroke"])
    for q, qd, _ in states(arm):
        lengths = np.asarray(arm.cylinder_lengths(q), dtype=float)
        assert_allclose_abs(lengths, model.cylinder_lengths(q), LEN_TOL, "lengths")
        # Pin to pin, from the library's own frames: barrel pin in L_{j-1} P_j, rod pin in L_j.
        links = np.asarray(arm.body_poses(q))[:7]
        placements = np.asarray(d["placements"])
        for k, j in enumerate(joints):
            parent = links[j - 1] if j > 0 else np.asarray(d["base"])
            a = (parent @ placements[j] @ np.r_[d["barrel_pins"][k], 1.0])[:3]
            b = (links[j] @ np.r_[d["rod_pins"][k], 1.0])[:3]
            assert abs(lengths[k] - np.linalg.norm(b - a)) <= LEN_TOL
        assert_allclose_abs(arm.cylinder_strokes(q), lengths - l0, LEN_TOL, "strokes")
        rates = np.asarray(arm.cylinder_length_rates(q, qd), dtype=float)
        assert_allclose_abs(rates, model.cylinder_length_rates(q, qd), LEN_TOL, "rates")
        h = 1e-6
        fd = (
            np.asarray(arm.cylinder_lengths(q + h * qd))
            - np.asarray(arm.cylinder_lengths(q - h * qd))
        ) / (2 * h)
        assert_allclose_abs(rates, fd, RATE_FD_TOL, "rates vs central differences")


def test_barrel_and_rod_frames_follow_the_pins(arm):
    """Barrel origin at the barrel pin, rod origin at the rod pin, x axis along the cylinder."""
    d = arm.description()
    for q, _, _ in states(arm, n=8):
        poses = np.asarray(arm.body_poses(q))
        lengths = np.asarray(arm.cylinder_lengths(q))
        for k, j in enumerate(d["cylinder_joints"]):
            barrel, rod = poses[7 + 2 * k], poses[8 + 2 * k]
            pin_b = (poses[j] @ np.r_[d["rod_pins"][k], 1.0])[:3]
            assert_allclose_abs(rod[:3, 3], pin_b, POSE_TOL, "rod origin")
            assert_allclose_abs(rod[:3, :3], barrel[:3, :3], POSE_TOL, "rod axes")
            axis = (rod[:3, 3] - barrel[:3, 3]) / lengths[k]
            assert_allclose_abs(barrel[:3, 0], axis, POSE_TOL, "barrel x axis")
            assert_allclose_abs(barrel[:3, 2], poses[j][:3, 2], POSE_TOL, "barrel z axis")


# --------------------------------------------------------------------------------------------
# 6. Kinetic energy of each body from its own pose trajectory


def test_kinetic_energy_per_body_from_pose_differences(arm, model):
    coms, masses, inertias = model.coms, model.masses, model.inertias
    for q, qd, _ in states(arm, n=12):
        v, w = fd_twist(arm.body_poses, q, qd, KE_FD_STEP)  # along q(t) = q + t q̇
        poses = np.asarray(arm.body_poses(q))
        shares = model.body_mass_matrices(q)
        m_lib = np.asarray(arm.mass_matrix(q, cylinders=True))
        m_links = np.asarray(arm.mass_matrix(q, cylinders=False))
        total_lib = 0.5 * qd @ m_lib @ qd
        energies = np.zeros(13)
        for b in range(13):
            r = poses[b][:3, :3]
            v_com = v[b] + np.cross(w[b], r @ coms[b])
            energies[b] = (
                0.5 * masses[b] * v_com @ v_com + 0.5 * w[b] @ r @ inertias[b] @ r.T @ w[b]
            )
            share = 0.5 * qd @ shares[b] @ qd
            assert abs(energies[b] - share) <= KE_REL * (share + total_lib), (
                f"body {b}: energy from poses {energies[b]!r} != share {share!r}"
            )
        assert abs(energies.sum() - total_lib) <= KE_REL * total_lib, "all bodies vs ½q̇ᵀMq̇"
        links_lib = 0.5 * qd @ m_links @ qd
        assert abs(energies[:7].sum() - links_lib) <= KE_REL * links_lib, "links vs cyl=False"


# --------------------------------------------------------------------------------------------
# 7. URDF


def test_urdf_rebuilds_the_link_model(arm, model):
    text = arm.to_urdf()
    u = ref.description_from_urdf(text)
    urdf_model = ref.ArmRef(u)
    np.testing.assert_allclose(u["limits"], arm.limits, rtol=1e-15, atol=0)
    np.testing.assert_allclose(u["masses"], model.masses[:7], rtol=1e-15, atol=0)
    for q, _, _ in states(arm):
        m = np.asarray(arm.mass_matrix(q, cylinders=False))
        assert_rel_to_max(m, urdf_model.mass_matrix(q, cylinders=False), URDF_REL, "URDF M")
        assert_allclose_abs(arm.forward_kinematics(q), urdf_model.flange(q), POSE_TOL, "URDF FK")
        assert_allclose_abs(
            np.asarray(arm.body_poses(q))[:7], urdf_model.body_poses(q), POSE_TOL, "URDF links"
        )


def test_urdf_leaves_out_the_cylinders(arm):
    import xml.etree.ElementTree as ET

    robot = ET.fromstring(arm.to_urdf())
    revolute = [j for j in robot.findall("joint") if j.get("type") == "revolute"]
    assert len(revolute) == 7
    assert all(j.find("axis").get("xyz").split() == ["0", "0", "1"] for j in revolute)
    assert len([link for link in robot.findall("link") if link.find("inertial") is not None]) == 7


# --------------------------------------------------------------------------------------------
# 8. Mirror symmetry and proper rotations


def test_right_arm_mirrors_left():
    left = ArmModel.load("paper", arm="left")
    right = ArmModel.load("paper", arm="right")
    for q, _, _ in states(left):
        assert_allclose_abs(
            right.forward_kinematics(-q), S4 @ left.forward_kinematics(q) @ S4, POSE_TOL, "mirror"
        )
        # Links: conjugation by S. Barrel and rod: their x axis is defined to point toward the
        # rod pin, which conjugation by S would flip (S R S e_x = -S R e_x), so the mirrored
        # frame is S T S Rz(pi): same origin, x and y axes reversed.
        mirrored = S4 @ np.asarray(left.body_poses(q)) @ S4
        mirrored[7:] = mirrored[7:] @ RZ_PI
        assert_allclose_abs(right.body_poses(-q), mirrored, POSE_TOL, "mirror bodies")
        np.testing.assert_allclose(
            right.cylinder_lengths(-q), left.cylinder_lengths(q), rtol=0, atol=LEN_TOL
        )
        # V and ½q̇ᵀMq̇ are mirror-invariant, and q_right = -q_left: M equal, G opposite.
        np.testing.assert_allclose(right.mass_matrix(-q), left.mass_matrix(q), rtol=0, atol=1e-11)
        np.testing.assert_allclose(right.gravity(-q), -left.gravity(q), rtol=0, atol=1e-10)


def test_rotations_are_proper(arm):
    for q, _, _ in states(arm):
        poses = np.concatenate([np.asarray(arm.body_poses(q)), [arm.forward_kinematics(q)]])
        for pose in poses:
            r = pose[:3, :3]
            assert abs(np.linalg.det(r) - 1.0) <= 1e-12
            assert_allclose_abs(r.T @ r, np.eye(3), 1e-12, "orthonormal")
            np.testing.assert_array_equal(pose[3], [0.0, 0.0, 0.0, 1.0])


def test_from_scenario_equals_load(side):
    a = ArmModel.from_scenario(Scenario.load("paper"), arm=side)
    b = ArmModel.load("paper", arm=side)
    q = np.asarray(b.posture)
    np.testing.assert_array_equal(a.forward_kinematics(q), b.forward_kinematics(q))
    np.testing.assert_array_equal(a.mass_matrix(q), b.mass_matrix(q))


# --------------------------------------------------------------------------------------------
# 9. Bad input


BAD_Q = [np.zeros(6), np.zeros(8), np.r_[np.zeros(6), np.nan], np.r_[np.inf, np.zeros(6)]]

Q_METHODS = {
    "forward_kinematics": lambda arm, q: arm.forward_kinematics(q),
    "body_poses": lambda arm, q: arm.body_poses(q),
    "jacobian": lambda arm, q: arm.jacobian(q, frame="world"),
    "jacobian_flange": lambda arm, q: arm.jacobian(q, frame="flange"),
    "mass_matrix": lambda arm, q: arm.mass_matrix(q, cylinders=True),
    "mass_matrix_links": lambda arm, q: arm.mass_matrix(q, cylinders=False),
    "gravity": lambda arm, q: arm.gravity(q),
    "inverse_dynamics": lambda arm, q: arm.inverse_dynamics(q, np.zeros(7), np.zeros(7)),
    "cylinder_lengths": lambda arm, q: arm.cylinder_lengths(q),
    "cylinder_length_rates": lambda arm, q: arm.cylinder_length_rates(q, np.zeros(7)),
    "cylinder_strokes": lambda arm, q: arm.cylinder_strokes(q),
}


@pytest.mark.parametrize("method", sorted(Q_METHODS))
@pytest.mark.parametrize("bad", range(len(BAD_Q)))
def test_bad_q_raises(arm, method, bad):
    with pytest.raises(ValueError) as info:
        Q_METHODS[method](arm, BAD_Q[bad])
    assert re.match(r"q\b", str(info.value)), str(info.value)


@pytest.mark.parametrize("bad", range(len(BAD_Q)))
def test_bad_velocity_and_acceleration_raise(arm, bad):
    q = np.asarray(arm.posture)
    with pytest.raises(ValueError, match=r"^qd\b"):
        arm.inverse_dynamics(q, BAD_Q[bad], np.zeros(7))
    with pytest.raises(ValueError, match=r"^qdd\b"):
        arm.inverse_dynamics(q, np.zeros(7), BAD_Q[bad])
    with pytest.raises(ValueError, match=r"^qd\b"):
        arm.cylinder_length_rates(q, BAD_Q[bad])


def test_bad_frame_raises(arm):
    with pytest.raises(ValueError, match=r"^frame"):
        arm.jacobian(arm.posture, frame="bogus")


def test_bad_arm_raises():
    with pytest.raises(ValueError, match=r"^arm"):
        ArmModel.load("paper", arm="middle")
    with pytest.raises(ValueError, match=r"^arm"):
        ArmModel.from_scenario(Scenario.load("paper"), arm="middle")


# --------------------------------------------------------------------------------------------
# Sensitivity: the tolerances above would see a missing body or a dropped term


def test_every_body_and_term_is_visible(arm, model):
    q, qd, qdd = states(arm)[3]
    shares = model.body_mass_matrices(q)
    m = shares.sum(axis=0)
    for b in range(13):
        assert np.max(np.abs(shares[b])) > 1e9 * M_REL * np.max(np.abs(m)), f"body {b}"
    _, scale = model.inverse_dynamics(q, qd, qdd)
    bias = model.bias_newton_euler(q, qd)
    grav = model.gravity(q)
    assert np.max(np.abs(bias) / scale) > 1e8 * TAU_REL
    assert np.max(np.abs(grav - model.gravity(q, cylinders=False)) / scale) > 1e8 * TAU_REL
    # The gyroscopic term ω × I ω alone is visible too.
    _, rot, _, jw = model.body_jacobians(q)
    gyro = sum(
        jw[b].T @ np.cross(jw[b] @ qd, model.world_inertia(rot[b], b) @ (jw[b] @ qd))
        for b in range(13)
    )
    assert np.max(np.abs(gyro) / scale) > 1e6 * TAU_REL


def test_urdf_carries_each_link_capsule_as_collision_geometry(arm):
    """Each link's collision cylinder runs from its joint to the next body's origin (the last
    link's to the flange), measured here from the model's own poses, with the link's radius."""
    import xml.etree.ElementTree as ET

    robot = ET.fromstring(arm.to_urdf())
    links = [link for link in robot.findall("link") if link.find("collision") is not None]
    assert len(links) == 7
    q = arm.posture
    poses = np.asarray(arm.body_poses(q))[:7]
    ends = [poses[j + 1][:3, 3] for j in range(6)] + [np.asarray(arm.forward_kinematics(q))[:3, 3]]
    for j, link in enumerate(links):
        length = np.linalg.norm(ends[j] - poses[j][:3, 3])
        if length < 1e-9:  # two joint axes through one point: the capsule is a sphere
            sphere = link.find("collision/geometry/sphere")
            assert float(sphere.get("radius")) == arm.link_radii[j]
            continue
        cylinder = link.find("collision/geometry/cylinder")
        assert abs(float(cylinder.get("length")) - length) < 1e-12, j
        assert float(cylinder.get("radius")) == arm.link_radii[j]
        # The cylinder's centre is the segment's midpoint, in the link frame.
        xyz = np.array([float(v) for v in link.find("collision/origin").get("xyz").split()])
        mid = poses[j][:3, :3].T @ (0.5 * (ends[j] - poses[j][:3, 3]))
        np.testing.assert_allclose(xyz, mid, atol=1e-12)
