"""Independent NumPy reference of one tick of the object controller of compliance motion control.

Written from the paper (eqs. (1)-(28)) and docs/theory.md (§0, §1.2-§1.5, §5) alone, not
from the Rust code. Conventions:

* twists are [v; ω] and wrenches [f; m], each at its frame's origin and in its frame's axes;
* ^A U_B = [[R, 0], [(r×) R, R]] for the pose (R, r) of {B} in {A}: ^A F = ^A U_B ^B F and
  ^B V = ^A U_Bᵀ ^A V;
* ^{Ti}F is the wrench arm i applies to the object at {Ti} in {Ti} axes, U_i := ^O U_Ti;
* θ = [m, m r_x, m r_y, m r_z, m r_x², m r_y², m r_z², m r_x r_y − I_xy, m r_x r_z − I_xz,
  m r_y r_z − I_yz, I_xx, I_yy, I_zz] with I the central inertia (matrix elements, I_xy = I[0, 1]);
* g_up is "gravity up" in body axes (the negative of the gravitational acceleration).

The object regressor Y_O is built here from the rigid-body equations (docs/theory.md §1.3) alone:
M V̇_r + C(ω) V_r + G is rewritten as an explicitly linear function L(θ) of the 13 parameters
(``wrench_from_theta``) and Y[:, k] = L(e_k). The derivation: with h = m r, the inertia about the
origin I_o = I_c − m (r×)² has the entries
    I_o[0, 0] = θ10 + θ5 + θ6,  I_o[1, 1] = θ11 + θ4 + θ6,  I_o[2, 2] = θ12 + θ4 + θ5,
    I_o[0, 1] = −θ7,            I_o[0, 2] = −θ8,            I_o[1, 2] = −θ9,
and the lower-right block of C, −m (r×)(ω×)(r×) + I_c (ω×) + (ω×) I_c, equals
I_o (ω×) + (ω×) I_o − m|r|² (ω×) with m|r|² = θ4 + θ5 + θ6 (use r×ω×r× = −(ω·r) r×,
I_c = I_o + P − tr(P) E with P = m r rᵀ, and A(ω×) + (ω×)A = ((tr A) E − A) ω)× for symmetric A).
``rigid_body_mcg`` keeps the theory page's form with (m, r, I_c) so the two can be compared.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

# The spatial algebra, the body parameters and M, C, G are the arm reference's (written from
# the same equations); what is new here is the object level.
from reference.vdc_ref import rigid_body_mcg, skew, u_inverse
from reference.vdc_ref import u_transform as u_matrix

FloatArray = npt.NDArray[np.float64]

I3: FloatArray = np.eye(3)
I6: FloatArray = np.eye(6)

KEYS: tuple[str, ...] = (
    "required_twist",
    "required_twist_rate",
    "required_flange_twists",
    "required_net_wrench",
    "required_grasp_wrenches",
    "eta",
    "eta_desired",
    "eta_filtered_next",
    "eta_desired_filtered_next",
    "estimate_next",
)


# ---------------------------------------------------------------------------------------------
# spatial algebra (docs/theory.md §1.2) and the grasp matrices (eqs. (3), (4), (8), (9), (11))
# ---------------------------------------------------------------------------------------------


def grasp_u(grasp: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """U_1 = ^O U_T1, U_2 = ^O U_T2 from the homogeneous poses (2, 4, 4) of {Ti} in {O}."""
    g = np.asarray(grasp, dtype=float)
    return u_matrix(g[0, :3, :3], g[0, :3, 3]), u_matrix(g[1, :3, :3], g[1, :3, 3])


def grasp_u_inverse(grasp: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """^{T1}U_O, ^{T2}U_O."""
    g = np.asarray(grasp, dtype=float)
    return u_inverse(g[0, :3, :3], g[0, :3, 3]), u_inverse(g[1, :3, :3], g[1, :3, 3])


def block_diag(a: FloatArray, b: FloatArray) -> FloatArray:
    out = np.zeros((a.shape[0] + b.shape[0], a.shape[1] + b.shape[1]))
    out[: a.shape[0], : a.shape[1]] = a
    out[a.shape[0] :, a.shape[1] :] = b
    return out


def h_matrix() -> FloatArray:
    """(4) H = [I6 I6]."""
    return np.hstack([I6, I6])


def omega_m() -> FloatArray:
    """(8) Ω_m = ½ [I6 I6]ᵀ."""
    return 0.5 * np.vstack([I6, I6])


def omega_f() -> FloatArray:
    """(9) Ω_f = [I6 −I6]ᵀ."""
    return np.vstack([I6, -I6])


def phi_matrix() -> FloatArray:
    """(11) Φ = ½ [I6 −I6]."""
    return 0.5 * np.hstack([I6, -I6])


# ---------------------------------------------------------------------------------------------
# rotations
# ---------------------------------------------------------------------------------------------


def quaternion_from_rotation(rot: npt.ArrayLike) -> FloatArray:
    """Unit quaternion [w, x, y, z] of a rotation matrix, with w ≥ 0 (Shepperd's method)."""
    r = np.asarray(rot, dtype=float)
    trace = np.trace(r)
    candidates = np.array([trace, r[0, 0], r[1, 1], r[2, 2]])
    k = int(np.argmax(candidates))
    if k == 0:
        w = 0.5 * np.sqrt(max(1.0 + trace, 0.0))
        q = np.array(
            [
                w,
                (r[2, 1] - r[1, 2]) / (4 * w),
                (r[0, 2] - r[2, 0]) / (4 * w),
                (r[1, 0] - r[0, 1]) / (4 * w),
            ]
        )
    elif k == 1:
        x = 0.5 * np.sqrt(max(1.0 + r[0, 0] - r[1, 1] - r[2, 2], 0.0))
        q = np.array(
            [
                (r[2, 1] - r[1, 2]) / (4 * x),
                x,
                (r[0, 1] + r[1, 0]) / (4 * x),
                (r[0, 2] + r[2, 0]) / (4 * x),
            ]
        )
    elif k == 2:
        y = 0.5 * np.sqrt(max(1.0 - r[0, 0] + r[1, 1] - r[2, 2], 0.0))
        q = np.array(
            [
                (r[0, 2] - r[2, 0]) / (4 * y),
                (r[0, 1] + r[1, 0]) / (4 * y),
                y,
                (r[1, 2] + r[2, 1]) / (4 * y),
            ]
        )
    else:
        z = 0.5 * np.sqrt(max(1.0 - r[0, 0] - r[1, 1] + r[2, 2], 0.0))
        q = np.array(
            [
                (r[1, 0] - r[0, 1]) / (4 * z),
                (r[0, 2] + r[2, 0]) / (4 * z),
                (r[1, 2] + r[2, 1]) / (4 * z),
                z,
            ]
        )
    q = q / np.linalg.norm(q)
    return -q if q[0] < 0.0 else q


def axis_angle(axis: npt.ArrayLike, angle: float) -> FloatArray:
    """Rotation by ``angle`` about ``axis`` (Rodrigues)."""
    n = np.asarray(axis, dtype=float)
    n = n / np.linalg.norm(n)
    k = skew(n)
    return I3 + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


# ---------------------------------------------------------------------------------------------
# rigid-body dynamics (docs/theory.md §1.3) and the 13-parameter regressor (docs/theory.md §1.4)
# ---------------------------------------------------------------------------------------------


def newton_euler_wrench(
    mass: float,
    com: npt.ArrayLike,
    inertia: npt.ArrayLike,
    vr: npt.ArrayLike,
    dvr: npt.ArrayLike,
    omega: npt.ArrayLike,
    g_up: npt.ArrayLike,
) -> FloatArray:
    """M V̇_r + C(ω) V_r + G (docs/theory.md §1.3-1.4, eq. (20))."""
    mm, cc, gg = rigid_body_mcg(mass, com, inertia, omega, g_up)
    return mm @ np.asarray(dvr, dtype=float) + cc @ np.asarray(vr, dtype=float) + gg


def wrench_from_theta(
    theta: npt.ArrayLike,
    vr: npt.ArrayLike,
    dvr: npt.ArrayLike,
    omega: npt.ArrayLike,
    g_up: npt.ArrayLike,
) -> FloatArray:
    """M(θ) V̇_r + C(θ, ω) V_r + G(θ): the same wrench as ``newton_euler_wrench``, written as a
    linear function of θ (derivation in the module docstring)."""
    t = np.asarray(theta, dtype=float)
    m = t[0]
    hs = skew(t[1:4])
    i_o = np.array(
        [
            [t[10] + t[5] + t[6], -t[7], -t[8]],
            [-t[7], t[11] + t[4] + t[6], -t[9]],
            [-t[8], -t[9], t[12] + t[4] + t[5]],
        ]
    )
    m_r2 = t[4] + t[5] + t[6]
    ws = skew(omega)
    g = np.asarray(g_up, dtype=float)
    mm = np.block([[m * I3, -hs], [hs, i_o]])
    cc = np.block([[m * ws, -ws @ hs], [hs @ ws, i_o @ ws + ws @ i_o - m_r2 * ws]])
    gg = np.concatenate([m * g, hs @ g])
    return mm @ np.asarray(dvr, dtype=float) + cc @ np.asarray(vr, dtype=float) + gg


def regressor(
    vr: npt.ArrayLike, dvr: npt.ArrayLike, omega: npt.ArrayLike, g_up: npt.ArrayLike
) -> FloatArray:
    """Y (6, 13) with Y θ = M V̇_r + C(ω) V_r + G (eq. (20)); column k is L(e_k)."""
    y = np.zeros((6, 13))
    for k in range(13):
        e = np.zeros(13)
        e[k] = 1.0
        y[:, k] = wrench_from_theta(e, vr, dvr, omega, g_up)
    return y


# ---------------------------------------------------------------------------------------------
# grasp algebra (eqs. (7), (12), (22), (27))
# ---------------------------------------------------------------------------------------------


def squeeze(u1: FloatArray, u2: FloatArray, f1: npt.ArrayLike, f2: npt.ArrayLike) -> FloatArray:
    """(12) η = Φ ^O U_T F_T = ½ (U_1 F_1 − U_2 F_2)."""
    f_t = np.concatenate([np.asarray(f1, dtype=float), np.asarray(f2, dtype=float)])
    return phi_matrix() @ block_diag(u1, u2) @ f_t


def split_wrench(
    u1: FloatArray, u2: FloatArray, f_net: npt.ArrayLike, eta: npt.ArrayLike
) -> FloatArray:
    """(7) / (22) F_T = ^T U_O [Ω_m Ω_f] [F*; η], as (2, 6)."""
    t_u_o = block_diag(np.linalg.inv(u1), np.linalg.inv(u2))
    stacked = np.concatenate([np.asarray(f_net, dtype=float), np.asarray(eta, dtype=float)])
    return (t_u_o @ np.hstack([omega_m(), omega_f()]) @ stacked).reshape(2, 6)


def optimal_squeeze(
    u1: FloatArray, u2: FloatArray, f_net: npt.ArrayLike, weight: npt.ArrayLike
) -> FloatArray:
    """(27)-(28) η_d = −(Aᵀ W A)^{-1} Aᵀ W B_r, A = ^T U_O Ω_f, B_r = ^T U_O Ω_m F*_r."""
    w = np.asarray(weight, dtype=float)
    t_u_o = block_diag(np.linalg.inv(u1), np.linalg.inv(u2))
    a = t_u_o @ omega_f()
    b = t_u_o @ omega_m() @ np.asarray(f_net, dtype=float)
    return -np.linalg.solve(a.T @ w @ a, a.T @ w @ b)


def projection_step(
    theta: FloatArray,
    s: FloatArray,
    rho: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    dt: float,
) -> FloatArray:
    """Notes §1.5: P = 0 at a bound when pushing outwards, else ρ s; θ̂⁺ = clip(θ̂ + dt P)."""
    outward = ((theta <= lower) & (s <= 0.0)) | ((theta >= upper) & (s >= 0.0))
    p = np.where(outward, 0.0, rho * s)
    return np.clip(theta + dt * p, lower, upper)


# ---------------------------------------------------------------------------------------------
# one tick
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TickInputs:
    """Every input of ``dualarm.vdc.object_controller_tick``, as arrays."""

    grasp: FloatArray  # (2, 4, 4) poses of {T1}, {T2} in {O}
    gains: FloatArray  # [k_x, k_ω]
    diagonals: FloatArray  # (4, 6): A_fη, C_fη, K_O, (unused)
    weight: FloatArray  # (12, 12) W_η
    adaptation: FloatArray  # (3, 13): ρ, lower, upper
    gravity: FloatArray  # world gravitational acceleration (points down)
    dt: float
    estimate: FloatArray  # θ̂_O (13)
    eta_filtered: FloatArray  # η̃ (6)
    eta_desired_filtered: FloatArray  # η̃_d (6)
    position: FloatArray  # x (3)
    rotation: FloatArray  # ^W R_O (3, 3)
    twist: FloatArray  # ^O V (6)
    wrist: FloatArray  # [F_1; F_2] (12)
    arm_feedback: FloatArray  # c̄: the arms' joint-level feedback moved to {O}, averaged (6)
    desired_position: FloatArray  # x_d
    desired_velocity: FloatArray  # ẋ_d
    desired_acceleration: FloatArray  # ẍ_d
    desired_rotation: FloatArray  # ^W R_D (3, 3)
    desired_angular_velocity: FloatArray = field(default_factory=lambda: np.zeros(3))  # ω_d
    desired_angular_acceleration: FloatArray = field(default_factory=lambda: np.zeros(3))  # ω̇_d


def required_twist(inp: TickInputs) -> FloatArray:
    """(14)-(16); μ from q(^O R_D), ^O R_D = ^W R_Oᵀ ^W R_D, scalar part ≥ 0."""
    r_ow = inp.rotation.T
    k_x, k_w = inp.gains
    mu = quaternion_from_rotation(r_ow @ inp.desired_rotation)[1:]
    v = r_ow @ inp.desired_velocity + k_x * r_ow @ (inp.desired_position - inp.position)
    return np.concatenate([v, r_ow @ inp.desired_angular_velocity + k_w * mu])


def required_twist_rate(inp: TickInputs) -> FloatArray:
    """d/dt ^O V_r on the first tick, its analytic form (the feedback part's filtered derivative
    starts at zero): [^O R_W ẍ_d − ^O ω × ^O R_W ẋ_d; ^O R_W ω̇_d − ^O ω × ^O R_W ω_d]."""
    r_ow = inp.rotation.T
    omega = inp.twist[3:]
    a = r_ow @ inp.desired_acceleration - np.cross(omega, r_ow @ inp.desired_velocity)
    alpha = r_ow @ inp.desired_angular_acceleration - np.cross(
        omega, r_ow @ inp.desired_angular_velocity
    )
    return np.concatenate([a, alpha])


def gravity_up_in_object(inp: TickInputs) -> FloatArray:
    """g_O = ^O R_W (−g_world)."""
    return inp.rotation.T @ (-inp.gravity)


def object_controller_tick(
    inp: TickInputs, required_rate: FloatArray | None = None
) -> dict[str, FloatArray]:
    """One tick of the object controller: eqs. (12), (14)-(22), (27), the filters and θ̂_O; eq.
    (20)'s d/dt ^O V_r is `required_rate` when given, else its analytic first-tick form."""
    u1, u2 = grasp_u(inp.grasp)
    a_f, c_f, k_o = inp.diagonals[0], inp.diagonals[1], inp.diagonals[2]
    rho, lower, upper = inp.adaptation

    v_r = required_twist(inp)
    dv_r = required_twist_rate(inp) if required_rate is None else required_rate

    # (17): V_Tr = ^O U_Tᵀ [Hᵀ V_r + Φᵀ A_fη (η̃_d − η̃)]
    correction = a_f * (inp.eta_desired_filtered - inp.eta_filtered)
    v_tr = block_diag(u1, u2).T @ (h_matrix().T @ v_r + phi_matrix().T @ correction)

    # (20)-(21) on the velocity the arms are asked for: ^O V_r + c̄ (its rate without c̄)
    v_arms = v_r + inp.arm_feedback
    y = regressor(v_arms, dv_r, inp.twist[3:], gravity_up_in_object(inp))
    e = v_arms - inp.twist
    f_net = y @ inp.estimate + k_o * e

    # (27)-(28) and (22)
    eta_d = optimal_squeeze(u1, u2, f_net, inp.weight)
    f_tr = split_wrench(u1, u2, f_net, eta_d)

    # (12)
    eta = squeeze(u1, u2, inp.wrist[:6], inp.wrist[6:])

    # (18)-(19), forward Euler
    eta_f_next = inp.eta_filtered + inp.dt * c_f * (eta - inp.eta_filtered)
    eta_d_f_next = inp.eta_desired_filtered + inp.dt * c_f * (eta_d - inp.eta_desired_filtered)

    # docs/theory.md §1.5 / §5.4
    s = y.T @ e
    theta_next = projection_step(inp.estimate, s, rho, lower, upper, inp.dt)

    return {
        "required_twist": v_r,
        "required_twist_rate": dv_r,
        "required_flange_twists": v_tr.reshape(2, 6),
        "required_net_wrench": f_net,
        "required_grasp_wrenches": f_tr,
        "eta": eta,
        "eta_desired": eta_d,
        "eta_filtered_next": eta_f_next,
        "eta_desired_filtered_next": eta_d_f_next,
        "estimate_next": theta_next,
    }


def tick_scales(inp: TickInputs) -> dict[str, float]:
    """A magnitude for each output: the size of the terms summed to form it, so an absolute error
    floor ``rel * scale`` judges a cancelling sum relative to its terms."""
    u1, u2 = grasp_u(inp.grasp)
    ui1, ui2 = grasp_u_inverse(inp.grasp)
    nu = max(np.abs(u1).sum(axis=1).max(), np.abs(u2).sum(axis=1).max())
    nui = max(np.abs(ui1).sum(axis=1).max(), np.abs(ui2).sum(axis=1).max())
    a_f, c_f, k_o = inp.diagonals[0], inp.diagonals[1], inp.diagonals[2]
    rho = inp.adaptation[0]
    k_x, k_w = inp.gains
    v_r = required_twist(inp)
    dv_r = required_twist_rate(inp)
    v_arms = v_r + inp.arm_feedback
    y = regressor(v_arms, dv_r, inp.twist[3:], gravity_up_in_object(inp))
    e = v_arms - inp.twist

    s_vr = float(
        np.abs(inp.desired_velocity).sum()
        + k_x * np.abs(inp.desired_position - inp.position).sum()
        + k_w
    )
    s_dvr = float(
        np.abs(inp.desired_acceleration).sum()
        + np.abs(inp.twist[3:]).sum() * np.abs(inp.desired_velocity).sum()
    )
    s_corr = float(
        np.abs(a_f).max()
        * (np.abs(inp.eta_desired_filtered).sum() + np.abs(inp.eta_filtered).sum())
    )
    s_e = float(np.abs(v_arms).sum() + np.abs(inp.twist).sum())
    s_f = float((np.abs(y) @ np.abs(inp.estimate)).sum() + np.abs(k_o).max() * s_e)
    s_eta_d = float(nu * nui * s_f)
    s_eta = float(nu * np.abs(inp.wrist).sum())
    s_s = float((np.abs(y).T @ np.abs(e)).sum())
    return {
        "required_twist": s_vr,
        "required_twist_rate": s_dvr,
        "required_flange_twists": nu * (s_vr + s_corr),
        "required_net_wrench": s_f,
        "required_grasp_wrenches": nui * (s_f + s_eta_d),
        "eta": s_eta,
        "eta_desired": s_eta_d,
        "eta_filtered_next": float(
            np.abs(inp.eta_filtered).sum()
            + inp.dt * np.abs(c_f).max() * (s_eta + np.abs(inp.eta_filtered).sum())
        ),
        "eta_desired_filtered_next": float(
            np.abs(inp.eta_desired_filtered).sum()
            + inp.dt * np.abs(c_f).max() * (s_eta_d + np.abs(inp.eta_desired_filtered).sum())
        ),
        "estimate_next": float(np.abs(inp.estimate).sum() + inp.dt * np.abs(rho).max() * s_s),
    }
