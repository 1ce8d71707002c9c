"""Independent NumPy reference of the valve-controlled cylinder model.

Written from the equations of docs/theory.md §2.1, not from the Rust code.
Every function takes plain floats or NumPy arrays and uses only NumPy, so the reference can be
read against the equations line by line. ``cylinder_derivative_ref`` also returns, per output,
a *scale*: the sum of the absolute values of the terms that were added up, so a comparison can
allow rounding relative to the terms when a sum cancels.

Pressures are absolute (Pa); flows are positive into the chambers (m³/s).
"""

from __future__ import annotations

from typing import Any

import numpy as np

STATE_NAMES = (
    "pa",
    "pb",
    "spool_position",
    "spool_velocity",
    "spool_reference",
    "bristle_z",
    "speed_lp",
)


def areas(bore, rod_diameter):
    """Piston-side and rod-side areas A_a = pi d²/4, A_b = pi (d² - d_r²)/4."""
    bore = np.asarray(bore, dtype=float)
    rod = np.asarray(rod_diameter, dtype=float)
    return np.pi * bore**2 / 4.0, np.pi * (bore**2 - rod**2) / 4.0


def nu(dp, transition_pressure=0.5e5):
    """Regularised signed square root.

    sign(dp) sqrt(|dp|) for |dp| >= dp_tr; inside the band the odd cubic
    (dp / sqrt(dp_tr)) (5/4 - (dp/dp_tr)²/4), which matches value and slope at ±dp_tr.
    """
    dp = np.asarray(dp, dtype=float)
    tr = float(transition_pressure)
    outer = np.sign(dp) * np.sqrt(np.abs(dp))
    ratio = dp / tr
    inner = (dp / np.sqrt(tr)) * (1.25 - 0.25 * ratio**2)
    return np.where(np.abs(dp) >= tr, outer, inner)


def flow_coefficient(nominal_flow, nominal_pressure_drop):
    """c = Q_N / sqrt(dp_N)."""
    return np.asarray(nominal_flow, dtype=float) / np.sqrt(
        np.asarray(nominal_pressure_drop, dtype=float)
    )


def effective_bulk_modulus(p, beta, p_cav, eps):
    """Pressure-dependent bulk modulus, r = p / p_cav.

    r >= 1: beta; 0 <= r < 1: beta (eps + (1 - eps) r (2 - r));
    r < 0: beta eps exp(2 (1 - eps) r / eps).
    """
    r = np.asarray(p, dtype=float) / p_cav
    mid = beta * (eps + (1.0 - eps) * r * (2.0 - r))
    # exp argument is clamped only to avoid overflow warnings in the unused branch (r >= 0).
    low = beta * eps * np.exp(np.minimum(2.0 * (1.0 - eps) * r / eps, 0.0))
    return np.where(r >= 1.0, beta, np.where(r >= 0.0, mid, low))


def relief_flow(p, relief_pressure, conductance, blend):
    """Relief flow out of a chamber at p, d = p - p_relief: 0 | g d²/(2w) | g (d - w/2)."""
    d = np.asarray(p, dtype=float) - relief_pressure
    quad = conductance * d**2 / (2.0 * blend)
    lin = conductance * (d - blend / 2.0)
    return np.where(d <= 0.0, 0.0, np.where(d < blend, quad, lin))


def spool_rates(u, s, sv, r, natural_frequency_hz, damping, slew_rate, time_constant):
    """Rates (ds/dt, dsv/dt, dr/dt) of the rate-limited second-order spool."""
    u_sat = np.clip(u, -1.0, 1.0)
    dr = np.clip((u_sat - r) / time_constant, -slew_rate, slew_rate)
    w = 2.0 * np.pi * natural_frequency_hz
    ds = sv
    dsv = w**2 * (r - s) - 2.0 * damping * w * sv
    terms_dsv = w**2 * np.abs(r) + w**2 * np.abs(s) + 2.0 * damping * w * np.abs(sv)
    return ds, dsv, dr, terms_dsv


