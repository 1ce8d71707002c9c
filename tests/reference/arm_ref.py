"""Independent NumPy reference of the arm's kinematics and rigid-body dynamics.

Written from the conventions of docs/theory.md, not from the Rust code:

* link frame i: ``L_i = L_{i-1} P_i Rz(q_i)`` with ``L_{-1}`` the base pose; flange ``L_6 F``;
* cylinder k drives joint ``j = cylinder_joints[k]``; its barrel pin ``a`` is fixed in the
  pre-rotation frame ``J_j = L_{j-1} P_j``, its rod pin ``b`` in ``L_j``. In ``J_j``:
  ``w = Rz(q_j) b``, ``d = w - a``, ``l = |d|``, ``psi = atan2(d_y, d_x)``;
* barrel frame ``J_j Trans(a) Rz(psi)``, rod frame ``barrel Trans(l, 0, 0)``;
* ``M = sum_b m_b Jv_bᵀ Jv_b + Jw_bᵀ R_b I_b R_bᵀ Jw_b`` (COM velocity / angular velocity
  Jacobians in world axes); ``V = -sum_b m_b g·p_b``.

Everything is analytic in ``q`` (no ``atan2``, no ``abs``, no conjugation; ``cos psi`` and
``sin psi`` are ``d_x / l`` and ``d_y / l``), so every function also accepts a *complex* ``q``.
That lets the velocity terms be obtained by the complex-step derivative
``f'(q) v = Im f(q + i h v) / h`` (h = 1e-30), which is exact to rounding: no truncation
error and no cancellation. Two independent formulations of the velocity terms are provided:

* ``bias_newton_euler``: ``sum_b Jv_bᵀ m_b (dJv_b/dt q̇) + Jw_bᵀ (I_w dJw_b/dt q̇ + ω × I_w ω)``
  (d'Alembert / Kane projection of each body's momentum rate);
* ``bias_christoffel``: ``Ṁ q̇ - ½ ∂(q̇ᵀ M q̇)/∂q`` (Lagrange, Christoffel symbols of M).
"""

from __future__ import annotations

import numpy as np

CS_STEP = 1e-30
N_JOINTS = 7
N_BODIES = 13


def _dtype(*arrays):
    return np.result_type(float, *[np.asarray(a) for a in arrays])


def rotz(angle):
    """4x4 homogeneous rotation about z (angle may be complex)."""
    c, s = np.cos(angle), np.sin(angle)
    t = np.eye(4, dtype=_dtype(angle))
    t[0, 0], t[0, 1], t[1, 0], t[1, 1] = c, -s, s, c
    return t


def rotz_cs(c, s):
    """4x4 rotation about z given its cosine and sine."""
    t = np.eye(4, dtype=_dtype(c, s))
    t[0, 0], t[0, 1], t[1, 0], t[1, 1] = c, -s, s, c
    return t


def trans(p):
    """4x4 homogeneous translation."""
    p = np.asarray(p)
    t = np.eye(4, dtype=_dtype(p))
    t[:3, 3] = p
    return t


def rpy_matrix(roll, pitch, yaw):
    """URDF rotation R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


def cross(a, b):
    """Cross product of 3-vectors (works for complex entries, no conjugation)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def skew_vector(r):
    """Axial vector of the skew part of a 3x3 matrix: vee((R - Rᵀ) / 2)."""
    return 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])


