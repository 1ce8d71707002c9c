"""The loaded cylinder's one-period map, differenced by the closed loop's central differences:
with the valve closed and friction and leakage off, its oil column rings at the frequency of
the locked chambers' spring on the mass."""

from __future__ import annotations

import numpy as np
import pytest

from dualarm.hydraulics import CylinderParams, linearize_cylinder

DT = 1e-3
#: Friction and leakage off; the spool's null leakage is zero by default (critically centred),
#: and a closed valve (command 0, spool at 0) then passes no flow.
LOSSLESS = {
    "leakage": 0.0,
    "coulomb_pos": 0.0,
    "coulomb_neg": 0.0,
    "viscous_pos": 0.0,
    "viscous_neg": 0.0,
    "static_pos": 0.0,
    "static_neg": 0.0,
}


def effective_bulk_modulus(p: float, params: CylinderParams) -> float:
    """β_eff(p): β above the cavitation pressure, β(ε + (1 − ε) r (2 − r)) below (r = p/p_cav)."""
    r = p / params.cavitation_pressure
    eps = params.bulk_modulus_floor
    shape = 1.0 if r >= 1.0 else eps + (1.0 - eps) * r * (2.0 - r)
    return params.bulk_modulus * shape


def expected_frequency(params: CylinderParams, mass: float, x: float, low: float) -> float:
    """ω (rad/s) of the mass on the locked chambers' spring at stroke x, at rest with no load:
    ω² = (β_a A_a²/V_a + β_b A_b²/V_b)/m, each chamber's β at its own pressure (they differ)."""
    area_a = np.pi * params.bore**2 / 4
    area_b = np.pi * (params.bore**2 - params.rod_diameter**2) / 4
    volume_a = params.dead_volume_a + area_a * x
    volume_b = params.dead_volume_b + area_b * (params.stroke - x)
    # No load and no weight: the pressure force balances, p_a A_a = p_b A_b, with chamber B
    # (the one that would work against a load) at the low-side pressure.
    p_b = low
    p_a = area_b * p_b / area_a
    stiffness = (
        effective_bulk_modulus(p_a, params) * area_a**2 / volume_a
        + effective_bulk_modulus(p_b, params) * area_b**2 / volume_b
    )
    return float(np.sqrt(stiffness / mass))


def oil_column(params: CylinderParams, mass: float, x: float) -> complex:
    """The oil column's pole s = ln(λ)/T (Im s > 0): the one lightly damped complex pair of A
    (the spool's other pair has ζ = 0.707, the remaining modes are real or integrators)."""
    m = linearize_cylinder(dt=DT, load_mass=mass, params=params, x0=x)
    assert m.A.shape == (9, 9) and m.period == DT
    s = np.log(np.linalg.eigvals(m.A).astype(complex)) / m.period
    pairs = s[s.imag > 1e-6]
    light = pairs[-pairs.real / np.abs(pairs) < 0.1]
    assert len(light) == 1, s
    return complex(light[0])


@pytest.mark.parametrize(
    ("overrides", "x"),
    [
        ({}, 0.295),
        ({}, 0.05),
        ({}, 0.55),
        # Both chambers below the cavitation pressure, at different pressures: β_a ≠ β_b.
        ({"cavitation_pressure": 80e5}, 0.2),
    ],
)
def test_oil_column_rings_at_the_locked_chambers_frequency(overrides, x):
    params = CylinderParams(**LOSSLESS, **overrides)
    mass = 150.0
    s = oil_column(params, mass, x)
    # Nothing dissipates, so the pole is on the imaginary axis (up to RK4's (ωh)⁶ loss): its
    # magnitude, the undamped natural frequency, is the whole of it.
    assert -s.real / abs(s) < 1e-4
    expected = expected_frequency(params, mass, x, 0.25 * params.supply_pressure)
    # Measured: within 3.2e-10 at all four points (184-233 rad/s), damping below 1.1e-10.
    assert abs(s) == pytest.approx(expected, rel=0.01)


def test_doubling_the_mass_lowers_the_frequency_by_root_two():
    params = CylinderParams(**LOSSLESS)
    ratio = abs(oil_column(params, 100.0, 0.3)) / abs(oil_column(params, 200.0, 0.3))
    # Measured: √2 to 9e-11.
    assert ratio == pytest.approx(np.sqrt(2.0), rel=0.01)


def test_leakage_damps_the_column():
    # Cross-piston leakage bleeds the pressure difference that carries the column's spring:
    # the map must see it (the lossless pole's damping is below 1e-4).
    s = oil_column(CylinderParams(**{**LOSSLESS, "leakage": 1e-11}), 100.0, 0.295)
    # Measured: ζ = 0.0070.
    assert -s.real / abs(s) > 1e-3


def test_the_state_and_its_steps():
    m = linearize_cylinder()
    assert m.names[:4] == ["cylinder.stroke", "cylinder.rate", "cylinder.p_a", "cylinder.p_b"]
    assert len(m.names) == 9 and m.x0.shape == (9,) and m.steps.shape == (9,)
    # A pressure is stepped by 1e-6 of its 1e7 Pa typical size, as in the closed loop.
    assert m.steps[2] == pytest.approx(10.0)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"dt": 0.0}, "dt"),
        ({"substeps": 0}, "substeps"),
        ({"load_mass": -1.0}, "load_mass"),
        ({"x0": 2.0}, "x0"),
        ({"command": float("nan")}, "command"),
        ({"relative_step": 0.0}, "relative_step"),
    ],
)
def test_bad_input_names_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        linearize_cylinder(**kwargs)