def valve_flows(s, pa, pb, prm):
    """Valve flows (Q_a, Q_b) into the chambers, with their term-magnitude scales."""
    ps, pr, tr = prm["supply_pressure"], prm["return_pressure"], prm["transition_pressure"]
    uv = np.clip(s, -1.0, 1.0)
    up = np.maximum(uv, 0.0)
    un = np.minimum(uv, 0.0)
    nu_sa = nu(ps - pa, tr)
    nu_ar = nu(pa - pr, tr)
    nu_sb = nu(ps - pb, tr)
    nu_br = nu(pb - pr, tr)
    qa_terms = (
        prm["c_p1"] * nu_sa * up,
        prm["c_n1"] * nu_ar * un,
        prm["null_leakage_p1"] * nu_sa,
        -prm["null_leakage_n1"] * nu_ar,
    )
    qb_terms = (
        -prm["c_n2"] * nu_br * up,
        -prm["c_p2"] * nu_sb * un,
        prm["null_leakage_p2"] * nu_sb,
        -prm["null_leakage_n2"] * nu_br,
    )
    qa = sum(qa_terms)
    qb = sum(qb_terms)
    return qa, qb, sum(np.abs(t) for t in qa_terms), sum(np.abs(t) for t in qb_terms)


def step(x):
    """S(x) = 1 if x > 0 else 0."""
    return np.where(np.asarray(x, dtype=float) > 0.0, 1.0, 0.0)


def friction_regressor(v, z, vt, f_p, prm):
    """Zhu–Piedboeuf friction regressor Y_f (7 entries)."""
    return _friction_regressor_and_scale(v, z, vt, f_p, 0.0, prm)[0]


def _friction_regressor_and_scale(v, z, vt, f_p, f_p_scale, prm):
    """Y_f and, per entry, the magnitude that bounds its rounding.

    Entries 0-4 carry the factor 1 - L, a cancelling difference when L is close to 1, so their
    scale uses (1 + L) in place of (1 - L). Entries 5-6 depend on f_p, itself a cancelling sum
    of magnitude ``f_p_scale``; phi_f has slope 1/(1 + delta |f|)², so the error of f_p carries
    over reduced by that slope.
    """
    zss = prm["bristle_saturation"]
    lam = 1.0 / (1.0 + (prm["switching"] * vt) ** 3)
    slide = 1.0 - lam
    g_pos = np.clip(z / zss, 0.0, 1.0)
    g_neg = np.clip(-z / zss, 0.0, 1.0)
    phi_v = prm["viscous_gain"]
    phi_f = f_p / (1.0 + prm["static_gain"] * np.abs(f_p))
    sliding_factors = np.array(
        [
            g_pos * step(z),
            -g_neg * step(-z),
            1.0,
            step(v) * phi_v * v,
            step(-v) * phi_v * v,
        ]
    )
    static_factors = np.array([step(f_p) * lam * phi_f, step(-f_p) * lam * phi_f])
    y_f = np.concatenate([slide * sliding_factors, static_factors])
    slope = 1.0 / (1.0 + prm["static_gain"] * np.abs(f_p)) ** 2
    scale = np.concatenate(
        [
            (1.0 + lam) * np.abs(sliding_factors),
            np.abs(static_factors) + lam * slope * f_p_scale,
        ]
    )
    return y_f, scale


def friction_parameters(prm):
    """theta_f in regressor order."""
    return np.array(
        [
            prm[k]
            for k in (
                "coulomb_pos",
                "coulomb_neg",
                "friction_offset",
                "viscous_pos",
                "viscous_neg",
                "static_pos",
                "static_neg",
            )
        ]
    )


def end_stop_force(x, xdot, prm):
    """Penalty force of the end stops on the piston, along +x."""
    k, c, dc = prm["end_stop_stiffness"], prm["end_stop_damping"], prm["end_stop_damping_ramp"]

    def push(depth, rate):
        return max(k * depth + c * rate * min(depth / dc, 1.0), 0.0)

    if x < 0.0:
        return push(-x, -xdot)
    if x > prm["stroke"]:
        return -push(x - prm["stroke"], xdot)
    return 0.0


def end_stop_scale(x, xdot, prm):
    """Magnitude of the terms of the end-stop force."""
    k, c, dc = prm["end_stop_stiffness"], prm["end_stop_damping"], prm["end_stop_damping_ramp"]
    depth = -x if x < 0.0 else (x - prm["stroke"] if x > prm["stroke"] else 0.0)
    return k * depth + c * abs(xdot) * min(depth / dc, 1.0)


