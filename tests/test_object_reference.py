"""Compare ``dualarm.vdc.object_controller_tick`` with the reference ``reference/object_ref.py``.

The reference is written from the paper's eqs. (1)-(28) and docs/theory.md §0, §1.2-§1.5, §5.
Sections:

1. Ω/Φ identities of eqs. (8), (9), (11) (reference only).
2. η of eq. (12) against the squeeze of wrists built from a known (F*, η0) by eq. (7).
3. η_d of eq. (27) against a brute-force constrained least-squares (KKT) solve.
4. Every returned key against the reference (relative 1e-9, floor scaled by the term sizes).
5. The regressor identity Y θ = M V̇_r + C(ω) V_r + G for the library and for the reference.
6. Physics sanity: static hold of a box gripped at ±a along x with W = I (docs/theory.md §5.2).

Tolerance: |got − want| ≤ REL (|want| + scale), with ``scale`` the magnitude of the terms that
were summed (``object_ref.tick_scales``), so a cancelling sum is judged against its terms.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from hypothesis import given, settings
from hypothesis import strategies as st

from dualarm import vdc
from reference import object_ref as ref
from reference import vdc_ref

REL = 1e-9
SEEDS = st.integers(min_value=0, max_value=2**32 - 1)
FAST = settings(max_examples=200, deadline=None)
GRAVITY = np.array([0.0, 0.0, -9.81])


def assert_scaled(
    got: npt.ArrayLike, want: npt.ArrayLike, scale: float, rel: float = REL, what: str = ""
) -> None:
    """|got − want| ≤ rel (scale + |want|) elementwise, all finite."""
    g = np.asarray(got, dtype=float)
    w = np.asarray(want, dtype=float)
    assert g.shape == w.shape, f"{what}: shape {g.shape} != {w.shape}"
    assert np.all(np.isfinite(g)), f"{what}: library gave {g}"
    bound = rel * (scale + np.abs(w))
    err = np.abs(g - w)
    assert np.all(err <= bound), (
        f"{what}: max error {err.max():.3e}, max bound violated at {np.argmax(err - bound)} "
        f"(bound {bound.ravel()[np.argmax(err - bound)]:.3e})\nlibrary\n{g}\nreference\n{w}"
    )


# ---------------------------------------------------------------------------------------------
# random inputs
# ---------------------------------------------------------------------------------------------


def random_grasp(rng: np.random.Generator, offset: float = 1.0) -> npt.NDArray[np.float64]:
    grasp = np.tile(np.eye(4), (2, 1, 1))
    for i in range(2):
        grasp[i, :3, :3] = vdc_ref.random_rotation(rng)
        grasp[i, :3, 3] = rng.uniform(-offset, offset, size=3)
    return grasp


def random_spd(rng: np.random.Generator, n: int) -> npt.NDArray[np.float64]:
    b = rng.normal(size=(n, n))
    return b @ b.T / n + 0.2 * np.eye(n)


def random_theta(rng: np.random.Generator) -> npt.NDArray[np.float64]:
    """θ of a random physical body, perturbed so every one of the 13 entries is independent."""
    m = rng.uniform(10.0, 1000.0)
    com = rng.uniform(-0.3, 0.3, size=3)
    principal = rng.uniform(0.1, 1.0, size=3) * m * 0.05
    principal[2] = rng.uniform(abs(principal[0] - principal[1]), principal[0] + principal[1])
    rot = vdc_ref.random_rotation(rng)
    theta = vdc_ref.body_parameters(m, com, rot @ np.diag(principal) @ rot.T)
    return theta * (1.0 + 0.2 * rng.normal(size=13))


def random_inputs(rng: np.random.Generator, identity_weight: bool = False) -> ref.TickInputs:
    rot_o = vdc_ref.random_rotation(rng)
    weight = np.eye(12) if identity_weight else random_spd(rng, 12)
    diagonals = np.vstack(
        [
            10.0 ** rng.uniform(-5.0, -2.0, size=6),  # A_fη
            rng.uniform(1.0, 100.0, size=6),  # C_fη
            rng.uniform(1.0, 300.0, size=6),  # K_O
            np.diag(weight)[:6],  # W_η's first six (not used)
        ]
    )
    theta = random_theta(rng)
    position = rng.uniform(-2.0, 2.0, size=3)
    inp = ref.TickInputs(
        grasp=random_grasp(rng, rng.uniform(0.05, 1.5)),
        gains=rng.uniform(0.1, 5.0, size=2),
        diagonals=diagonals,
        weight=weight,
        adaptation=np.vstack([10.0 ** rng.uniform(-1.0, 2.0, size=13), theta - 1.0, theta + 1.0]),
        gravity=GRAVITY if rng.uniform() < 0.5 else rng.normal(size=3) * 5.0,
        dt=float(10.0 ** rng.uniform(-4.0, -2.0)),
        estimate=theta,
        eta_filtered=rng.normal(size=6) * 100.0,
        eta_desired_filtered=rng.normal(size=6) * 100.0,
        position=position,
        rotation=rot_o,
        twist=rng.normal(size=6),
        wrist=rng.normal(size=12) * 500.0,
        arm_feedback=rng.normal(size=6) * 0.05,
        desired_position=position + rng.normal(size=3) * 0.1,
        desired_velocity=rng.normal(size=3) * 0.5,
        desired_acceleration=rng.normal(size=3),
        desired_rotation=rot_o @ ref.axis_angle(rng.normal(size=3), rng.uniform(0.0, 2.5)),
        desired_angular_velocity=rng.normal(size=3) * 0.3,
        desired_angular_acceleration=rng.normal(size=3),
    )
    # Bounds: per parameter wide, at the lower bound, at the upper bound, or so tight that
    # the step is clipped. The step size comes from the reference s = Yᵀ(V_r − V).
    u_ref = ref.object_controller_tick(inp)
    v_r, dv_r = u_ref["required_twist"], u_ref["required_twist_rate"]
    v_arms = v_r + inp.arm_feedback
    y = ref.regressor(v_arms, dv_r, inp.twist[3:], ref.gravity_up_in_object(inp))
    step = np.abs(inp.dt * inp.adaptation[0] * (y.T @ (v_arms - inp.twist)))
    wide = 0.5 * np.abs(theta) + 1.0
    lower, upper = theta - wide, theta + wide
    for k, mode in enumerate(rng.integers(0, 4, size=13)):
        if mode == 1:
            lower[k] = theta[k]
        elif mode == 2:
            upper[k] = theta[k]
        elif mode == 3:
            lower[k] = theta[k] - rng.uniform(0.0, 1.0) * step[k]
            upper[k] = theta[k] + rng.uniform(0.0, 1.0) * step[k]
    adaptation = np.vstack([inp.adaptation[0], lower, upper])
    return ref.TickInputs(**{**inp.__dict__, "adaptation": adaptation})


def call_library(
    inp: ref.TickInputs, pass_arm_feedback: bool = True, analytic_feedforward: bool = True
) -> dict[str, npt.NDArray[np.float64]]:
    measured = {
        "position": inp.position.tolist(),
        "rotation": inp.rotation.ravel().tolist(),
        "twist": inp.twist.tolist(),
        "wrist": inp.wrist.tolist(),
    }
    if pass_arm_feedback:
        measured["arm_feedback"] = inp.arm_feedback.tolist()
    out = vdc.object_controller_tick(
        inp.grasp,
        inp.gains.tolist(),
        inp.diagonals,
        inp.weight,
        inp.adaptation,
        inp.gravity.tolist(),
        inp.dt,
        inp.estimate.tolist(),
        inp.eta_filtered.tolist(),
        inp.eta_desired_filtered.tolist(),
        measured,
        {
            "position": inp.desired_position.tolist(),
            "velocity": inp.desired_velocity.tolist(),
            "acceleration": inp.desired_acceleration.tolist(),
            "rotation": inp.desired_rotation.ravel().tolist(),
            "angular_velocity": inp.desired_angular_velocity.tolist(),
            "angular_acceleration": inp.desired_angular_acceleration.tolist(),
        },
        analytic_feedforward,
    )
    return {k: np.asarray(v, dtype=float) for k, v in out.items()}


def replace(inp: ref.TickInputs, **changes: object) -> ref.TickInputs:
    return ref.TickInputs(**{**inp.__dict__, **changes})


# =============================================================================================
# 1. Ω / Φ identities (eqs. (4), (8), (9), (11); docs/theory.md §5.1)
# =============================================================================================


def test_omega_phi_identities() -> None:
    h, phi, om, of = ref.h_matrix(), ref.phi_matrix(), ref.omega_m(), ref.omega_f()
    assert h.shape == (6, 12) and phi.shape == (6, 12)
    assert om.shape == (12, 6) and of.shape == (12, 6)
    np.testing.assert_array_equal(h @ om, np.eye(6))
    np.testing.assert_array_equal(h @ of, np.zeros((6, 6)))
    np.testing.assert_array_equal(phi @ om, np.zeros((6, 6)))
    np.testing.assert_array_equal(phi @ of, np.eye(6))
    np.testing.assert_array_equal(np.vstack([h, phi]) @ np.hstack([om, of]), np.eye(12))


@FAST
@given(SEEDS)
def test_reference_u_and_quaternion(seed: int) -> None:
    """Reference self-checks: U^{-1}, the twist mapping and μ of a known rotation."""
    rng = np.random.default_rng(seed)
    rot, r = vdc_ref.random_rotation(rng), rng.uniform(-2.0, 2.0, size=3)
    u = vdc_ref.u_transform(rot, r)
    assert_scaled(u @ vdc_ref.u_inverse(rot, r), np.eye(6), 10.0, rel=1e-13, what="U U^-1")
    v_a, w_a = rng.normal(size=3), rng.normal(size=3)
    v_b = u.T @ np.concatenate([v_a, w_a])  # twist of {B} in {B} axes
    assert_scaled(rot @ v_b[:3], v_a + np.cross(w_a, r), 10.0, rel=1e-13, what="v_B")
    # wrench mapping: a force f at {B} has moment r × f about {A}
    f_b = rng.normal(size=3)
    f_a = u @ np.concatenate([f_b, np.zeros(3)])
    assert_scaled(f_a[3:], np.cross(r, rot @ f_b), 10.0, rel=1e-13, what="moment")
    axis = rng.normal(size=3)
    angle = rng.uniform(0.0, 3.0)
    q = ref.quaternion_from_rotation(ref.axis_angle(axis, angle))
    n = axis / np.linalg.norm(axis)
    assert_scaled(q, np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * n]), 1.0, rel=1e-12)


# =============================================================================================
# 2. η of eq. (12) is the squeeze of wrists built by eq. (7)
# =============================================================================================


@FAST
@given(SEEDS)
def test_eta_is_squeeze_of_known_wrenches(seed: int) -> None:
    rng = np.random.default_rng(seed)
    inp = random_inputs(rng)
    u1, u2 = ref.grasp_u(inp.grasp)
    f_net = rng.normal(size=6) * 1000.0
    eta0 = rng.normal(size=6) * 300.0
    # eq. (7): F_T = ^T U_O [Ω_m Ω_f] [F*; η0], written out by hand
    f1 = np.linalg.solve(u1, 0.5 * f_net + eta0)
    f2 = np.linalg.solve(u2, 0.5 * f_net - eta0)
    scale = float(np.abs(f_net).sum() + np.abs(eta0).sum())
    assert_scaled(u1 @ f1 + u2 @ f2, f_net, scale, what="eq. (6) net wrench")
    inp = replace(inp, wrist=np.concatenate([f1, f2]))
    got = call_library(inp)
    assert_scaled(got["eta"], eta0, scale, what="eta (eq. 12)")
    assert_scaled(ref.squeeze(u1, u2, f1, f2), eta0, scale, what="reference eta")


# =============================================================================================
# 3. η_d of eq. (27) against a brute-force constrained least-squares solve
# =============================================================================================


def kkt_min_wrenches(
    u1: npt.NDArray[np.float64], u2: npt.NDArray[np.float64], f_net: npt.ArrayLike, w: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """argmin F_Tᵀ W F_T subject to U_1 F_1 + U_2 F_2 = F*: [[2W, Aᵀ], [A, 0]] [F; λ] = [0; F*]."""
    a = np.hstack([u1, u2])
    kkt = np.block([[2.0 * np.asarray(w), a.T], [a, np.zeros((6, 6))]])
    rhs = np.concatenate([np.zeros(12), np.asarray(f_net, dtype=float)])
    return np.linalg.solve(kkt, rhs)[:12]


@FAST
@given(SEEDS, st.booleans())
def test_eta_desired_is_constrained_least_squares(seed: int, identity_weight: bool) -> None:
    rng = np.random.default_rng(seed)
    inp = random_inputs(rng, identity_weight)
    got = call_library(inp)
    u1, u2 = ref.grasp_u(inp.grasp)
    f_net = got["required_net_wrench"]
    f_t = kkt_min_wrenches(u1, u2, f_net, inp.weight)
    eta_ls = 0.5 * (u1 @ f_t[:6] - u2 @ f_t[6:])
    scale = ref.tick_scales(inp)["eta_desired"]
    assert_scaled(got["eta_desired"], eta_ls, scale, what="eta_desired vs KKT")
    # the grasp wrenches of eq. (22) are the minimiser itself and add up to F*_r
    assert_scaled(
        got["required_grasp_wrenches"].ravel(),
        f_t,
        ref.tick_scales(inp)["required_grasp_wrenches"],
        what="F_Tr vs KKT minimiser",
    )
    f1, f2 = got["required_grasp_wrenches"]
    assert_scaled(u1 @ f1 + u2 @ f2, f_net, scale, what="U1 F1 + U2 F2 = F*_r")
    # and the minimum really is a minimum: any other η gives a larger weighted norm
    cost = f_t @ inp.weight @ f_t
    for _ in range(3):
        other = ref.split_wrench(u1, u2, f_net, eta_ls + rng.normal(size=6) * 10.0).ravel()
        assert other @ inp.weight @ other > cost


# =============================================================================================
# 4. every key against the reference
# =============================================================================================


@FAST
@given(SEEDS, st.booleans())
def test_tick_matches_reference(seed: int, identity_weight: bool) -> None:
    rng = np.random.default_rng(seed)
    inp = random_inputs(rng, identity_weight)
    got = call_library(inp)
    want = ref.object_controller_tick(inp)
    scales = ref.tick_scales(inp)
    assert set(got) == set(ref.KEYS), f"keys {sorted(got)}"
    for key in ref.KEYS:
        assert_scaled(got[key], want[key], scales[key], what=key)
    # the projection: at a bound and pushing outwards, the estimate does not move at all
    v_arms = want["required_twist"] + inp.arm_feedback
    y = ref.regressor(
        v_arms, want["required_twist_rate"], inp.twist[3:], ref.gravity_up_in_object(inp)
    )
    s = y.T @ (v_arms - inp.twist)
    rho, lower, upper = inp.adaptation
    held = ((inp.estimate <= lower) & (s <= 0)) | ((inp.estimate >= upper) & (s >= 0))
    np.testing.assert_array_equal(got["estimate_next"][held], inp.estimate[held])
    assert np.all(got["estimate_next"] >= lower) and np.all(got["estimate_next"] <= upper)


@settings(max_examples=50, deadline=None)
@given(SEEDS)
def test_fourth_diagonal_row_unused(seed: int) -> None:
    rng = np.random.default_rng(seed)
    inp = random_inputs(rng)
    diagonals = inp.diagonals.copy()
    diagonals[3] = rng.uniform(0.1, 10.0, size=6)
    a, b = call_library(inp), call_library(replace(inp, diagonals=diagonals))
    for key in ref.KEYS:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_required_twist_known_value() -> None:
    """(14)-(16) by hand: {O} at the origin, {D} rotated by φ about z and shifted along x."""
    phi, kx, kw = 0.3, 0.6, 0.8
    rng = np.random.default_rng(1)
    inp = replace(
        random_inputs(rng),
        gains=np.array([kx, kw]),
        position=np.zeros(3),
        rotation=np.eye(3),
        desired_position=np.array([0.1, 0.0, 0.0]),
        desired_velocity=np.array([0.0, 0.2, 0.0]),
        desired_rotation=ref.axis_angle([0.0, 0.0, 1.0], phi),
        desired_angular_velocity=np.zeros(3),
    )
    want = np.array([kx * 0.1, 0.2, 0.0, 0.0, 0.0, kw * np.sin(phi / 2)])
    assert_scaled(call_library(inp)["required_twist"], want, 1.0, what="V_r")
    assert_scaled(ref.required_twist(inp), want, 1.0, what="reference V_r")
    # Eq. (15) turning: ^O R_W ω_d joins the angular part ({O} aligned with the world here).
    turning = replace(inp, desired_angular_velocity=np.array([0.0, 0.0, 0.5]))
    want[5] += 0.5
    assert_scaled(call_library(turning)["required_twist"], want, 1.0, what="V_r with ω_d")


# =============================================================================================
# 5. regressor identity Y θ = M V̇_r + C(ω) V_r + G
# =============================================================================================


@FAST
@given(SEEDS)
def test_regressor_identity(seed: int) -> None:
    rng = np.random.default_rng(seed)
    m = rng.uniform(0.1, 1000.0)
    com = rng.uniform(-1.0, 1.0, size=3)
    b = rng.normal(size=(3, 3))
    inertia = b @ b.T * m * 0.05
    vr, dvr = rng.normal(size=6), rng.normal(size=6)
    omega, g_up = rng.normal(size=3), rng.normal(size=3) * 10.0
    want = ref.newton_euler_wrench(m, com, inertia, vr, dvr, omega, g_up)
    mm, cc, gg = vdc_ref.rigid_body_mcg(m, com, inertia, omega, g_up)
    scale = float(
        np.abs(mm).sum() * (np.abs(dvr).sum() + np.abs(vr).sum() * (1 + np.abs(omega).sum()))
    )
    scale += float(np.abs(gg).sum())
    theta_lib = np.asarray(vdc.body_parameters(m, com.tolist(), inertia), dtype=float)
    theta_ref = vdc_ref.body_parameters(m, com, inertia)
    assert_scaled(theta_lib, theta_ref, float(np.abs(theta_ref).sum()), rel=1e-13, what="θ")
    y_lib = np.asarray(vdc.body_regressor(vr.tolist(), dvr.tolist(), omega.tolist(), g_up.tolist()))
    y_ref = ref.regressor(vr, dvr, omega, g_up)
    assert_scaled(y_lib @ theta_lib, want, scale, what="library Y θ")
    assert_scaled(y_ref @ theta_ref, want, scale, what="reference Y θ")
    y_scale = float(np.abs(y_ref).max() + 1.0)
    assert_scaled(y_lib, y_ref, y_scale, what="Y entries")
    # M symmetric, C skew-symmetric (docs/theory.md §1.3)
    assert_scaled(mm, mm.T, float(np.abs(mm).max()), rel=1e-14, what="M sym")
    assert_scaled(cc, -cc.T, float(np.abs(cc).max()), rel=1e-14, what="C skew")


@FAST
@given(SEEDS)
def test_newton_euler_check_of_mcg(seed: int) -> None:
    """With V_r = V (so ω_r = ω), M V̇ + C V + G is the Newton-Euler net wrench at {A}."""
    rng = np.random.default_rng(seed)
    m = rng.uniform(0.1, 100.0)
    r = rng.uniform(-1.0, 1.0, size=3)
    b = rng.normal(size=(3, 3))
    i_c = b @ b.T
    v, w = rng.normal(size=3), rng.normal(size=3)
    dv, dw = rng.normal(size=3), rng.normal(size=3)
    g_up = rng.normal(size=3) * 10.0
    # acceleration of the COM in body axes (body-frame derivatives of v, ω)
    a_com = dv + np.cross(w, v) + np.cross(dw, r) + np.cross(w, np.cross(w, r))
    f = m * a_com + m * g_up
    n = np.cross(r, f) + i_c @ dw + np.cross(w, i_c @ w)
    want = np.concatenate([f, n])
    got = ref.newton_euler_wrench(
        m, r, i_c, np.concatenate([v, w]), np.concatenate([dv, dw]), w, g_up
    )
    assert_scaled(got, want, float(np.abs(want).sum() + m * 10.0), rel=1e-12, what="Newton-Euler")


# =============================================================================================
# 6. physics sanity: static hold of a box gripped at ±a along x (docs/theory.md §5.2)
# =============================================================================================


def static_hold_inputs(rng: np.random.Generator, a: float, theta: np.ndarray) -> ref.TickInputs:
    """A box at rest on its desired pose, grasped at ±a along x of {O}, estimate θ̂_O = `theta`."""
    grasp = np.tile(np.eye(4), (2, 1, 1))
    grasp[0, 0, 3], grasp[1, 0, 3] = -a, a
    return replace(
        random_inputs(rng, identity_weight=True),
        grasp=grasp,
        gravity=GRAVITY,
        estimate=theta,
        adaptation=np.vstack([np.full(13, 10.0), theta - 1.0, theta + 1.0]),
        position=np.array([0.0, 1.5, 1.05]),
        rotation=np.eye(3),
        twist=np.zeros(6),
        arm_feedback=np.zeros(6),
        desired_position=np.array([0.0, 1.5, 1.05]),
        desired_velocity=np.zeros(3),
        desired_acceleration=np.zeros(3),
        desired_rotation=np.eye(3),
        desired_angular_velocity=np.zeros(3),
        desired_angular_acceleration=np.zeros(3),
    )


@FAST
@given(st.floats(0.05, 2.0), st.floats(1.0, 2000.0), SEEDS)
def test_static_hold_of_symmetric_box(a: float, mass: float, seed: int) -> None:
    rng = np.random.default_rng(seed)
    inertia = np.diag(rng.uniform(0.1, 10.0, size=3)) * mass
    theta = vdc_ref.body_parameters(mass, np.zeros(3), inertia)
    inp = static_hold_inputs(rng, a, theta)
    got = call_library(inp)
    weight = mass * 9.81
    scale = weight * (1.0 + a)
    np.testing.assert_allclose(got["required_twist"], 0.0, atol=1e-15)
    np.testing.assert_allclose(got["required_twist_rate"], 0.0, atol=1e-15)
    assert_scaled(got["required_net_wrench"], [0, 0, weight, 0, 0, 0], scale, what="F*_r")
    assert_scaled(got["eta_desired"], [0, 0, 0, 0, a * weight / 2, 0], scale, what="η_d")
    # each wrist carries half the weight as a pure force, no moment
    half = [0, 0, weight / 2, 0, 0, 0]
    assert_scaled(got["required_grasp_wrenches"], [half, half], scale, what="F_Tr")
    assert_scaled(got["estimate_next"], theta, float(np.abs(theta).sum()), what="θ̂ at rest")
    # arbitrary orientation of {O}: F*_r = m g_up in {O} axes, η_d moment = −(a/2) x̂ × F*_force
    rot = vdc_ref.random_rotation(rng)
    inp2 = replace(inp, rotation=rot, desired_rotation=rot)
    got2 = call_library(inp2)
    f_up = rot.T @ np.array([0.0, 0.0, weight])
    assert_scaled(
        got2["required_net_wrench"], np.concatenate([f_up, np.zeros(3)]), scale, what="F*_r rot"
    )
    eta_m = -0.5 * a * np.cross([1.0, 0.0, 0.0], f_up)
    assert_scaled(got2["eta_desired"], np.concatenate([np.zeros(3), eta_m]), scale, what="η_d rot")


def test_static_hold_seed_numbers() -> None:
    """Notes §5.2: a = 0.4 m and m = 402.726 kg give η_d = (0, 0, 0, 0, ≈ 790 N·m, 0)."""
    a, mass = 0.4, 402.726
    theta = vdc_ref.body_parameters(mass, np.zeros(3), np.diag([40.0, 50.0, 60.0]))
    inp = static_hold_inputs(np.random.default_rng(0), a, theta)
    eta_d = call_library(inp)["eta_desired"]
    assert abs(eta_d[4] - 790.0) < 1.0, eta_d
    assert np.all(np.abs(np.delete(eta_d, 4)) < 1e-9), eta_d


def test_arm_feedback_may_be_left_out_and_then_is_zero() -> None:
    inp = replace(random_inputs(np.random.default_rng(7), True), arm_feedback=np.zeros(6))
    without = call_library(inp, pass_arm_feedback=False)
    with_zeros = call_library(inp)
    for key, value in with_zeros.items():
        np.testing.assert_array_equal(without[key], value, err_msg=key)
    moved = call_library(replace(inp, arm_feedback=np.full(6, 0.01)))
    assert not np.array_equal(moved["required_net_wrench"], with_zeros["required_net_wrench"])


def test_the_filtered_required_rate_starts_at_zero_and_feeds_the_same_tick() -> None:
    """Eq. (20)'s default form, the filtered derivative of the whole required velocity, is zero on
    a resumed state's first tick (the filter starts at its input); every output is then the
    reference's with that zero rate, and the net wrench differs from the analytic form's."""
    for seed in range(5):
        inp = random_inputs(np.random.default_rng(seed), True)
        got = call_library(inp, analytic_feedforward=False)
        want = ref.object_controller_tick(inp, required_rate=np.zeros(6))
        scales = ref.tick_scales(inp)
        for key in ref.KEYS:
            assert_scaled(got[key], want[key], scales[key], what=key)
        analytic = call_library(inp)
        assert not np.allclose(analytic["required_net_wrench"], got["required_net_wrench"])
