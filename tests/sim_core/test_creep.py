"""Creep laws: Kalker's table, the linear limit and the saturation of every law, FASTSIM against
Kalker's 1982 test values and CONTACT, Polach's pure spin, and error paths."""

import math

import pytest

from sim_core.contact.creep import (
    CREEP_LAWS,
    ContactPatch,
    creep_force,
    fastsim,
    fastsim_normalised,
    kalker_coefficients,
    kalker_linear,
)
from sim_core.errors import ContactError

PATCH = ContactPatch(a_m=6e-3, b_m=4e-3, normal_force_n=66.6e3, friction_coefficient=0.3)


def test_kalker_table_values_and_interpolation() -> None:
    assert kalker_coefficients(1.0, 0.25) == pytest.approx((4.12, 3.67, 1.47), abs=1e-12)
    assert kalker_coefficients(0.5, 0.0) == pytest.approx((2.88, 2.88, 0.827), abs=1e-12)
    assert kalker_coefficients(2.0, 0.5) == pytest.approx((6.11, 5.56, 2.96), abs=1e-12)
    c11 = kalker_coefficients(0.45, 0.25)[0]
    assert c11 == pytest.approx(0.5 * (3.53 + 3.62), abs=1e-12)  # linear in a/b
    mid = kalker_coefficients(1.0, 0.125)[0]  # parabola through 1/C at ν = 0, .25, .5
    inverse = (3 / 8) / 3.40 + (6 / 8) / 4.12 - (1 / 8) / 5.20
    assert mid == pytest.approx(1.0 / inverse, rel=1e-12)


@pytest.mark.parametrize('law', sorted(CREEP_LAWS))
@pytest.mark.parametrize('creepage', [(1e-6, 0.0, 0.0), (0.0, -1e-6, 0.0), (0.0, 0.0, 2e-4)])
def test_every_law_reduces_to_kalker_linear_at_small_creepage(
    law: str, creepage: tuple[float, float, float]
) -> None:
    fx, fy = creep_force(law, PATCH, *creepage)
    lx, ly = kalker_linear(PATCH, *creepage)
    assert fx == pytest.approx(lx, rel=1e-3, abs=1e-9)
    assert fy == pytest.approx(ly, rel=1e-3, abs=1e-9)


@pytest.mark.parametrize('law', sorted(set(CREEP_LAWS) - {'kalker'}))
@pytest.mark.parametrize('creepage', [(0.05, 0.0, 0.0), (0.0, 0.05, 0.0), (0.1, -0.1, 1.0)])
def test_every_nonlinear_law_saturates_at_mu_n(
    law: str, creepage: tuple[float, float, float]
) -> None:
    fx, fy = creep_force(law, PATCH, *creepage)
    limit = PATCH.friction_coefficient * PATCH.normal_force_n
    assert math.hypot(fx, fy) == pytest.approx(limit, rel=2e-3)
    assert fx * creepage[0] <= 0.0  # the force opposes the creepage: non-positive power
    assert fy * creepage[1] <= 0.0


def test_saturation_is_monotone_and_below_the_linear_law() -> None:
    for law in ('shen_hedrick_elkins', 'polach', 'fastsim'):
        previous = 0.0
        for xi in (1e-4, 5e-4, 1e-3, 2e-3, 5e-3):
            force = -creep_force(law, PATCH, xi, 0.0, 0.0)[0]
            assert previous < force <= -kalker_linear(PATCH, xi, 0.0, 0.0)[0] * (1 + 1e-3)
            previous = force