class ArmRef:
    """Reference model built from ``ArmModel.description()`` (or an equivalent dict)."""

    def __init__(self, desc):
        self.base = np.asarray(desc["base"], dtype=float)
        self.placements = np.asarray(desc["placements"], dtype=float)
        self.flange_offset = np.asarray(desc["flange"], dtype=float)
        self.g = np.asarray(desc["gravity"], dtype=float)
        self.masses = np.asarray(desc["masses"], dtype=float)
        self.coms = np.asarray(desc["coms"], dtype=float)
        self.inertias = np.asarray(desc["inertias"], dtype=float)
        self.cyl_joints = [int(j) for j in desc.get("cylinder_joints", [])]
        self.barrel_pins = np.asarray(desc.get("barrel_pins", np.zeros((0, 3))), dtype=float)
        self.rod_pins = np.asarray(desc.get("rod_pins", np.zeros((0, 3))), dtype=float)
        assert self.placements.shape == (N_JOINTS, 4, 4)
        self.n_bodies = len(self.masses)

    # ---------------------------------------------------------------------------------------
    # Kinematics

    def frames(self, q):
        """(pre, links): pre-rotation frames J_i = L_{i-1} P_i and link frames L_i, (7, 4, 4)."""
        q = np.asarray(q)
        dt = _dtype(q)
        pre = np.zeros((N_JOINTS, 4, 4), dtype=dt)
        links = np.zeros((N_JOINTS, 4, 4), dtype=dt)
        t = self.base.astype(dt)
        for i in range(N_JOINTS):
            pre[i] = t @ self.placements[i]
            t = pre[i] @ rotz(q[i])
            links[i] = t
        return pre, links

    def flange(self, q):
        """4x4 world pose of the flange."""
        return self.frames(q)[1][-1] @ self.flange_offset

    def triangle(self, k, q):
        """Cylinder k in its pre-rotation frame: (l, cos psi, sin psi, dl/dq_j, dpsi/dq_j)."""
        j = self.cyl_joints[k]
        a, b = self.barrel_pins[k], self.rod_pins[k]
        c, s = np.cos(q[j]), np.sin(q[j])
        wx, wy = c * b[0] - s * b[1], s * b[0] + c * b[1]
        dx, dy = wx - a[0], wy - a[1]
        l2 = dx * dx + dy * dy
        length = np.sqrt(l2)
        # d/dq_j of w (and of d) is ez × w = (-w_y, w_x).
        dlength = (dx * -wy + dy * wx) / length
        dpsi = (dx * wx - dy * -wy) / l2
        return length, dx / length, dy / length, dlength, dpsi

    def cylinder_lengths(self, q):
        q = np.asarray(q)
        return np.array([self.triangle(k, q)[0] for k in range(len(self.cyl_joints))])

    def cylinder_length_rates(self, q, qd):
        q = np.asarray(q)
        return np.array([self.triangle(k, q)[3] * qd[j] for k, j in enumerate(self.cyl_joints)])

    def body_poses(self, q):
        """(13, 4, 4): the 7 link frames, then barrel and rod frame of each cylinder."""
        q = np.asarray(q)
        pre, links = self.frames(q)
        poses = list(links)
        for k, j in enumerate(self.cyl_joints):
            length, c, s, _, _ = self.triangle(k, q)
            barrel = pre[j] @ trans(self.barrel_pins[k]) @ rotz_cs(c, s)
            rod = barrel @ trans(np.array([length, 0.0 * length, 0.0 * length]))
            poses += [barrel, rod]
        return np.array(poses)

    def body_jacobians(self, q):
        """World COM positions p (nb, 3), rotations R (nb, 3, 3) and Jacobians Jv, Jw (nb, 3, 7).

        Links: the geometric Jacobian from the joint axes. Barrel and rod: the chain rule
        through psi(q_j) and l(q_j) for the driving joint, geometric for the joints before.
        """
        q = np.asarray(q)
        dt = _dtype(q)
        pre, links = self.frames(q)
        axes = links[:, :3, 2]  # z of L_i (= z of J_i, Rz keeps the axis)
        origins = links[:, :3, 3]
        nb = self.n_bodies
        p = np.zeros((nb, 3), dtype=dt)
        rot = np.zeros((nb, 3, 3), dtype=dt)
        jv = np.zeros((nb, 3, N_JOINTS), dtype=dt)
        jw = np.zeros((nb, 3, N_JOINTS), dtype=dt)

        def upstream(b, n):
            # Columns of the joints 0..n-1 that move body b rigidly.
            for i in range(n):
                jv[b, :, i] = cross(axes[i], p[b] - origins[i])
                jw[b, :, i] = axes[i]

        for i in range(N_JOINTS):
            rot[i] = links[i][:3, :3]
            p[i] = links[i][:3, 3] + rot[i] @ self.coms[i]
            upstream(i, i + 1)
        poses = self.body_poses(q)
        for k, j in enumerate(self.cyl_joints):
            _, _, _, dlength, dpsi = self.triangle(k, q)
            z = axes[j]
            pin = poses[7 + 2 * k][:3, 3]  # barrel origin (barrel pin), world
            for m, b in enumerate((7 + 2 * k, 8 + 2 * k)):
                rot[b] = poses[b][:3, :3]
                p[b] = poses[b][:3, 3] + rot[b] @ self.coms[b]
                upstream(b, j)
                jv[b, :, j] = dpsi * cross(z, p[b] - pin)
                if m == 1:  # rod: also slides along the barrel x axis
                    jv[b, :, j] += dlength * rot[b][:, 0]
                jw[b, :, j] = dpsi * z
        return p, rot, jv, jw

    def flange_jacobian(self, q, frame="world"):
        """6x7 rows [v; w] of the flange origin, world axes or flange axes."""
        q = np.asarray(q)
        _, links = self.frames(q)
        f = links[-1] @ self.flange_offset
        jac = np.zeros((6, N_JOINTS), dtype=_dtype(q))
        for i in range(N_JOINTS):
            z = links[i][:3, 2]
            jac[:3, i] = cross(z, f[:3, 3] - links[i][:3, 3])
            jac[3:, i] = z
        if frame == "flange":
            r = f[:3, :3]
            jac = np.vstack([r.T @ jac[:3], r.T @ jac[3:]])
        return jac

    # ---------------------------------------------------------------------------------------
    # Dynamics

    def bodies(self, cylinders):
        return range(self.n_bodies) if cylinders else range(N_JOINTS)

    def world_inertia(self, rot, b):
        return rot @ self.inertias[b] @ rot.T

    def body_mass_matrices(self, q):
        """(nb, 7, 7): each body's share m Jvᵀ Jv + Jwᵀ R I Rᵀ Jw."""
        _, rot, jv, jw = self.body_jacobians(q)
        return np.array(
            [
                self.masses[b] * jv[b].T @ jv[b] + jw[b].T @ self.world_inertia(rot[b], b) @ jw[b]
                for b in range(self.n_bodies)
            ]
        )

    def mass_matrix(self, q, cylinders=True):
        return self.body_mass_matrices(q)[list(self.bodies(cylinders))].sum(axis=0)

    def potential(self, q, cylinders=True):
        p = self.body_jacobians(q)[0]
        return -sum(self.masses[b] * (self.g @ p[b]) for b in self.bodies(cylinders))

    def gravity(self, q, cylinders=True):
        """G = dV/dq = -sum m Jvᵀ g (analytic)."""
        _, _, jv, _ = self.body_jacobians(q)
        return -sum(self.masses[b] * jv[b].T @ self.g for b in self.bodies(cylinders))

    def gravity_scale(self, q, cylinders=True):
        """Per joint, the sum over bodies of m_b |g| |column of Jv_b|: the size of G's terms."""
        _, _, jv, _ = self.body_jacobians(q)
        gn = np.linalg.norm(self.g)
        return sum(
            self.masses[b] * gn * np.linalg.norm(jv[b], axis=0) for b in self.bodies(cylinders)
        )

    def gravity_complex_step(self, q, cylinders=True):
        """G = dV/dq by complex step of the potential."""
        q = np.asarray(q, dtype=float)
        return np.array(
            [
                self.potential(q + 1j * CS_STEP * e, cylinders).imag / CS_STEP
                for e in np.eye(N_JOINTS)
            ]
        )

    def bias_newton_euler(self, q, qd, cylinders=True):
        """C(q, q̇) q̇ as sum_b Jv_bᵀ m_b J̇v_b q̇ + Jw_bᵀ (I_w J̇w_b q̇ + ω × I_w ω)."""
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        _, rot, jv, jw = self.body_jacobians(q)
        _, _, jv_c, jw_c = self.body_jacobians(q + 1j * CS_STEP * qd)
        jv_dot = jv_c.imag / CS_STEP  # dJ/dt = dJ/dq · q̇, exact to rounding
        jw_dot = jw_c.imag / CS_STEP
        out = np.zeros(N_JOINTS)
        for b in self.bodies(cylinders):
            inertia = self.world_inertia(rot[b], b)
            omega = jw[b] @ qd
            out += self.masses[b] * jv[b].T @ (jv_dot[b] @ qd)
            out += jw[b].T @ (inertia @ (jw_dot[b] @ qd) + np.cross(omega, inertia @ omega))
        return out

    def bias_christoffel(self, q, qd, cylinders=True):
        """C(q, q̇) q̇ = Ṁ q̇ - ½ ∂(q̇ᵀ M q̇)/∂q, derivatives of M by complex step."""
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        m_dot = self.mass_matrix(q + 1j * CS_STEP * qd, cylinders).imag / CS_STEP
        grad = np.array(
            [
                qd @ (self.mass_matrix(q + 1j * CS_STEP * e, cylinders).imag / CS_STEP) @ qd
                for e in np.eye(N_JOINTS)
            ]
        )
        return m_dot @ qd - 0.5 * grad

    def inverse_dynamics(self, q, qd, qdd, cylinders=True):
        """tau = M qdd + C qd + G, and a per-row scale: |M| |qdd| + |C qd| + gravity_scale."""
        m = self.mass_matrix(q, cylinders)
        c = self.bias_newton_euler(q, qd, cylinders)
        g = self.gravity(q, cylinders)
        tau = m @ qdd + c + g
        scale = np.abs(m) @ np.abs(qdd) + np.abs(c) + self.gravity_scale(q, cylinders)
        return tau, scale


