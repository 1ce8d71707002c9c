"""Compare ``dualarm.hydraulics`` with the independent NumPy reference in ``reference/``.

The inputs are drawn by hypothesis over physically sensible parameters and over states that
reach every regime of the model: pressures below cavitation (down to slightly negative),
inside the square-root transition band around supply, return and the other chamber, around and
beyond the relief setting; strokes slightly beyond both end stops; spool, command and bristle
states beyond their saturations.

Outputs are compared with ``|a - b| <= 1e-12 max(|a|, |b|) + 1e-15 scale``, where ``scale`` is
the sum of the magnitudes of the terms that were added up (computed by the reference), so a
sum that cancels is judged relative to its terms rather than to its tiny result.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dualarm.hydraulics import CylinderParams, cylinder_derivative, flow_coefficient, nu
from reference import hydraulics_ref as ref

REL = 1e-12
ABS_OF_SCALE = 1e-15
N_EXAMPLES = 300

OUTPUT_KEYS = {
    "rates",
    "pressure_force",
    "friction_force",
    "end_stop_force",
    "friction_regressor",
    "flow_a",
    "flow_b",
    "leakage",
    "relief_a",
    "relief_b",
    "stiffness",
}


def close(a: float, b: float, scale: float) -> bool:
    return abs(a - b) <= REL * max(abs(a), abs(b)) + ABS_OF_SCALE * scale


def assert_close(name: str, got: float, want: float, scale: float) -> None:
    assert math.isfinite(got), f"{name}: library gave {got}"
    assert close(got, want, scale), (
        f"{name}: library {got!r} != reference {want!r} (diff {got - want:.3e}, scale {scale:.3e})"
    )


def make_params(prm: dict[str, float]) -> CylinderParams:
    """``CylinderParams(**prm)``, checked to hold exactly the values given."""
    p = CylinderParams(**prm)
    assert p.to_dict() == prm
    return p


# --------------------------------------------------------------------------------------------
# Strategies


def uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False, allow_subnormal=False)


def log_uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0**e)


def zero_or_log(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.one_of(st.just(0.0), log_uniform(lo, hi))


@st.composite
def params(draw: st.DrawFn) -> dict[str, float]:
    bore = draw(uniform(0.03, 0.2))
    supply = draw(uniform(50e5, 350e5))
    return {
        "bore": bore,
        "rod_diameter": bore * draw(uniform(0.2, 0.8)),
        "stroke": draw(uniform(0.1, 2.0)),
        "dead_volume_a": draw(log_uniform(1e-4, 1e-2)),
        "dead_volume_b": draw(log_uniform(1e-4, 1e-2)),
        "supply_pressure": supply,
        "return_pressure": draw(uniform(0.0, min(20e5, 0.5 * supply))),
        "bulk_modulus": draw(log_uniform(2e8, 2e9)),
        "cavitation_pressure": draw(log_uniform(1e4, 1e5)),
        "bulk_modulus_floor": draw(log_uniform(1e-3, 0.3)),
        "leakage": draw(zero_or_log(1e-14, 1e-11)),
        "relief_pressure": supply * draw(uniform(1.02, 1.3)),
        "relief_conductance": draw(log_uniform(1e-10, 1e-8)),
        "relief_blend": draw(log_uniform(1e4, 5e5)),
        "c_p1": draw(log_uniform(1e-8, 2e-6)),
        "c_n1": draw(log_uniform(1e-8, 2e-6)),
        "c_p2": draw(log_uniform(1e-8, 2e-6)),
        "c_n2": draw(log_uniform(1e-8, 2e-6)),
        "null_leakage_p1": draw(zero_or_log(1e-11, 1e-8)),
        "null_leakage_n1": draw(zero_or_log(1e-11, 1e-8)),
        "null_leakage_p2": draw(zero_or_log(1e-11, 1e-8)),
        "null_leakage_n2": draw(zero_or_log(1e-11, 1e-8)),
        "spool_natural_frequency_hz": draw(uniform(5.0, 100.0)),
        "spool_damping": draw(uniform(0.3, 1.5)),
        "slew_rate": draw(log_uniform(5.0, 1000.0)),
        "limiter_time_constant": draw(log_uniform(1e-4, 1e-2)),
        "transition_pressure": draw(log_uniform(1e3, 2e5)),
        "coulomb_pos": draw(uniform(100.0, 1e4)),
        "coulomb_neg": draw(uniform(100.0, 1e4)),
        "friction_offset": draw(uniform(-2000.0, 2000.0).filter(lambda f: abs(f) > 1.0)),
        "viscous_pos": draw(uniform(100.0, 1e4)),
        "viscous_neg": draw(uniform(100.0, 1e4)),
        "static_pos": draw(uniform(100.0, 1e4)),
        "static_neg": draw(uniform(100.0, 1e4)),
        "bristle_saturation": draw(log_uniform(1e-5, 1e-3)),
        "switching": draw(log_uniform(10.0, 1e5)),
        "viscous_gain": draw(uniform(0.5, 10.0)),
        "static_gain": draw(log_uniform(1e-4, 1.0)),
        "speed_filter_rate": draw(log_uniform(1.0, 100.0)),
        "end_stop_stiffness": draw(log_uniform(1e7, 1e9)),
        "end_stop_damping": draw(log_uniform(1e4, 1e6)),
        "end_stop_damping_ramp": draw(log_uniform(1e-4, 1e-2)),
    }


def edge(at: float) -> st.SearchStrategy[float]:
    """Values within a few percent of a branch boundary ``at`` (a ratio), either side."""
    return uniform(-0.05, 0.05).map(lambda e: at + e * max(abs(at), 1.0))


def band_offset(draw: st.DrawFn) -> float:
    """A pressure difference in units of the transition pressure: across and at the band edge."""
    return draw(st.one_of(uniform(-2.0, 2.0), edge(1.0), edge(-1.0)))


def pressure(draw: st.DrawFn, prm: dict[str, float], other: float | None = None) -> float:
    """A chamber pressure in one of the model's regimes, never below -1000 Pa.

    Far below zero the cavitation bulk modulus beta eps exp(2 (1 - eps) r / eps) underflows to
    subnormal numbers, where no relative comparison is meaningful.
    """
    return max(_pressure(draw, prm, other), -1000.0)


def _pressure(draw: st.DrawFn, prm: dict[str, float], other: float | None) -> float:
    ps, pr = prm["supply_pressure"], prm["return_pressure"]
    tr, cav = prm["transition_pressure"], prm["cavitation_pressure"]
    relief, blend = prm["relief_pressure"], prm["relief_blend"]
    regimes = [
        "generic",
        "cavitation",
        "negative",
        "supply",
        "return",
        "relief",
        "boundary",
        "cavitation_edge",
    ]
    if other is not None:
        regimes.append("other")
    regime = draw(st.sampled_from(regimes))
    if regime == "generic":
        return draw(uniform(0.0, 1.1 * relief))
    if regime == "cavitation":
        return draw(uniform(-1000.0, 1.5 * cav))
    if regime == "negative":
        return draw(uniform(-1000.0, 0.0))
    if regime == "supply":
        return ps + band_offset(draw) * tr
    if regime == "return":
        return pr + band_offset(draw) * tr
    if regime == "relief":
        return relief + draw(st.one_of(uniform(-1.0, 3.0), edge(1.0), edge(0.0))) * blend
    if regime == "other":
        assert other is not None
        return other + band_offset(draw) * tr
    if regime == "cavitation_edge":
        return cav * draw(edge(1.0))
    # Exactly on a branch boundary of nu, the bulk modulus or the relief valve.
    return draw(
        st.sampled_from(
            [
                0.0,
                cav,
                ps,
                pr,
                ps - tr,
                ps + tr,
                pr + tr,
                pr - tr,
                relief,
                relief + blend,
            ]
        )
    )


@st.composite
def cases(draw: st.DrawFn) -> tuple[dict[str, float], list[float], float, float, float]:
    prm = draw(params())
    pa = pressure(draw, prm)
    pb = pressure(draw, prm, other=pa)
    spool = draw(st.one_of(uniform(-1.5, 1.5), st.sampled_from([-1.0, 0.0, 1.0])))
    spool_velocity = draw(st.one_of(uniform(-200.0, 200.0), st.just(0.0)))
    reference_position = draw(uniform(-1.2, 1.2))
    zss = prm["bristle_saturation"]
    bristle = draw(st.one_of(uniform(-2.0, 2.0), st.sampled_from([-1.0, 0.0, 1.0]))) * zss
    speed_lp = draw(st.one_of(st.just(0.0), log_uniform(1e-7, 1.0)))
    # Penetration beyond an end stop: a few mm, and never more than a fifth of the dead volume.
    a_a, a_b = (float(a) for a in ref.areas(prm["bore"], prm["rod_diameter"]))
    over = min(5e-3, 0.2 * prm["dead_volume_a"] / a_a, 0.2 * prm["dead_volume_b"] / a_b)
    stroke = prm["stroke"]
    x = draw(
        st.one_of(
            uniform(0.0, stroke),
            uniform(-over, over),
            uniform(stroke - over, stroke + over),
            st.sampled_from([0.0, stroke]),
        )
    )
    xdot = draw(
        st.one_of(
            uniform(-1.0, 1.0),
            st.just(0.0),
            log_uniform(1e-8, 1e-3),
            log_uniform(1e-8, 1e-3).map(lambda v: -v),
        )
    )
    command = draw(uniform(-2.0, 2.0))
    state = [pa, pb, spool, spool_velocity, reference_position, bristle, speed_lp]
    return prm, state, x, xdot, command


# --------------------------------------------------------------------------------------------
# cylinder_derivative against the reference


@settings(max_examples=N_EXAMPLES, deadline=None)
@given(cases())
def test_cylinder_derivative_matches_reference(case) -> None:
    prm, state, x, xdot, command = case
    params_obj = make_params(prm)
    got = cylinder_derivative(params_obj, state, x, xdot, command)
    want = ref.cylinder_derivative_ref(prm, state, x, xdot, command)
    scales = want["scales"]

    assert set(got) == OUTPUT_KEYS

    rates = np.asarray(got["rates"], dtype=float)
    assert rates.shape == (7,)
    for i, name in enumerate(ref.STATE_NAMES):
        assert_close(f"rate of {name}", rates[i], want["rates"][i], scales["rates"][i])

    regressor = np.asarray(got["friction_regressor"], dtype=float)
    assert regressor.shape == (7,)
    for i in range(7):
        assert_close(
            f"friction_regressor[{i}]",
            regressor[i],
            want["friction_regressor"][i],
            scales["friction_regressor"][i],
        )

    for key in sorted(OUTPUT_KEYS - {"rates", "friction_regressor"}):
        assert_close(key, float(got[key]), float(want[key]), float(scales[key]))

    # The library's friction force must be its own regressor times theta_f.
    theta = ref.friction_parameters(prm)
    assert_close(
        "friction_force vs own regressor",
        float(got["friction_force"]),
        float(regressor @ theta),
        float(scales["friction_force"]),
    )


@settings(max_examples=N_EXAMPLES, deadline=None)
@given(params(), st.data())
def test_cylinder_derivative_regimes_are_reached(prm, data) -> None:
    """Targeted checks in each regime, so a missing branch is caught even if it is small."""
    p = make_params(prm)
    tr, ps, pr = prm["transition_pressure"], prm["supply_pressure"], prm["return_pressure"]
    mid = 0.5 * prm["stroke"]
    # Relief: pressures well above the relief setting give a linear relief flow.
    over = data.draw(uniform(1.0, 5.0)) * prm["relief_blend"]
    pa = prm["relief_pressure"] + over
    d = cylinder_derivative(p, [pa, pa, 0.0, 0.0, 0.0, 0.0, 0.0], mid, 0.0, 0.0)
    expected = prm["relief_conductance"] * (over - 0.5 * prm["relief_blend"])
    assert close(d["relief_a"], expected, expected)
    assert close(d["relief_b"], expected, expected)
    # Cavitation: below p_cav the stiffness falls, at slightly negative pressure to near eps beta.
    low = data.draw(uniform(-1000.0, -1.0))
    d_low = cylinder_derivative(p, [low, low, 0.0, 0.0, 0.0, 0.0, 0.0], mid, 0.0, 0.0)
    d_high = cylinder_derivative(p, [ps, ps, 0.0, 0.0, 0.0, 0.0, 0.0], mid, 0.0, 0.0)
    assert d_low["stiffness"] <= prm["bulk_modulus_floor"] * d_high["stiffness"] * (1 + 1e-12)
    # Valve: a spool at +1 opens P->A and B->T only, a spool at -1 P->B and A->T only.
    pa = data.draw(uniform(pr + 2 * tr, ps - 2 * tr))
    pb = data.draw(uniform(pr + 2 * tr, ps - 2 * tr))
    no_null = {k: 0.0 for k in prm if k.startswith("null_leakage")}
    q = make_params({**prm, **no_null})
    plus = cylinder_derivative(q, [pa, pb, 1.0, 0.0, 0.0, 0.0, 0.0], mid, 0.0, 0.0)
    minus = cylinder_derivative(q, [pa, pb, -1.0, 0.0, 0.0, 0.0, 0.0], mid, 0.0, 0.0)
    assert close(plus["flow_a"], prm["c_p1"] * math.sqrt(ps - pa), plus["flow_a"])
    assert close(plus["flow_b"], -prm["c_n2"] * math.sqrt(pb - pr), plus["flow_b"])
    assert close(minus["flow_a"], -prm["c_n1"] * math.sqrt(pa - pr), minus["flow_a"])
    assert close(minus["flow_b"], prm["c_p2"] * math.sqrt(ps - pb), minus["flow_b"])
    # Spool beyond +1 gives the same flows as +1.
    beyond = cylinder_derivative(q, [pa, pb, 1.3, 0.0, 0.0, 0.0, 0.0], mid, 0.0, 0.0)
    assert beyond["flow_a"] == plus["flow_a"] and beyond["flow_b"] == plus["flow_b"]
    # End stops push the piston back into the stroke, whichever way it moves.
    depth = data.draw(uniform(1e-5, 1e-3))
    below = cylinder_derivative(p, [ps, ps, 0, 0, 0, 0, 0], -depth, 0.0, 0.0)["end_stop_force"]
    x_above = prm["stroke"] + depth
    above = cylinder_derivative(p, [ps, ps, 0, 0, 0, 0, 0], x_above, 0.0, 0.0)["end_stop_force"]
    k = prm["end_stop_stiffness"]
    assert close(below, k * depth, k * depth)
    depth_above = x_above - prm["stroke"]
    assert close(above, -k * depth_above, k * depth_above)
    # Moving further in adds damping; moving out fast enough releases the stop (no pull).
    c = prm["end_stop_damping"]
    ramp = min(depth / prm["end_stop_damping_ramp"], 1.0)
    into = cylinder_derivative(p, [ps, ps, 0, 0, 0, 0, 0], -depth, -0.1, 0.0)["end_stop_force"]
    assert close(into, k * depth + c * 0.1 * ramp, k * depth + c * 0.1 * ramp)
    fast_out = 2.0 * k * prm["end_stop_damping_ramp"] / c + 2.0 * k * depth / c
    released = cylinder_derivative(p, [ps, ps, 0, 0, 0, 0, 0], -depth, fast_out, 0.0)[
        "end_stop_force"
    ]
    assert released == 0.0


# --------------------------------------------------------------------------------------------
# nu and flow_coefficient


@settings(max_examples=N_EXAMPLES, deadline=None)
@given(
    tr=log_uniform(1e2, 1e6),
    ratio=st.one_of(
        uniform(-3.0, 3.0),
        st.sampled_from([-1.0, 1.0, 0.0, -0.5, 0.5]),
        edge(1.0),
        edge(-1.0),
        log_uniform(1e-9, 1e3),
        log_uniform(1e-9, 1e3).map(lambda r: -r),
    ),
)
def test_nu_matches_reference(tr, ratio) -> None:
    dp = ratio * tr
    got = nu(dp, transition_pressure=tr)
    want = float(ref.nu(dp, tr))
    assert close(got, want, 0.0), (dp, tr, got, want)
    # Odd function.
    assert nu(-dp, transition_pressure=tr) == -got


@settings(max_examples=N_EXAMPLES, deadline=None)
@given(ratio=uniform(-3.0, 3.0))
def test_nu_default_transition_pressure(ratio) -> None:
    dp = ratio * 0.5e5
    assert nu(dp) == nu(dp, transition_pressure=0.5e5)
    assert close(nu(dp), float(ref.nu(dp, 0.5e5)), 0.0)


@pytest.mark.parametrize("tr", [1e3, 0.5e5, 3e5])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_nu_is_c1_at_the_transition(tr, sign) -> None:
    edge = sign * tr
    root = math.sqrt(tr)
    # Value at the edge is the square root, from both sides continuously.
    assert close(nu(edge, transition_pressure=tr), sign * root, 0.0)
    for eps in (1e-6, 1e-9):
        inside = nu(edge * (1 - eps), transition_pressure=tr)
        outside = nu(edge * (1 + eps), transition_pressure=tr)
        assert abs(inside - sign * root) <= 2 * eps * root
        assert abs(outside - sign * root) <= 2 * eps * root
    # First derivative from both sides equals 1/(2 sqrt(tr)); one-sided differences carry an
    # O(h) curvature error (|nu''| <= 1.5/tr^1.5 near the edge), well below the tolerance.
    h = 1e-5 * tr
    slope_in = nu(edge, transition_pressure=tr) - nu(edge - sign * h, transition_pressure=tr)
    slope_in *= sign / h
    slope_out = nu(edge + sign * h, transition_pressure=tr) - nu(edge, transition_pressure=tr)
    slope_out *= sign / h
    slope = 0.5 / root
    assert slope_in == pytest.approx(slope, rel=1e-4)
    assert slope_out == pytest.approx(slope, rel=1e-4)
    # The cubic's slope at the centre is 5/(4 sqrt(tr)), the band's maximum.
    centre = (nu(h, transition_pressure=tr) - nu(-h, transition_pressure=tr)) / (2 * h)
    assert centre == pytest.approx(1.25 / root, rel=1e-6)
    assert nu(0.0, transition_pressure=tr) == 0.0


def test_nu_is_monotone() -> None:
    tr = 0.5e5
    dp = np.linspace(-4 * tr, 4 * tr, 4001)
    values = np.array([nu(float(v), transition_pressure=tr) for v in dp])
    assert np.all(np.diff(values) > 0)
    np.testing.assert_allclose(values, ref.nu(dp, tr), rtol=1e-13, atol=0)


@settings(max_examples=N_EXAMPLES, deadline=None)
@given(q=log_uniform(1e-6, 1e-1), dp=log_uniform(1e4, 1e8))
def test_flow_coefficient(q, dp) -> None:
    got = flow_coefficient(q, dp)
    assert close(got, float(ref.flow_coefficient(q, dp)), 0.0)
    # Definition: the nominal flow at the nominal drop, with the valve fully open.
    assert close(got * math.sqrt(dp), q, 0.0)


# --------------------------------------------------------------------------------------------
# CylinderParams


def test_default_parameters_are_the_crane_values() -> None:
    d = CylinderParams().to_dict()
    c = (100.0 / 60000.0) / math.sqrt(70e5)
    documented = {
        "supply_pressure": 190e5,
        "return_pressure": 10e5,
        "bulk_modulus": 800e6,
        "bore": 0.08,
        "rod_diameter": 0.045,
        "stroke": 0.59,
        "c_p1": c,
        "c_n1": c,
        "c_p2": c,
        "c_n2": c,
        "spool_natural_frequency_hz": 30.0,
        "spool_damping": 0.707,
        "slew_rate": 100.0,
        "relief_pressure": 210e5,
        "cavitation_pressure": 0.5e5,
        "coulomb_pos": 4000.0,
        "coulomb_neg": 4000.0,
        "viscous_pos": 3000.0,
        "viscous_neg": 3000.0,
        "bristle_saturation": 5e-4,
        "switching": 3e4,
        "viscous_gain": 5.0,
    }
    for name, value in documented.items():
        assert d[name] == pytest.approx(value, rel=1e-14), name
    assert flow_coefficient(100.0 / 60000.0, 70e5) == pytest.approx(c, rel=1e-14)


@settings(max_examples=100, deadline=None)
@given(params())
def test_params_round_trip_and_areas(prm) -> None:
    p = make_params(prm)
    d = p.to_dict()
    assert list(d) == CylinderParams.fields()
    assert d == prm
    assert make_params(d).to_dict() == d
    a_a, a_b = ref.areas(prm["bore"], prm["rod_diameter"])
    assert close(p.area_a, float(a_a), 0.0)
    assert close(p.area_b, float(a_b), float(a_a))
    assert 0.0 < p.area_b < p.area_a


@pytest.mark.parametrize(
    "kwargs",
    [
        {"bore": 0.04, "rod_diameter": 0.02},
        {"rod_diameter": 0.1, "bore": 0.2},
        {"supply_pressure": 300e5, "relief_pressure": 330e5},
        {"return_pressure": 200e5, "supply_pressure": 250e5, "relief_pressure": 280e5},
    ],
)
def test_valid_parameters_are_accepted_in_any_order(kwargs) -> None:
    """Validation judges the final set of values, not each keyword against the defaults."""
    for order in (list(kwargs), list(reversed(kwargs))):
        p = CylinderParams(**{k: kwargs[k] for k in order})
        d = p.to_dict()
        assert all(d[k] == v for k, v in kwargs.items())


def test_fields_cover_every_documented_parameter() -> None:
    assert set(CylinderParams.fields()) == set(CylinderParams().to_dict())
    assert len(CylinderParams.fields()) == 42


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"bore": -1.0}, "bore"),
        ({"bore": 0.0}, "bore"),
        ({"bore": math.nan}, "bore"),
        ({"bore": math.inf}, "bore"),
        ({"stroke": -0.1}, "stroke"),
        ({"bulk_modulus": 0.0}, "bulk_modulus"),
        ({"bulk_modulus": math.nan}, "bulk_modulus"),
        ({"dead_volume_a": 0.0}, "dead_volume_a"),
        ({"dead_volume_b": -1e-3}, "dead_volume_b"),
        ({"rod_diameter": 0.08}, "rod_diameter"),
        ({"rod_diameter": 0.1}, "rod_diameter"),
        ({"bore": 0.04, "rod_diameter": 0.045}, "rod_diameter"),
        ({"supply_pressure": 5e5}, "supply_pressure"),
        ({"supply_pressure": 10e5}, "supply_pressure"),
        ({"return_pressure": 200e5}, "supply_pressure"),
        ({"relief_pressure": 180e5}, "relief_pressure"),
        ({"transition_pressure": 0.0}, "transition_pressure"),
        ({"spool_damping": math.nan}, "spool_damping"),
        ({"coulomb_pos": -1.0}, "coulomb_pos"),
        ({"no_such_field": 1.0}, "no_such_field"),
    ],
)
def test_invalid_parameters_raise(kwargs, field) -> None:
    with pytest.raises(ValueError) as info:
        CylinderParams(**kwargs)
    assert str(info.value).startswith(field), str(info.value)


def test_state_of_wrong_length_raises() -> None:
    with pytest.raises(ValueError):
        cylinder_derivative(CylinderParams(), [1e6] * 6, 0.1, 0.0, 0.0)