# Kalker, VSD 11 (1982) 1-13, test table of routine SIM (REFERENCE.md §5): normalised
# (ux, uy, fx, fy), MX = MY = 5, Kalker's strip tolerance TOL -> (Tx, Ty) as printed (the table
# gives -Tx: our traction opposes the slip). TOL = 3 means no strip halving; TOL only matters
# when the spin dominates (|ux| < |fx|, |uy| <= |fy|). The table is also quoted, with TOL, by a
# public C++ transcription of SIM (github criogenox/C_Cpp-version_FastSim_Algo_Railway,
# test/test.cpp, 1.5e-3 tolerance).
KALKER_1982_TABLE = [
    ((0.0, -2.0, 2.0, 4.0), 3.0, (0.0, 0.1843)),
    ((0.0, -2.0, 2.0, 4.0), 0.09, (0.0, 0.1850)),
    ((1.0, -2.0, 2.0, 4.0), 0.09, (0.5720, 0.1838)),
    ((1.0, -2.0, 2.0, 4.0), 3.0, (0.5684, 0.1857)),
    ((1.0, -2.0, 2.0, 1.0), 0.09, (0.4530, 0.8299)),
]


@pytest.mark.parametrize(('inputs', 'tol', 'expected'), KALKER_1982_TABLE)
def test_fastsim_reproduces_kalker_1982_test_values(
    inputs: tuple[float, float, float, float], tol: float, expected: tuple[float, float]
) -> None:
    # Acceptance criterion 1.5e-3; measured deviations 4.3e-5, 4.4e-5, 2.0e-5, 2.7e-5, 4.9e-5
    # (the table's 4-digit rounding).
    tx, ty = fastsim_normalised(*inputs, strips=5, elements=5, layout='kalker1982', tolerance=tol)
    assert -tx == pytest.approx(expected[0], abs=1e-4)
    assert ty == pytest.approx(expected[1], abs=1e-4)


def test_fastsim_standard_layout_on_kalker_1982_inputs() -> None:
    # The standard algorithm (5 equal strips) on the same inputs: 0.0063 off the 1982 table,
    # which uses strips aligned with the line of zero longitudinal slip (y = ux/fx) or, without
    # dominant spin, MY + 1 strips. Refined, both layouts converge to the same traction.
    assert fastsim_normalised(0.0, -2.0, 2.0, 4.0)[1] == pytest.approx(0.19058, abs=1e-5)
    assert fastsim_normalised(1.0, -2.0, 2.0, 1.0, strips=6) == pytest.approx(
        fastsim_normalised(1.0, -2.0, 2.0, 1.0, layout='kalker1982')
    )
    for inputs in ((0.0, -2.0, 2.0, 4.0), (1.0, -2.0, 2.0, 4.0), (1.0, -2.0, 2.0, 1.0)):
        uniform = fastsim_normalised(*inputs, strips=200, elements=200)
        kalker = fastsim_normalised(
            *inputs, strips=200, elements=200, layout='kalker1982', tolerance=0.01
        )
        assert kalker == pytest.approx(uniform, abs=2e-4)


@pytest.mark.parametrize('layout', ['uniform', 'kalker1982'])
def test_fastsim_in_si_units_is_the_normalised_algorithm(layout: str) -> None:
    # Kalker's test case (1, -2, 2, 4) (a/b = fy/fx = 2) mapped to SI creepages:
    # ux = a ξ/(μ p0 L1), uy = a η/(μ p0 L2), fx = a b φ/(μ p0 L3), fy = a² φ/(μ p0 L3).
    patch = ContactPatch(a_m=8e-3, b_m=4e-3, normal_force_n=1e4)
    c11, c22, c23 = kalker_coefficients(2.0, patch.poisson_ratio)
    g, a, b = patch.shear_modulus_pa, patch.a_m, patch.b_m
    mu_p0 = patch.friction_coefficient * 2 * patch.normal_force_n / (math.pi * a * b)
    xi = 1.0 * mu_p0 / a * 8 * a / (3 * g * c11)
    eta = -2.0 * mu_p0 / a * 8 * a / (3 * g * c22)
    phi = 2.0 * mu_p0 / (a * b) * math.pi * a * math.sqrt(a / b) / (4 * g * c23)
    fx, fy = fastsim(patch, xi, eta, phi, strips=5, elements=5, layout=layout)
    limit = patch.friction_coefficient * patch.normal_force_n
    tx, ty = fastsim_normalised(1.0, -2.0, 2.0, 4.0, layout=layout)
    assert fx / limit == pytest.approx(tx, abs=1e-12)
    assert fy / limit == pytest.approx(ty, abs=1e-12)
    if layout == 'kalker1982':
        assert (-fx / limit, fy / limit) == pytest.approx((0.5684, 0.1857), abs=1e-4)