# -------------------------------------------------------------------------------------------
# URDF


def _floats(text):
    return np.array([float(x) for x in text.split()])


def _origin(element):
    """4x4 transform of a URDF <origin> (identity when absent)."""
    t = np.eye(4)
    if element is None:
        return t
    t[:3, :3] = rpy_matrix(*_floats(element.get("rpy", "0 0 0")))
    t[:3, 3] = _floats(element.get("xyz", "0 0 0"))
    return t


def description_from_urdf(text):
    """Rebuild base, placements, flange, limits and link inertials from a URDF serial chain.

    Walks the tree from ``world`` (fixed joints before the first revolute one fold into the
    base, fixed joints after the last one into the flange). Inertial frames may carry an rpy:
    the inertia is then rotated into link axes, ``R I Rᵀ``.
    """
    import xml.etree.ElementTree as ET

    robot = ET.fromstring(text)
    links = {link.get("name"): link for link in robot.findall("link")}
    children = {}
    for joint in robot.findall("joint"):
        children.setdefault(joint.find("parent").get("link"), []).append(joint)
    pending = np.eye(4)
    placements, limits, masses, coms, inertias = [], [], [], [], []
    base = None
    name = "world"
    while name in children:
        (joint,) = children[name]
        origin = _origin(joint.find("origin"))
        kind = joint.get("type")
        name = joint.find("child").get("link")
        if kind == "fixed":
            pending = pending @ origin
            continue
        assert kind == "revolute", kind
        assert np.allclose(_floats(joint.find("axis").get("xyz")), [0, 0, 1])
        if base is None:
            base, pending = pending, np.eye(4)
        placements.append(pending @ origin)
        pending = np.eye(4)
        lim = joint.find("limit")
        limits.append([float(lim.get("lower")), float(lim.get("upper"))])
        inertial = links[name].find("inertial")
        frame = _origin(inertial.find("origin"))
        e = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
        inertia = np.array(
            [
                [e["ixx"], e["ixy"], e["ixz"]],
                [e["ixy"], e["iyy"], e["iyz"]],
                [e["ixz"], e["iyz"], e["izz"]],
            ]
        )
        masses.append(float(inertial.find("mass").get("value")))
        coms.append(frame[:3, 3])
        inertias.append(frame[:3, :3] @ inertia @ frame[:3, :3].T)
    return {
        "base": base,
        "placements": np.array(placements),
        "flange": pending,
        "limits": np.array(limits),
        "masses": np.array(masses),
        "coms": np.array(coms),
        "inertias": np.array(inertias),
        "gravity": np.array([0.0, 0.0, -9.81]),
    }
