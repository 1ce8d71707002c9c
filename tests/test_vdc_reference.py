"""Compare ``dualarm.vdc`` with the independent NumPy reference in ``reference/vdc_ref.py``.

Sections follow docs/theory.md: §1.2 U matrix, §1.3/§1.4 rigid-body regressor and parameters,
§1.5 projection, §0 eqs. (6)-(12), (23)-(28) grasp algebra, §2.2 actuator regressors and the
inverse valve map, and the argument checks.

Tolerances. Library and reference evaluate the same closed forms, so they are compared at
``1e-12`` relative to the *scale* of each output (the sum of the magnitudes of the terms that
were added up), which judges a cancelling sum relative to its terms. Checks that go through a
linear solve (numerically derived regressor, η_opt vs least squares) use ``1e-9``; the
regressor identity Y θ = M dV_r + C V_r + G uses ``1e-10`` of its term scale.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dualarm import vdc
from reference import vdc_ref as ref

REL = 1e-12
SEEDS = st.integers(min_value=0, max_value=2**32 - 1)
FAST = settings(max_examples=200, deadline=None)


def assert_scaled(got, want, scale, rel=REL, what=""):
    """|got - want| <= rel * (scale + |want|) elementwise, all finite."""
    got = np.asarray(got, dtype=float)
    want = np.asarray(want, dtype=float)
    assert got.shape == want.shape, f"{what}: shape {got.shape} != {want.shape}"
    assert np.all(np.isfinite(got)), f"{what}: library gave {got}"
    bound = rel * (np.asarray(scale, dtype=float) + np.abs(want))
    err = np.abs(got - want)
    bad = err > bound
    assert not np.any(bad), (
        f"{what}: max error {err.max():.3e} (bound {np.min(np.where(bad, bound, np.inf)):.3e})\n"
        f"library\n{got}\nreference\n{want}"
    )


def random_pose(rng, offset=1.0):
    return ref.random_rotation(rng), rng.uniform(-offset, offset, size=3)


def random_grasp(rng, offset=1.0):
    """Library ^O U_T1, ^O U_T2 for random rotations and offsets of {T1}, {T2} in {O}."""
    (r1, p1), (r2, p2) = random_pose(rng, offset), random_pose(rng, offset)
    return vdc.u_transform(r1, list(p1)), vdc.u_transform(r2, list(p2))


# =============================================================================================
# 1. U matrix (§1.2)
# =============================================================================================


@FAST
@given(SEEDS, st.floats(0.0, 10.0))
def test_u_transform_matches_reference(seed, offset):
    rng = np.random.default_rng(seed)
    rot, r = random_pose(rng, offset)
    got = vdc.u_transform(rot, list(r))
    want = ref.u_transform(rot, r)
    assert_scaled(got, want, 1.0 + np.abs(r).sum(), what="U")
    # the zero block is exactly zero and the diagonal blocks are R itself
    assert np.all(got[:3, 3:] == 0.0)
    assert_scaled(got[:3, :3], rot, 1.0, rel=1e-15, what="U11")
    assert_scaled(got[3:, 3:], rot, 1.0, rel=1e-15, what="U22")


def test_u_transform_known_value():
    """NOTES eq. (10): rotation about z by q and offset L x̂."""
    q, length = 0.7, 1.3
    c, s = np.cos(q), np.sin(q)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    got = vdc.u_transform(rot, [length, 0.0, 0.0])
    lower_left = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -length], [length * s, length * c, 0.0]])
    assert_scaled(got[3:, :3], lower_left, 1.0, rel=1e-15, what="U21")


@FAST
@given(SEEDS)
def test_u_composition(seed):
    rng = np.random.default_rng(seed)
    r_ab, p_ab = random_pose(rng, 3.0)
    r_bc, p_bc = random_pose(rng, 3.0)
    u_ab = vdc.u_transform(r_ab, list(p_ab))
    u_bc = vdc.u_transform(r_bc, list(p_bc))
    u_ac = vdc.u_transform(r_ab @ r_bc, list(p_ab + r_ab @ p_bc))
    assert_scaled(u_ab @ u_bc, u_ac, 10.0, what="U_AB U_BC")


@FAST
@given(SEEDS)
def test_u_inverse(seed):
    rng = np.random.default_rng(seed)
    rot, r = random_pose(rng, 5.0)
    u = vdc.u_transform(rot, list(r))
    u_inv = vdc.u_transform(rot.T, list(-rot.T @ r))
    assert_scaled(u @ u_inv, np.eye(6), 10.0, what="U U^-1")
    assert_scaled(u_inv, np.linalg.inv(u), 10.0, what="U(R^T, -R^T r)")
    assert_scaled(u_inv, ref.u_inverse(rot, r), 10.0, what="reference inverse")


@FAST
@given(SEEDS)
def test_u_velocity_mapping(seed):
    """^B V = ^A U_B^T ^A V: in {A} axes, v_B = v_A + ω_A × r_AB and ω_B = ω_A."""
    rng = np.random.default_rng(seed)
    rot, r = random_pose(rng, 3.0)
    v_a, w_a = rng.normal(size=3), rng.normal(size=3)
    v_b_in_b = vdc.u_transform(rot, list(r)).T @ np.concatenate([v_a, w_a])
    scale = 1.0 + np.abs(v_a).sum() + np.abs(w_a).sum() * (1.0 + np.abs(r).sum())
    assert_scaled(rot @ v_b_in_b[:3], v_a + np.cross(w_a, r), scale, what="v_B")
    assert_scaled(rot @ v_b_in_b[3:], w_a, scale, what="ω_B")


@FAST
@given(SEEDS)
def test_u_force_mapping(seed):
    """^A F = ^A U_B ^B F: f_A = R f_B, m_A = R m_B + r × (R f_B); power is invariant."""
    rng = np.random.default_rng(seed)
    rot, r = random_pose(rng, 3.0)
    f_b, m_b = rng.normal(size=3), rng.normal(size=3)
    u = vdc.u_transform(rot, list(r))
    f_a = u @ np.concatenate([f_b, m_b])
    scale = 1.0 + np.abs(f_b).sum() * (1.0 + np.abs(r).sum()) + np.abs(m_b).sum()
    assert_scaled(f_a[:3], rot @ f_b, scale, what="f_A")
    assert_scaled(f_a[3:], rot @ m_b + np.cross(r, rot @ f_b), scale, what="m_A")
    # V_A^T F_A = V_B^T F_B for a twist of the same rigid body
    v_a = rng.normal(size=6)
    v_b = u.T @ v_a
    assert abs(v_a @ f_a - v_b @ np.concatenate([f_b, m_b])) <= 1e-12 * scale * (
        1.0 + np.abs(v_a).sum()
    )


# =============================================================================================
# 2. Rigid-body regressor and parameters (§1.3, §1.4)
# =============================================================================================


def random_signals(rng, scale=2.0, gravity=None):
    vr = rng.normal(size=6) * scale
    dvr = rng.normal(size=6) * scale
    omega = rng.normal(size=3) * scale
    g = rng.normal(size=3) * 5.0 if gravity is None else np.asarray(gravity, dtype=float)
    return vr, dvr, omega, g


def signal_scale(vr, dvr, omega, g):
    """Bound on the size of a regressor entry (sums of up to 4 products of signals)."""
    s = 1.0 + max(np.abs(vr).max(), np.abs(dvr).max(), np.abs(omega).max(), np.abs(g).max())
    return 4.0 * s * s


def lib_regressor(vr, dvr, omega, g):
    return vdc.body_regressor(list(vr), list(dvr), list(omega), list(g))


@FAST
@given(SEEDS, st.booleans())
def test_regressor_identity(seed, upright):
    """Library Y θ = M dV_r + C(ω) V_r + G with M, C, G of §1.3 (C takes the measured ω)."""
    rng = np.random.default_rng(seed)
    mass, com, inertia = ref.random_body(rng, (0.1, 500.0), com_scale=1.5, inertia_scale=2.0)
    vr, dvr, omega, g = random_signals(rng, gravity=[0.0, 0.0, 9.81] if upright else None)
    theta = ref.body_parameters(mass, com, inertia)
    mm, cc, gg = ref.rigid_body_mcg(mass, com, inertia, omega, g)
    want = mm @ dvr + cc @ vr + gg
    scale = np.abs(mm) @ np.abs(dvr) + np.abs(cc) @ np.abs(vr) + np.abs(gg)
    got = lib_regressor(vr, dvr, omega, g) @ theta
    assert_scaled(got, want, scale, rel=1e-10, what="Y θ")
    # the reference's own regressor obeys the same identity
    assert_scaled(ref.body_regressor_ref(vr, dvr, omega, g) @ theta, want, scale, 1e-10, "ref")


@FAST
@given(SEEDS)
def test_regressor_matches_analytic_derivation(seed):
    rng = np.random.default_rng(seed)
    signals = random_signals(rng, scale=rng.uniform(0.01, 20.0))
    got = lib_regressor(*signals)
    want = ref.body_regressor_ref(*signals)
    assert_scaled(got, want, signal_scale(*signals), what="Y vs Newton-Euler derivation")


@FAST
@given(SEEDS)
def test_regressor_matches_the_tabulated_entries(seed):
    rng = np.random.default_rng(seed)
    signals = random_signals(rng)
    got = lib_regressor(*signals)
    want = ref.body_regressor_table(*signals)
    assert_scaled(got, want, signal_scale(*signals), what="Y vs the entry-by-entry table")


@pytest.mark.parametrize("seed", range(5))
def test_regressor_solved_from_many_bodies(seed):
    """Y recovered numerically: Y Θ = B over 26 physical bodies, solved by least squares."""
    rng = np.random.default_rng(1000 + seed)
    signals = random_signals(rng)
    thetas, rhs = [], []
    for _ in range(26):
        mass, com, inertia = ref.random_body(rng, (0.5, 5.0))
        mm, cc, gg = ref.rigid_body_mcg(mass, com, inertia, signals[2], signals[3])
        thetas.append(ref.body_parameters(mass, com, inertia))
        rhs.append(mm @ signals[1] + cc @ signals[0] + gg)
    thetas = np.array(thetas)
    assert np.linalg.cond(thetas) < 1e4
    y_num = np.linalg.lstsq(thetas, np.array(rhs), rcond=None)[0].T
    got = lib_regressor(*signals)
    assert_scaled(got, y_num, signal_scale(*signals), rel=1e-9, what="Y vs numerical solve")


def test_regressor_sparsity():
    """Rows 1-3 depend only on θ1..θ4; every structural zero of the table is exactly 0."""
    rng = np.random.default_rng(7)
    structural = np.zeros((6, 13), dtype=bool)
    for _ in range(20):
        structural |= ref.body_regressor_table(*random_signals(rng)) != 0.0
    assert structural.sum() == 42  # the entry-by-entry table lists 42 non-zero entries
    assert not structural[:3, 4:].any()
    for _ in range(20):
        got = lib_regressor(*random_signals(rng))
        assert np.all(got[:3, 4:] == 0.0)
        assert np.all(got[~structural] == 0.0), np.argwhere((got != 0.0) & ~structural)


def test_regressor_uses_measured_omega():
    """With ω = 0, dV_r = 0 and g = 0 the wrench is zero whatever V_r is (C(ω) with measured ω)."""
    rng = np.random.default_rng(3)
    for _ in range(10):
        vr = rng.normal(size=6)
        y = lib_regressor(vr, np.zeros(6), np.zeros(3), np.zeros(3))
        assert np.all(y == 0.0)
        # and with ω ≠ 0 it is not: Y depends on ω, not only on the required angular velocity
        y = lib_regressor(vr, np.zeros(6), rng.normal(size=3), np.zeros(3))
        assert np.abs(y).max() > 1e-3


@FAST
@given(SEEDS)
def test_regressor_skew_symmetric_c(seed):
    """V_r = V, dV_r = 0, g = 0 (so ω = w_r): Vᵀ Y θ = Vᵀ C V = 0."""
    rng = np.random.default_rng(seed)
    mass, com, inertia = ref.random_body(rng, (0.1, 100.0))
    v = rng.normal(size=6)
    theta = ref.body_parameters(mass, com, inertia)
    y = lib_regressor(v, np.zeros(6), v[3:], np.zeros(3))
    wrench = y @ theta
    scale = np.abs(v) @ (np.abs(y) @ np.abs(theta))
    assert abs(v @ wrench) <= 1e-12 * scale


@FAST
@given(SEEDS)
def test_regressor_is_newton_euler(seed):
    """With ω = w_r, Y θ is the Newton-Euler wrench at the body-frame origin:
    f = m (a_C + g_up), a_C = v̇ + ω×v + α×r + ω×(ω×r); m_O = I α + ω×(I ω) + r × f."""
    rng = np.random.default_rng(seed)
    mass, com, inertia = ref.random_body(rng, (0.1, 100.0))
    vr, dvr, _, g = random_signals(rng)
    w, alpha = vr[3:], dvr[3:]
    a_c = dvr[:3] + np.cross(w, vr[:3]) + np.cross(alpha, com) + np.cross(w, np.cross(w, com))
    f = mass * (a_c + g)
    m_o = inertia @ alpha + np.cross(w, inertia @ w) + np.cross(com, f)
    got = lib_regressor(vr, dvr, w, g) @ ref.body_parameters(mass, com, inertia)
    scale = mass * signal_scale(vr, dvr, w, g) * (1.0 + np.abs(com).sum()) ** 2 + np.abs(
        inertia
    ).sum() * signal_scale(vr, dvr, w, g)
    assert_scaled(got, np.concatenate([f, m_o]), scale, what="Newton-Euler")


@FAST
@given(SEEDS)
def test_body_parameters_matches_reference(seed):
    rng = np.random.default_rng(seed)
    mass, com, inertia = ref.random_body(rng, (0.01, 1000.0), com_scale=2.0)
    got = vdc.body_parameters(mass, list(com), inertia)
    want = ref.body_parameters(mass, com, inertia)
    scale = mass * (1.0 + np.abs(com).max()) ** 2 + np.abs(inertia).max()
    assert_scaled(got, want, scale, what="θ")


def test_body_parameters_known_value():
    """Distinct off-diagonals catch index swaps; I_xy is the matrix element I[0, 1]."""
    inertia = np.array([[4.0, 0.1, 0.2], [0.1, 5.0, 0.3], [0.2, 0.3, 6.0]])
    got = vdc.body_parameters(2.0, [1.0, 2.0, 3.0], inertia)
    want = [2.0, 2.0, 4.0, 6.0, 2.0, 8.0, 18.0, 3.9, 5.8, 11.7, 4.0, 5.0, 6.0]
    assert_scaled(got, want, 1.0, rel=1e-15, what="θ known")


# =============================================================================================
# 3. Projection (§1.5)
# =============================================================================================

RHO = 2.5


@pytest.mark.parametrize(
    ("s", "estimate", "expected"),
    [
        (1.5, 0.5, RHO * 1.5),  # inside, any sign
        (-1.5, 0.5, RHO * -1.5),
        (0.0, 0.5, 0.0),
        (-1.0, 0.0, 0.0),  # at lower, pushing down: frozen
        (0.0, 0.0, 0.0),
        (1.0, 0.0, RHO),  # at lower, pushing up: free
        (-1.0, -0.3, 0.0),  # below lower
        (1.0, -0.3, RHO),
        (1.0, 1.0, 0.0),  # at upper, pushing up: frozen
        (0.0, 1.0, 0.0),
        (-1.0, 1.0, -RHO),  # at upper, pushing down: free
        (1.0, 1.4, 0.0),  # above upper
        (-1.0, 1.4, -RHO),
    ],
)
def test_projection_cases(s, estimate, expected):
    got = vdc.projection(s, RHO, 0.0, 1.0, estimate)
    assert got == expected
    assert ref.projection(s, RHO, 0.0, 1.0, estimate) == expected


bounds = st.tuples(st.floats(-1e3, 1e3), st.floats(1e-6, 1e3)).map(lambda t: (t[0], t[0] + t[1]))


@FAST
@given(
    st.floats(-1e6, 1e6),
    st.floats(1e-6, 1e3),
    bounds,
    st.floats(-0.5, 1.5),
    st.sampled_from(["inside", "lower", "upper"]),
)
def test_projection_matches_reference(s, rho, lu, frac, where):
    lower, upper = lu
    estimate = {"lower": lower, "upper": upper, "inside": lower + frac * (upper - lower)}[where]
    assert vdc.projection(s, rho, lower, upper, estimate) == ref.projection(
        s, rho, lower, upper, estimate
    )


@FAST
@given(
    # Subnormal signals underflow in ρ·s and cannot satisfy a relative bound.
    st.floats(-1e6, 1e6, allow_subnormal=False),
    st.floats(1e-6, 1e3),
    bounds,
    st.floats(-0.5, 1.5),
    st.floats(0.0, 1.0),
    st.sampled_from(["inside", "lower", "upper"]),
)
def test_projection_lyapunov_property(s, rho, lu, frac, frac_true, where):
    """θ⁻ ≤ θ ≤ θ⁺ ⟹ (θ - θ̂)(s - P/ρ) ≤ 0."""
    lower, upper = lu
    estimate = {"lower": lower, "upper": upper, "inside": lower + frac * (upper - lower)}[where]
    theta = lower + frac_true * (upper - lower)
    p = vdc.projection(s, rho, lower, upper, estimate)
    lhs = (theta - estimate) * (s - p / rho)
    assert lhs <= 1e-12 * abs(theta - estimate) * abs(s)


# =============================================================================================
# 4. Grasp algebra (§0 eqs. (6)-(12), (23)-(28); §5.1, §5.2)
# =============================================================================================


def test_omega_phi_identities():
    eye = np.eye(6)
    zero = np.zeros((6, 6))
    assert np.array_equal(ref.PHI @ ref.OMEGA_F, eye)
    assert np.array_equal(ref.PHI @ ref.OMEGA_M, zero)
    assert np.array_equal(ref.H @ ref.OMEGA_M, eye)
    assert np.array_equal(ref.H @ ref.OMEGA_F, zero)
    stacked = np.vstack([ref.H, ref.PHI])
    assert np.array_equal(stacked @ np.hstack([ref.OMEGA_M, ref.OMEGA_F]), np.eye(12))


def wrench_scale(u1, u2, *vectors):
    return (1.0 + np.abs(u1).max() + np.abs(u2).max()) * sum(np.abs(v).sum() for v in vectors)


@FAST
@given(SEEDS)
def test_internal_wrench_matches_reference(seed):
    rng = np.random.default_rng(seed)
    u1, u2 = random_grasp(rng)
    f1, f2 = rng.normal(size=6) * 100.0, rng.normal(size=6) * 100.0
    got = vdc.internal_wrench(u1, u2, list(f1), list(f2))
    want = ref.internal_wrench(u1, u2, f1, f2)
    assert_scaled(got, want, wrench_scale(u1, u2, f1, f2), what="η")
    # η = ½(U1 F1 - U2 F2) written out
    assert_scaled(got, 0.5 * (u1 @ f1 - u2 @ f2), wrench_scale(u1, u2, f1, f2), what="η ½")


@pytest.mark.parametrize("seed", range(10))
def test_internal_wrench_of_a_squeeze(seed):
    """Arm 1 at -a x̂ pushes +s x̂, arm 2 at +a x̂ pushes -s x̂ (each in its own rotated grasp
    frame): η = (s, 0, 0, 0, 0, 0) and F* = 0. A torsion ±τ about x̂ gives η = (0, 0, 0, τ, 0, 0)."""
    rng = np.random.default_rng(seed)
    a, s, tau = rng.uniform(0.1, 1.0), rng.uniform(10.0, 1e3), rng.uniform(1.0, 1e2)
    r1, r2 = ref.random_rotation(rng), ref.random_rotation(rng)
    u1 = vdc.u_transform(r1, [-a, 0.0, 0.0])
    u2 = vdc.u_transform(r2, [a, 0.0, 0.0])
    x = np.array([1.0, 0.0, 0.0])
    zero = np.zeros(3)
    f1 = np.concatenate([r1.T @ (s * x), zero])
    f2 = np.concatenate([r2.T @ (-s * x), zero])
    got = vdc.internal_wrench(u1, u2, list(f1), list(f2))
    assert_scaled(got, [s, 0, 0, 0, 0, 0], 10 * s, what="squeeze η")
    assert_scaled(ref.net_wrench(u1, u2, f1, f2), np.zeros(6), 10 * s, what="squeeze F*")
    f1 = np.concatenate([zero, r1.T @ (tau * x)])
    f2 = np.concatenate([zero, r2.T @ (-tau * x)])
    got = vdc.internal_wrench(u1, u2, list(f1), list(f2))
    assert_scaled(got, [0, 0, 0, tau, 0, 0], 10 * tau, what="torsion η")


@FAST
@given(SEEDS)
def test_grasp_wrenches_matches_reference(seed):
    rng = np.random.default_rng(seed)
    u1, u2 = random_grasp(rng)
    f_net, eta = rng.normal(size=6) * 100.0, rng.normal(size=6) * 100.0
    got = vdc.grasp_wrenches(u1, u2, list(f_net), list(eta))
    want = ref.grasp_wrenches(u1, u2, f_net, eta)
    assert_scaled(got, want, 10.0 * wrench_scale(u1, u2, f_net, eta), what="F_T")


@FAST
@given(SEEDS)
def test_grasp_wrenches_round_trip(seed):
    """F_T from eq. (7) reproduces F* through eq. (6) and η through eq. (12); and the measured
    F_T of two random wrenches is recovered from its own F* and η."""
    rng = np.random.default_rng(seed)
    u1, u2 = random_grasp(rng)
    f_net, eta = rng.normal(size=6) * 100.0, rng.normal(size=6) * 100.0
    ft = vdc.grasp_wrenches(u1, u2, list(f_net), list(eta))
    scale = 10.0 * wrench_scale(u1, u2, f_net, eta)
    assert_scaled(u1 @ ft[0] + u2 @ ft[1], f_net, scale, what="eq. 6")
    assert_scaled(vdc.internal_wrench(u1, u2, list(ft[0]), list(ft[1])), eta, scale, what="η")
    f1, f2 = rng.normal(size=6) * 100.0, rng.normal(size=6) * 100.0
    f_net = ref.net_wrench(u1, u2, f1, f2)
    eta = ref.internal_wrench(u1, u2, f1, f2)
    back = vdc.grasp_wrenches(u1, u2, list(f_net), list(eta))
    assert_scaled(back, np.array([f1, f2]), 10.0 * wrench_scale(u1, u2, f1, f2), what="F_T")


def cost(u1, u2, f_net, eta, weight):
    a, b = ref.internal_force_ab(u1, u2, f_net)
    ft = a @ eta + b
    return ft @ weight @ ft


@FAST
@given(SEEDS, st.floats(0.0, 3.0))
def test_optimal_internal_wrench_is_weighted_least_squares(seed, log_range):
    rng = np.random.default_rng(seed)
    u1, u2 = random_grasp(rng)
    f_net = rng.normal(size=6) * 100.0
    weight = ref.random_spd(rng, log_range=log_range)
    got = vdc.optimal_internal_wrench(u1, u2, list(f_net), weight)
    want = ref.optimal_internal_wrench_lstsq(u1, u2, f_net, weight)
    scale = 10.0 * wrench_scale(u1, u2, f_net)
    assert_scaled(got, want, scale, rel=1e-9, what="η_opt vs lstsq")
    assert_scaled(got, ref.optimal_internal_wrench(u1, u2, f_net, weight), scale, 1e-9, "eq26")
    # first-order optimality: Aᵀ W (A η + B) = 0
    a, b = ref.internal_force_ab(u1, u2, f_net)
    grad = a.T @ weight @ (a @ got + b)
    grad_scale = np.abs(a.T) @ np.abs(weight) @ (np.abs(a) @ np.abs(got) + np.abs(b))
    assert np.all(np.abs(grad) <= 1e-10 * grad_scale)
    # and any perturbation costs more
    c0 = cost(u1, u2, f_net, got, weight)
    for _ in range(5):
        delta = rng.normal(size=6) * 1e-3 * (1.0 + np.abs(got).max())
        assert cost(u1, u2, f_net, got + delta, weight) >= c0 * (1.0 - 1e-12)


@FAST
@given(SEEDS)
def test_optimal_internal_wrench_identity_weight(seed):
    """§5.2 closed form for W = I."""
    rng = np.random.default_rng(seed)
    u1, u2 = random_grasp(rng)
    f_net = rng.normal(size=6) * 100.0
    got = vdc.optimal_internal_wrench(u1, u2, list(f_net), np.eye(12))
    want = ref.optimal_internal_wrench_identity_weight(u1, u2, f_net)
    assert_scaled(got, want, 10.0 * wrench_scale(u1, u2, f_net), rel=1e-9, what="η_opt W=I")


def test_optimal_internal_wrench_box_example():
    """Box held at ∓a x̂, static hold F* = (0, 0, m g, 0, 0, 0), W = I: η = (0,0,0,0, a m g/2, 0)."""
    a, mass, g = 0.4, 402.726, 9.81
    u1 = vdc.u_transform(np.eye(3), [-a, 0.0, 0.0])
    u2 = vdc.u_transform(np.eye(3), [a, 0.0, 0.0])
    f_net = [0.0, 0.0, mass * g, 0.0, 0.0, 0.0]
    got = vdc.optimal_internal_wrench(u1, u2, f_net, np.eye(12))
    want = np.array([0.0, 0.0, 0.0, 0.0, a * mass * g / 2.0, 0.0])
    assert_scaled(got, want, 1e-3 * mass * g, rel=1e-12, what="box η_d")
    assert abs(want[4] - 790.2) < 0.1  # the theory page's 790 N·m
    ft = vdc.grasp_wrenches(u1, u2, f_net, list(got))
    assert_scaled(ft, [[0, 0, mass * g / 2, 0, 0, 0]] * 2, mass * g, what="pure forces")


@pytest.mark.parametrize("seed", range(10))
def test_optimal_internal_wrench_zero_for_grasps_at_origin(seed):
    rng = np.random.default_rng(seed)
    u1 = vdc.u_transform(ref.random_rotation(rng), [0.0, 0.0, 0.0])
    u2 = vdc.u_transform(ref.random_rotation(rng), [0.0, 0.0, 0.0])
    f_net = rng.normal(size=6) * 100.0
    got = vdc.optimal_internal_wrench(u1, u2, list(f_net), np.eye(12))
    assert np.all(np.abs(got) <= 1e-12 * np.abs(f_net).sum())


def _indefinite():
    return np.diag([1.0] * 11 + [-0.1])


def _singular():
    return np.diag([1.0] * 11 + [0.0])


def _asymmetric():
    return np.triu(np.ones((12, 12))) + 3.0 * np.eye(12)


@pytest.mark.parametrize(
    "make_weight",
    [lambda: -np.eye(12), lambda: np.zeros((12, 12)), _indefinite, _singular, _asymmetric],
    ids=["negative", "zero", "indefinite", "singular", "asymmetric"],
)
def test_optimal_internal_wrench_rejects_non_spd_weight(make_weight):
    u1, u2 = random_grasp(np.random.default_rng(0))
    with pytest.raises(ValueError, match="^weight"):
        vdc.optimal_internal_wrench(u1, u2, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], make_weight())


# =============================================================================================
# 5. Actuator regressors and inverse valve map (§2.1, §2.2)
# =============================================================================================


@st.composite
def geometries(draw):
    aa = draw(st.floats(5e-4, 2e-2))
    ab = aa * draw(st.floats(0.3, 1.0))
    sp = draw(st.floats(0.1, 2.0))
    v0a = draw(st.floats(1e-4, 1e-2))
    v0b = draw(st.floats(1e-4, 1e-2))
    pr = draw(st.floats(0.0, 20e5))
    ps = pr + draw(st.floats(50e5, 330e5))
    dp_tr = draw(st.floats(1e3, 2e5))
    return (aa, ab, sp, v0a, v0b, ps, pr, dp_tr)


@st.composite
def cylinder_states(draw, margin=0.0):
    """(geometry, x, pa, pb): pressures anywhere in [pR + margin, pS - margin]."""
    geo = draw(geometries())
    ps, pr = geo[5], geo[6]
    x = geo[2] * draw(st.floats(0.0, 1.0))
    lo, hi = pr + margin, ps - margin
    corners = st.sampled_from([pr, ps, pr + 0.5 * geo[7], ps - 0.5 * geo[7]])
    pressure = st.floats(0.0, 1.0).map(lambda f: lo + f * (hi - lo))
    if margin == 0.0:
        pressure = st.one_of(pressure, corners)
    return geo, x, draw(pressure), draw(pressure)


commands = st.one_of(
    st.floats(-1.0, 1.0, allow_subnormal=False), st.sampled_from([0.0, -0.0, 1.0, -1.0, 1e-9])
)
valve_coefficients = st.lists(st.floats(1e-8, 1e-6), min_size=4, max_size=4)


@FAST
@given(cylinder_states(), st.floats(-1.0, 1.0), st.floats(-1e9, 1e9))
def test_cylinder_regressor_matches_reference(state, xdot, force_rate):
    geo, x, pa, pb = state
    got = vdc.cylinder_regressor(geo, x, xdot, pa, pb, force_rate)
    want = ref.cylinder_regressor(geo, x, xdot, pa, pb, force_rate)
    assert_scaled(got, want, np.zeros(4), what="Y_d")


@FAST
@given(cylinder_states(), commands)
def test_valve_regressor_matches_reference(state, u):
    geo, x, pa, pb = state
    got = vdc.valve_regressor(geo, x, pa, pb, u)
    want = ref.valve_regressor(geo, x, pa, pb, u)
    assert_scaled(got, want, np.zeros(4), what="Y_v")
    # the switches select exactly one edge per chamber
    if u > 0.0:
        assert got[1] == 0.0 and got[2] == 0.0
    elif u < 0.0:
        assert got[0] == 0.0 and got[3] == 0.0
    else:
        assert np.all(got == 0.0)


@FAST
@given(
    cylinder_states(),
    st.floats(-0.5, 0.5),
    commands,
    valve_coefficients,
    st.floats(2e8, 2e9),
    st.floats(0.0, 1e-11),
)
def test_actuator_model_identity(state, xdot, u, theta_v, beta, c_l):
    """Y_d(ḟ_p) θ_d = Y_v(u) θ_v with ḟ_p = A_a ṗ_a - A_b ṗ_b of the §2.1 chamber model."""
    geo, x, pa, pb = state
    aa, ab = geo[0], geo[1]
    dpa, dpb, q_a, q_b, q_l = ref.chamber_model(geo, beta, c_l, theta_v, x, xdot, pa, pb, u)
    f_rate = aa * dpa - ab * dpb
    theta_d = np.array([1.0 / beta, aa, ab, c_l])
    ha, hb = ref.chamber_lengths(geo, x)
    # scale: magnitudes of every flow-like term that cancels in the identity
    scale_a = (abs(q_a) + aa * abs(xdot) + abs(q_l)) / ha
    scale = scale_a + (abs(q_b) + ab * abs(xdot) + abs(q_l)) / hb
    for regress_d, regress_v, who in [
        (vdc.cylinder_regressor, vdc.valve_regressor, "library"),
        (ref.cylinder_regressor, ref.valve_regressor, "reference"),
    ]:
        lhs = regress_d(geo, x, xdot, pa, pb, f_rate) @ theta_d
        rhs = regress_v(geo, x, pa, pb, u) @ np.asarray(theta_v)
        assert abs(lhs - rhs) <= 1e-12 * scale, f"{who}: {lhs!r} != {rhs!r} (scale {scale:.3e})"


@FAST
@given(
    cylinder_states(margin=1e5),
    st.one_of(st.floats(-5e-3, 5e-3, allow_subnormal=False), st.sampled_from([0.0, 1e-12, -1e-12])),
    valve_coefficients,
)
def test_inverse_valve_map(state, u_fr, theta_v):
    geo, x, pa, pb = state
    u = vdc.inverse_valve_map(geo, x, pa, pb, u_fr, theta_v)
    want = ref.inverse_valve_map(geo, x, pa, pb, u_fr, theta_v)
    assert_scaled(u, want, 0.0, what="inverse map vs closed form")
    assert np.sign(u) == np.sign(u_fr)
    # Y_v(u) θ_v = u_fr, through the library's own regressor and through the reference's
    got = vdc.valve_regressor(geo, x, pa, pb, u) @ np.asarray(theta_v)
    assert_scaled(got, u_fr, 0.0, what="Y_v(u) θ_v (library)")
    got = ref.valve_regressor(geo, x, pa, pb, u) @ np.asarray(theta_v)
    assert_scaled(got, u_fr, 0.0, what="Y_v(u) θ_v (reference)")


@FAST
@given(cylinder_states(margin=1e5), commands, valve_coefficients)
def test_inverse_valve_map_inverts_the_regressor(state, u, theta_v):
    geo, x, pa, pb = state
    u_fr = float(vdc.valve_regressor(geo, x, pa, pb, u) @ np.asarray(theta_v))
    back = vdc.inverse_valve_map(geo, x, pa, pb, u_fr, theta_v)
    assert_scaled(back, u, 0.0, rel=1e-12, what="u round trip")


# =============================================================================================
# 6. Argument checks
# =============================================================================================

GEO = (5e-3, 3.4e-3, 0.59, 3e-3, 3e-3, 190e5, 10e5, 0.5e5)
E3, E6 = np.eye(3), np.eye(6)
Z3, Z6 = [0.0] * 3, [0.0] * 6


@pytest.mark.parametrize(
    ("func", "args", "name"),
    [
        (vdc.u_transform, (np.eye(3)[:2], Z3), "rotation"),
        (vdc.u_transform, (np.eye(4), Z3), "rotation"),
        (vdc.u_transform, (np.eye(3).ravel(), Z3), "rotation"),
        (vdc.u_transform, (E3, [0.0, 0.0]), "translation"),
        (vdc.body_regressor, ([0.0] * 5, Z6, Z3, Z3), "vr"),
        (vdc.body_regressor, (Z6, [0.0] * 7, Z3, Z3), "dvr"),
        (vdc.body_regressor, (Z6, Z6, [0.0] * 2, Z3), "omega"),
        (vdc.body_regressor, (Z6, Z6, Z3, [0.0] * 4), "g_up"),
        (vdc.body_parameters, (1.0, [0.0] * 2, E3), "com"),
        (vdc.body_parameters, (1.0, Z3, np.eye(2)), "inertia"),
        (vdc.internal_wrench, (np.eye(5), E6, Z6, Z6), "u1"),
        (vdc.internal_wrench, (E6, np.ones((6, 5)), Z6, Z6), "u2"),
        (vdc.internal_wrench, (E6, E6, [0.0] * 5, Z6), "f1"),
        (vdc.internal_wrench, (E6, E6, Z6, [0.0] * 7), "f2"),
        (vdc.grasp_wrenches, (np.eye(7), E6, Z6, Z6), "u1"),
        (vdc.grasp_wrenches, (E6, E6, [0.0] * 5, Z6), "f_net"),
        (vdc.grasp_wrenches, (E6, E6, Z6, [0.0] * 5), "eta"),
        (vdc.optimal_internal_wrench, (E6, np.eye(5), Z6, np.eye(12)), "u2"),
        (vdc.optimal_internal_wrench, (E6, E6, [0.0] * 3, np.eye(12)), "f_net"),
        (vdc.optimal_internal_wrench, (E6, E6, Z6, np.eye(11)), "weight"),
        (vdc.inverse_valve_map, (GEO, 0.2, 50e5, 40e5, 1e-4, [1e-7] * 3), "valve"),
        (vdc.valve_regressor, (GEO[:7], 0.2, 50e5, 40e5, 0.3), "geometry"),
        (vdc.cylinder_regressor, (GEO + (1.0,), 0.2, 0.1, 50e5, 40e5, 1.0), "geometry"),
    ],
)
def test_bad_shapes_raise(func, args, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        func(*args)