def cylinder_derivative_ref(
    prm: dict[str, float], state, x: float, xdot: float, command: float
) -> dict[str, Any]:
    """Reference of ``dualarm.hydraulics.cylinder_derivative``.

    Returns the same keys as the library plus ``scales``: a dict of the same keys (``rates``
    and ``friction_regressor`` as arrays) giving the sum of absolute values of the summed terms.
    """
    pa, pb, s, sv, r, z, vt = (float(v) for v in state)
    a_a, a_b = (float(a) for a in areas(prm["bore"], prm["rod_diameter"]))
    beta, p_cav, eps = prm["bulk_modulus"], prm["cavitation_pressure"], prm["bulk_modulus_floor"]

    ds, dsv, dr, dsv_scale = spool_rates(
        command,
        s,
        sv,
        r,
        prm["spool_natural_frequency_hz"],
        prm["spool_damping"],
        prm["slew_rate"],
        prm["limiter_time_constant"],
    )

    qa, qb, qa_scale, qb_scale = valve_flows(s, pa, pb, prm)
    q_l = prm["leakage"] * (pa - pb)
    q_l_scale = prm["leakage"] * (abs(pa) + abs(pb))
    rel_a = float(
        relief_flow(pa, prm["relief_pressure"], prm["relief_conductance"], prm["relief_blend"])
    )
    rel_b = float(
        relief_flow(pb, prm["relief_pressure"], prm["relief_conductance"], prm["relief_blend"])
    )
    # Scale of a relief flow: the magnitudes of p, p_relief and w/2 that its formula subtracts.
    rel_scale_a = (
        0.0
        if rel_a == 0.0
        else prm["relief_conductance"] * (abs(pa) + prm["relief_pressure"] + prm["relief_blend"])
    )
    rel_scale_b = (
        0.0
        if rel_b == 0.0
        else prm["relief_conductance"] * (abs(pb) + prm["relief_pressure"] + prm["relief_blend"])
    )

    v_a = prm["dead_volume_a"] + a_a * x
    v_b = prm["dead_volume_b"] + a_b * (prm["stroke"] - x)
    be_a = float(effective_bulk_modulus(pa, beta, p_cav, eps))
    be_b = float(effective_bulk_modulus(pb, beta, p_cav, eps))

    dpa = be_a * (qa - a_a * xdot - q_l - rel_a) / v_a
    dpb = be_b * (qb + a_b * xdot + q_l - rel_b) / v_b
    # The volumes are not a cancelling sum as long as A x stays well above -V0 (the tests keep
    # the end-stop overshoot small), so the factor beta/V only adds relative rounding.
    dpa_scale = be_a * (qa_scale + a_a * abs(xdot) + q_l_scale + rel_scale_a) / v_a
    dpb_scale = be_b * (qb_scale + a_b * abs(xdot) + q_l_scale + rel_scale_b) / v_b

    f_p = a_a * pa - a_b * pb
    f_p_scale = a_a * abs(pa) + a_b * abs(pb)

    zss = prm["bristle_saturation"]
    dz = xdot - abs(xdot) * z / zss
    dz_scale = abs(xdot) + abs(xdot) * abs(z) / zss
    dvt = prm["speed_filter_rate"] * (abs(xdot) - vt)
    dvt_scale = prm["speed_filter_rate"] * (abs(xdot) + abs(vt))

    y_f, y_scale = _friction_regressor_and_scale(xdot, z, vt, f_p, f_p_scale, prm)
    theta = friction_parameters(prm)
    f_f = float(y_f @ theta)
    f_f_scale = float(y_scale @ np.abs(theta))

    f_e = end_stop_force(x, xdot, prm)
    k_h = be_a * a_a**2 / v_a + be_b * a_b**2 / v_b

    rates = np.array([dpa, dpb, ds, dsv, dr, dz, dvt])
    rates_scale = np.array(
        [
            dpa_scale,
            dpb_scale,
            abs(sv),
            dsv_scale,
            (1.0 + abs(r)) / prm["limiter_time_constant"],
            dz_scale,
            dvt_scale,
        ]
    )
    return {
        "rates": rates,
        "pressure_force": f_p,
        "friction_force": f_f,
        "end_stop_force": f_e,
        "friction_regressor": y_f,
        "flow_a": float(qa),
        "flow_b": float(qb),
        "leakage": q_l,
        "relief_a": rel_a,
        "relief_b": rel_b,
        "stiffness": k_h,
        "scales": {
            "rates": rates_scale,
            "pressure_force": f_p_scale,
            "friction_force": f_f_scale,
            "end_stop_force": end_stop_scale(x, xdot, prm),
            "friction_regressor": y_scale,
            "flow_a": float(qa_scale),
            "flow_b": float(qb_scale),
            "leakage": q_l_scale,
            "relief_a": rel_scale_a,
            "relief_b": rel_scale_b,
            "stiffness": k_h,
        },
    }
