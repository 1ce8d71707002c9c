"""Independent NumPy reference of the VDC control equations.

Written from the equations in docs/theory.md (§0 eqs. (1)-(28), §1.2-§1.5, §2.2), not from the
Rust code. Conventions: twists are [v; ω], wrenches are [f; m]; ^A U_B
moves a wrench from {B} to {A} (^A F = U ^B F) and a twist from {A} to {B} (^B V = Uᵀ ^A V).

The rigid-body regressor is built here in two independent ways:

* ``body_regressor_ref``: Y[:, k] = L(e_k), where L(θ) is the Newton-Euler wrench written as
  an explicitly linear function of the 13 parameters (derivation in ``wrench_from_theta``);
* ``body_regressor_table``: an entry-by-entry table of Y, written out on its own.

Both are compared with the library and with ``rigid_body_mcg`` (M, C, G of §1.3).
"""

from __future__ import annotations

import numpy as np

I3 = np.eye(3)
I6 = np.eye(6)
Z6 = np.zeros((6, 6))


# ---------------------------------------------------------------------------------------------
# §1.2 spatial algebra
# ---------------------------------------------------------------------------------------------


def skew(r):
    """(r×) = [0 -r3 r2; r3 0 -r1; -r2 r1 0]."""
    r = np.asarray(r, dtype=float)
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def u_transform(rot, r):
    """^A U_B = [[R, 0], [(r×) R, R]] with R = ^A R_B and r = ^A r_AB."""
    rot = np.asarray(rot, dtype=float)
    u = np.zeros((6, 6))
    u[:3, :3] = rot
    u[3:, 3:] = rot
    u[3:, :3] = skew(r) @ rot
    return u


def u_inverse(rot, r):
    """^B U_A = U(Rᵀ, -Rᵀ r)."""
    rot = np.asarray(rot, dtype=float)
    return u_transform(rot.T, -rot.T @ np.asarray(r, dtype=float))