def test_fastsim_spin_case_against_contact() -> None:
    # Kalker's exact theory (CONTACT): a = 8, b = 4 mm, N = 82 kN, G = 82 GPa, ν = 0.28, μ = 0.3,
    # η = -6.25e-4, φ = 6.25e-4 1/mm gives Fy = -14 940 N. FASTSIM with three flexibilities and
    # the parabolic bound converges to about -15 930 N (6.6 % above); measured -15 983 N (+7.0 %)
    # on 60 x 60 cells, the same with either layout. CONTACT's own FASTSIM (-15 050 N) differs:
    # a fixed 44 x 44 grid, a full first step, the spin slip offset by dq/6 and flexibilities
    # blended towards one (Vollebregt 2022).
    patch = ContactPatch(
        a_m=8e-3, b_m=4e-3, normal_force_n=82e3, shear_modulus_pa=82e9, poisson_ratio=0.28
    )
    fx, fy = fastsim(patch, 0.0, -6.25e-4, 0.625, strips=60, elements=60)
    assert abs(fx) < 1e-6
    assert fy == pytest.approx(-14940.0, rel=0.075)
    assert fy == pytest.approx(-15983.4, rel=1e-4)
    fine = fastsim(patch, 0.0, -6.25e-4, 0.625, strips=240, elements=240)[1]
    assert fine == pytest.approx(fy, rel=4e-3)  # converged in the grid (measured 0.29 %)
    kalker = fastsim(patch, 0.0, -6.25e-4, 0.625, strips=60, elements=60, layout='kalker1982')
    assert kalker[1] == pytest.approx(fy, rel=1e-4)


def test_polach_keeps_the_force_of_pure_spin() -> None:
    fx, fy = creep_force('polach', PATCH, 0.0, 0.0, 0.3)
    assert fx == 0.0
    assert fy == pytest.approx(kalker_linear(PATCH, 0.0, 0.0, 0.3)[1], rel=0.25)
    assert fy < 0.0


def test_bad_input_is_refused() -> None:
    with pytest.raises(ContactError, match='law must be one of'):
        creep_force('coulomb', PATCH, 0.0, 0.0, 0.0)
    with pytest.raises(ContactError, match='xi_y must be finite'):
        creep_force('kalker', PATCH, 0.0, math.nan, 0.0)
    with pytest.raises(ContactError, match=r'a_m / b_m must be between 0\.1 and 10'):
        ContactPatch(a_m=1e-3, b_m=2e-2, normal_force_n=1e4)
    with pytest.raises(ContactError, match='normal_force_n must be finite and > 0'):
        ContactPatch(a_m=6e-3, b_m=4e-3, normal_force_n=-1.0)
    with pytest.raises(ContactError, match='a_over_b must be between'):
        kalker_coefficients(20.0, 0.28)
    with pytest.raises(ContactError, match='layout must be one of'):
        fastsim(PATCH, 1e-3, 0.0, 0.0, layout='kalker')
    with pytest.raises(ContactError, match='tolerance must be finite and > 0'):
        fastsim_normalised(0.0, -2.0, 2.0, 4.0, layout='kalker1982', tolerance=0.0)
    with pytest.raises(ContactError, match='fy must be finite'):
        fastsim_normalised(0.0, -2.0, 2.0, math.inf)
    with pytest.raises(ContactError, match='strips and elements must be >= 1'):
        fastsim_normalised(0.0, -2.0, 2.0, 4.0, strips=0)