def rotation_from_quaternion(q):
    """Rotation matrix of the (not necessarily unit) quaternion q = (w, x, y, z)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_rotation(rng):
    """Uniformly distributed rotation (normalised Gaussian quaternion)."""
    return rotation_from_quaternion(rng.normal(size=4))


# ---------------------------------------------------------------------------------------------
# §1.3 rigid-body dynamics and §1.4 parameters
# ---------------------------------------------------------------------------------------------


def rigid_body_mcg(mass, com, inertia, omega, g_up):
    """M_A, C_A(ω), G_A of §1.3 (inertia about the COM, in body axes; g_up points up)."""
    m = float(mass)
    rx = skew(com)
    wx = skew(omega)
    inertia = np.asarray(inertia, dtype=float)
    mm = np.block([[m * I3, -m * rx], [m * rx, inertia - m * rx @ rx]])
    cc = np.block(
        [
            [m * wx, -m * wx @ rx],
            [m * rx @ wx, -m * rx @ wx @ rx + inertia @ wx + wx @ inertia],
        ]
    )
    g = np.asarray(g_up, dtype=float)
    gg = np.concatenate([m * g, m * np.cross(com, g)])
    return mm, cc, gg


def body_parameters(mass, com, inertia):
    """θ (13) of §1.4 with I·· the matrix elements of the central inertia tensor."""
    m = float(mass)
    rx, ry, rz = np.asarray(com, dtype=float)
    i = np.asarray(inertia, dtype=float)
    return np.array(
        [
            m,
            m * rx,
            m * ry,
            m * rz,
            m * rx * rx,
            m * ry * ry,
            m * rz * rz,
            m * rx * ry - i[0, 1],
            m * rx * rz - i[0, 2],
            m * ry * rz - i[1, 2],
            i[0, 0],
            i[1, 1],
            i[2, 2],
        ]
    )


def wrench_from_theta(theta, vr, dvr, omega, g_up):
    """M dV_r + C(ω) V_r + G written as an explicitly linear function of θ.

    Derivation (v, w: linear/angular part of V_r; a, α: of dV_r; h = m r; Q = m r rᵀ):

    * force  = m (a + ω×v + g) + α×h - ω×(h×w)                      (linear in θ1..θ4)
    * moment = h×(a + ω×v + g) + J α + I(ω×w) + ω×(I w) + (Qω)×w,
      with J = I - m (r×)² = P + tr(Q) 1 the inertia about the origin and P = I - Q.
      The last three terms are P(ω×w) + ω×(P w) + [Q(ω×w) + ω×(Q w) + (Qω)×w]; the bracket is
      tr(Q)(ω×w) for any symmetric Q (derivative of Mᵀ(Ma × Mb) = det(M)(a×b) at M = 1), so
      only tr(Q) = θ5 + θ6 + θ7 and P (P_ii = θ_{10+i} - θ_{4+i}, P_xy = -θ8, P_xz = -θ9,
      P_yz = -θ10) enter: the moment is linear in θ.
    """
    th = np.asarray(theta, dtype=float)
    vr = np.asarray(vr, dtype=float)
    dvr = np.asarray(dvr, dtype=float)
    om = np.asarray(omega, dtype=float)
    g = np.asarray(g_up, dtype=float)
    v, w = vr[:3], vr[3:]
    a, alpha = dvr[:3], dvr[3:]
    m = th[0]
    h = th[1:4]
    tr_q = th[4] + th[5] + th[6]
    p = np.array(
        [
            [th[10] - th[4], -th[7], -th[8]],
            [-th[7], th[11] - th[5], -th[9]],
            [-th[8], -th[9], th[12] - th[6]],
        ]
    )
    j = p + tr_q * I3
    lin = a + np.cross(om, v) + g
    force = m * lin + np.cross(alpha, h) - np.cross(om, np.cross(h, w))
    wxw = np.cross(om, w)
    moment = np.cross(h, lin) + j @ alpha + p @ wxw + np.cross(om, p @ w) + tr_q * wxw
    return np.concatenate([force, moment])


def body_regressor_ref(vr, dvr, omega, g_up):
    """Y (6×13) with Y[:, k] = wrench_from_theta(e_k)."""
    cols = [wrench_from_theta(e, vr, dvr, omega, g_up) for e in np.eye(13)]
    return np.column_stack(cols)


def body_regressor_table(vr, dvr, omega, g_up):
    """The non-zero entries of Y as tabulated entry by entry (1-based indices)."""
    vrx, vry, vrz, wrx, wry, wrz = np.asarray(vr, dtype=float)
    ax, ay, az, dwx, dwy, dwz = np.asarray(dvr, dtype=float)
    wx, wy, wz = np.asarray(omega, dtype=float)
    gx, gy, gz = np.asarray(g_up, dtype=float)
    y = np.zeros((6, 13))

    def put(i, k, val):
        y[i - 1, k - 1] = val

    put(1, 1, ax + gx - vry * wz + vrz * wy)
    put(1, 2, -wry * wy - wrz * wz)
    put(1, 3, -dwz + wrx * wy)
    put(1, 4, dwy + wrx * wz)
    put(2, 1, ay + gy + vrx * wz - vrz * wx)
    put(2, 2, dwz + wry * wx)
    put(2, 3, -wrx * wx - wrz * wz)
    put(2, 4, -dwx + wry * wz)
    put(3, 1, az + gz - vrx * wy + vry * wx)
    put(3, 2, -dwy + wrz * wx)
    put(3, 3, dwx + wrz * wy)
    put(3, 4, -wrx * wx - wry * wy)
    put(4, 3, y[2, 0])
    put(4, 4, -y[1, 0])
    put(4, 6, dwx + wrz * wy)
    put(4, 7, dwx - wry * wz)
    put(4, 8, -dwy + wrz * wx)
    put(4, 9, -dwz - wry * wx)
    put(4, 10, -wry * wy + wrz * wz)
    put(4, 11, dwx - wry * wz + wrz * wy)
    put(4, 12, -wry * wz)
    put(4, 13, wrz * wy)
    put(5, 2, -y[2, 0])
    put(5, 4, y[0, 0])
    put(5, 5, dwy - wrz * wx)
    put(5, 7, dwy + wrx * wz)
    put(5, 8, -dwx - wrz * wy)
    put(5, 9, wrx * wx - wrz * wz)
    put(5, 10, -dwz + wrx * wy)
    put(5, 11, wrx * wz)
    put(5, 12, dwy + wrx * wz - wrz * wx)
    put(5, 13, -wrz * wx)
    put(6, 2, y[1, 0])
    put(6, 3, -y[0, 0])
    put(6, 5, dwz + wry * wx)
    put(6, 6, dwz - wrx * wy)
    put(6, 8, -wrx * wx + wry * wy)
    put(6, 9, -dwx + wry * wz)
    put(6, 10, -dwy - wrx * wz)
    put(6, 11, -wrx * wy)
    put(6, 12, wry * wx)
    put(6, 13, dwz - wrx * wy + wry * wx)
    return y


def random_body(rng, mass_range=(0.5, 50.0), com_scale=1.0, inertia_scale=1.0):
    """A physical rigid body: mass, COM and a central inertia tensor that obeys the triangle
    inequalities (built from positive second moments about random principal axes)."""
    mass = rng.uniform(*mass_range)
    com = rng.uniform(-com_scale, com_scale, size=3)
    second = rng.uniform(0.05, 1.0, size=3) * inertia_scale * mass
    principal = np.array(
        [second[1] + second[2], second[0] + second[2], second[0] + second[1]],
    )
    q = random_rotation(rng)
    inertia = q @ np.diag(principal) @ q.T
    inertia = 0.5 * (inertia + inertia.T)
    return mass, com, inertia


# ---------------------------------------------------------------------------------------------
# §1.5 projection
# ---------------------------------------------------------------------------------------------


def projection(s, rho, lower, upper, estimate):
    """P(s, ρ, θ⁻, θ⁺, θ̂)."""
    if estimate <= lower and s <= 0.0:
        return 0.0
    if estimate >= upper and s >= 0.0:
        return 0.0
    return rho * s


# ---------------------------------------------------------------------------------------------
# §0 eqs. (2)-(12), (23)-(28): grasp algebra
# ---------------------------------------------------------------------------------------------

OMEGA_M = 0.5 * np.vstack([I6, I6])  # (8)
OMEGA_F = np.vstack([I6, -I6])  # (9)
PHI = 0.5 * np.hstack([I6, -I6])  # (11)
H = np.hstack([I6, I6])  # (4)


def u_object_to_grasps(u1, u2):
    """^O U_T = diag(^O U_T1, ^O U_T2) (3)."""
    return np.block([[np.asarray(u1, dtype=float), Z6], [Z6, np.asarray(u2, dtype=float)]])


def net_wrench(u1, u2, f1, f2):
    """^O F* = U1 F1 + U2 F2 (6)."""
    return np.asarray(u1) @ np.asarray(f1) + np.asarray(u2) @ np.asarray(f2)


def internal_wrench(u1, u2, f1, f2):
    """η = Φ ^O U_T F_T (12)."""
    ft = np.concatenate([np.asarray(f1, dtype=float), np.asarray(f2, dtype=float)])
    return PHI @ u_object_to_grasps(u1, u2) @ ft


def grasp_wrenches(u1, u2, f_net, eta):
    """F_T = ^T U_O [Ω_m Ω_f][F*; η] (7), returned as (2, 6)."""
    tuo = np.linalg.inv(u_object_to_grasps(u1, u2))
    x = np.concatenate([np.asarray(f_net, dtype=float), np.asarray(eta, dtype=float)])
    return (tuo @ np.hstack([OMEGA_M, OMEGA_F]) @ x).reshape(2, 6)


def internal_force_ab(u1, u2, f_net):
    """A_η = ^T U_O Ω_f (24), B_η = ^T U_O Ω_m F* (25)."""
    tuo = np.linalg.inv(u_object_to_grasps(u1, u2))
    return tuo @ OMEGA_F, tuo @ OMEGA_M @ np.asarray(f_net, dtype=float)


def optimal_internal_wrench(u1, u2, f_net, weight):
    """η = -(AᵀWA)⁻¹ AᵀW B (26)."""
    a, b = internal_force_ab(u1, u2, f_net)
    w = np.asarray(weight, dtype=float)
    return -np.linalg.solve(a.T @ w @ a, a.T @ w @ b)


def optimal_internal_wrench_lstsq(u1, u2, f_net, weight):
    """Brute force: minimise F_Tᵀ W F_T = |Lᵀ(Aη + B)|² (W = L Lᵀ) by least squares."""
    a, b = internal_force_ab(u1, u2, f_net)
    lw = np.linalg.cholesky(np.asarray(weight, dtype=float))
    sol, *_ = np.linalg.lstsq(lw.T @ a, -(lw.T @ b), rcond=None)
    return sol


def optimal_internal_wrench_identity_weight(u1, u2, f_net):
    """§5.2 closed form for W = I: -½ (U1ᵀU1 + U2ᵀU2)⁻¹ (U1ᵀU1 - U2ᵀU2) F*, U_i = ^{Ti}U_O."""
    t1 = np.linalg.inv(u1)
    t2 = np.linalg.inv(u2)
    s1 = t1.T @ t1
    s2 = t2.T @ t2
    return -0.5 * np.linalg.solve(s1 + s2, (s1 - s2) @ np.asarray(f_net, dtype=float))


def random_spd(rng, n=12, log_range=2.0):
    """Random symmetric positive-definite matrix with eigenvalues in e^[-r, r]."""
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    w = q @ np.diag(np.exp(rng.uniform(-log_range, log_range, size=n))) @ q.T
    return 0.5 * (w + w.T)


# ---------------------------------------------------------------------------------------------
# §2.2 actuator regressors
# ---------------------------------------------------------------------------------------------


def nu(dp, dp_tr):
    """Regularised signed square root."""
    dp = float(dp)
    if abs(dp) >= dp_tr:
        return float(np.sign(dp) * np.sqrt(abs(dp)))
    return (dp / np.sqrt(dp_tr)) * (1.25 - 0.25 * (dp / dp_tr) ** 2)


def step(x):
    """S(x) = 1 if x > 0 else 0."""
    return 1.0 if x > 0.0 else 0.0


def chamber_lengths(geometry, x):
    """h_a = V0a/A_a + x, h_b = V0b/A_b + s_p - x."""
    aa, ab, sp, v0a, v0b, *_ = geometry
    return v0a / aa + x, v0b / ab + sp - x


def cylinder_regressor(geometry, x, xdot, pa, pb, force_rate):
    """Y_d = [ḟ, ẋ/h_a, ẋ/h_b, (pa-pb)(A_a V0b + A_b V0a + A_a A_b s_p)/(V_a V_b)]."""
    aa, ab, sp, v0a, v0b, *_ = geometry
    ha, hb = chamber_lengths(geometry, x)
    leak = (
        (pa - pb) * (aa * v0b + ab * v0a + aa * ab * sp) / ((v0a + aa * x) * (v0b + ab * (sp - x)))
    )
    return np.array([force_rate, xdot / ha, xdot / hb, leak])


def valve_regressor(geometry, x, pa, pb, u):
    """Y_v = [ν(pS-pa)S(u)u/h_a, ν(pa-pR)S(-u)u/h_a, ν(pS-pb)S(-u)u/h_b, ν(pb-pR)S(u)u/h_b]."""
    *_, ps, pr, dp_tr = geometry
    ha, hb = chamber_lengths(geometry, x)
    return np.array(
        [
            nu(ps - pa, dp_tr) * step(u) * u / ha,
            nu(pa - pr, dp_tr) * step(-u) * u / ha,
            nu(ps - pb, dp_tr) * step(-u) * u / hb,
            nu(pb - pr, dp_tr) * step(u) * u / hb,
        ]
    )


def inverse_valve_map(geometry, x, pa, pb, u_fr, theta_v):
    """u with Y_v(u) θ_v = u_fr (closed form of §2.2, no denominator floor)."""
    *_, ps, pr, dp_tr = geometry
    cp1, cn1, cp2, cn2 = theta_v
    ha, hb = chamber_lengths(geometry, x)
    if u_fr >= 0.0:
        return u_fr / (cp1 * nu(ps - pa, dp_tr) / ha + cn2 * nu(pb - pr, dp_tr) / hb)
    return u_fr / (cp2 * nu(ps - pb, dp_tr) / hb + cn1 * nu(pa - pr, dp_tr) / ha)


def chamber_model(geometry, beta, c_l, theta_v, x, xdot, pa, pb, u):
    """Plant of §2.1: returns (ṗ_a, ṗ_b, Q_a, Q_b, Q_L)."""
    aa, ab, sp, v0a, v0b, ps, pr, dp_tr = geometry
    cp1, cn1, cp2, cn2 = theta_v
    q_l = c_l * (pa - pb)
    q_a = cp1 * nu(ps - pa, dp_tr) * u * step(u) + cn1 * nu(pa - pr, dp_tr) * u * step(-u)
    q_b = -cn2 * nu(pb - pr, dp_tr) * u * step(u) - cp2 * nu(ps - pb, dp_tr) * u * step(-u)
    dpa = beta * (q_a - aa * xdot - q_l) / (v0a + aa * x)
    dpb = beta * (q_b + ab * xdot + q_l) / (v0b + ab * (sp - x))
    return dpa, dpb, q_a, q_b, q_l
