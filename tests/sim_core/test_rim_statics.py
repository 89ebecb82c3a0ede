"""Rim statics (seed 001, eqs. 2.1–2.7) against Hetényi's beam and equilibrium."""

import dataclasses
import math

import numpy as np
import pytest
from numpy.typing import ArrayLike, NDArray

from sim_core.rim.errors import RimError, RimParameterError, RimStabilityError
from sim_core.rim.params import SEED_CONTACT_FORCE_N, SEED_FOUNDATION_N_PER_M2, RimParameters
from sim_core.rim.statics import (
    characteristic_roots_1_m,
    decay_ratio_and_length,
    infinite_beam_deflection_m,
    rim_deflection_m,
)

F = SEED_CONTACT_FORCE_N


def hetenyi(params: RimParameters, force: float, x_m: ArrayLike) -> NDArray[np.float64]:
    """w(x) = Fβ/(2k) e^{−β|x|}(cos βx + sin β|x|), β = (k/4EI)^{1/4}."""
    x = np.asarray(x_m, dtype=np.float64)
    k = params.foundation_n_per_m2
    beta = (k / (4.0 * params.bending_stiffness_n_m2)) ** 0.25
    shape = np.exp(-beta * np.abs(x)) * (np.cos(beta * x) + np.sin(beta * np.abs(x)))
    return np.asarray(force * beta / (2 * k) * shape, dtype=np.float64)


@pytest.mark.parametrize('c', SEED_FOUNDATION_N_PER_M2)
def test_infinite_straight_beam_is_hetenyi(c: float) -> None:
    params = RimParameters(foundation_n_per_m2=c)
    x = np.linspace(-6.0, 6.0, 241)
    w = infinite_beam_deflection_m(params, F, x)
    np.testing.assert_allclose(w, hetenyi(params, F, x), rtol=0, atol=1e-12 * np.max(np.abs(w)))


def test_tension_stiffens_and_compression_softens_the_straight_beam() -> None:
    base = RimParameters()
    w0 = infinite_beam_deflection_m(base, F, 0.0)
    n = 0.5 * base.buckling_force_n
    w_t = infinite_beam_deflection_m(dataclasses.replace(base, normal_force_n=n), F, 0.0)
    w_c = infinite_beam_deflection_m(dataclasses.replace(base, normal_force_n=-n), F, 0.0)
    assert w_t < w0 < w_c


def test_curved_rim_tends_to_straight_beam_as_radius_grows() -> None:
    errors = []
    for radius in (0.4325, 2.0, 20.0):
        params = RimParameters(radius_m=radius)
        s = np.linspace(-1.5, 1.5, 61)
        curved = rim_deflection_m(params, F, s / radius)
        errors.append(np.max(np.abs(curved - hetenyi(params, F, s))) / hetenyi(params, F, 0.0))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-3


@pytest.mark.parametrize('c', SEED_FOUNDATION_N_PER_M2)
@pytest.mark.parametrize('curved', [True, False])
def test_foundation_reaction_balances_the_contact_force(c: float, curved: bool) -> None:
    params = RimParameters(foundation_n_per_m2=c, normal_force_n=-2.0e5)
    phi = np.linspace(-math.pi, math.pi, 20001)
    w = rim_deflection_m(params, F, phi, curved=curved)
    reaction = c * np.trapezoid(w, phi * params.radius_m)
    assert reaction == pytest.approx(F, rel=1e-6)


def test_boundary_conditions_of_eq_2_6() -> None:
    params = RimParameters(foundation_n_per_m2=SEED_FOUNDATION_N_PER_M2[1])
    radius = params.radius_m
    h = 1e-4
    s = np.array([0.0, h, 2 * h, 3 * h, 4 * h])
    w = rim_deflection_m(params, F, s / radius)
    # one-sided differences at s = 0+: slope 0 and EI w''' = F/2
    slope = (-3 * w[0] + 4 * w[1] - w[2]) / (2 * h)
    third = (-5 * w[0] + 18 * w[1] - 24 * w[2] + 14 * w[3] - 3 * w[4]) / (2 * h**3)
    assert abs(slope) < 1e-6 * w[0] / radius
    assert params.bending_stiffness_n_m2 * third == pytest.approx(F / 2, rel=1e-3)
    # symmetric about the opposite point Φ = π
    phi = np.array([math.pi - 0.3, -math.pi + 0.3])
    left, right = rim_deflection_m(params, F, phi)
    assert left == pytest.approx(right, rel=1e-12)


def test_curvature_matters_more_for_a_softer_wheel_plate() -> None:
    ratios = []
    for c in SEED_FOUNDATION_N_PER_M2:
        params = RimParameters(foundation_n_per_m2=c)
        ratios.append(
            rim_deflection_m(params, F, 0.0) / rim_deflection_m(params, F, 0.0, curved=False)
        )
    assert 1.0 < ratios[0] < ratios[1] < ratios[2]


def test_roots_of_eq_2_3_and_form_of_eq_2_4() -> None:
    params = RimParameters()
    lam, radius = params.foundation_wavenumber_1_m, params.radius_m
    assert lam * radius * math.sqrt(2) > 1
    inner = math.sqrt((lam * radius * math.sqrt(2)) ** 4 - 1)
    expected = []
    for sign in (1, -1):
        root = np.sqrt(-(1 / (2 * radius**2)) * (1 + sign * 1j * inner))
        expected += [root, -root]
    np.testing.assert_allclose(
        np.sort_complex(characteristic_roots_1_m(params)), np.sort_complex(np.array(expected))
    )
    delta, length = decay_ratio_and_length(params)
    for r in characteristic_roots_1_m(params):
        assert abs(r) == pytest.approx(math.hypot(delta, 1.0) / length)
        assert abs(r.real) * length == pytest.approx(delta)
    # every root satisfies the characteristic polynomial of eq. 2.7
    for r in characteristic_roots_1_m(params):
        assert abs(r**4 + r**2 / radius**2 + lam**4) < 1e-9 * lam**4


def test_soft_plate_has_no_decaying_form() -> None:
    params = RimParameters(foundation_n_per_m2=SEED_FOUNDATION_N_PER_M2[2])
    assert params.foundation_wavenumber_1_m * params.radius_m * math.sqrt(2) < 1
    with pytest.raises(RimStabilityError, match='roots must be complex'):
        decay_ratio_and_length(params)


def test_double_root_is_handled() -> None:
    # b² = 4λ⁴ with b = −N0/EI < 0: N0 = 2√(cEI), the tension giving a double real root.
    base = RimParameters()
    params = dataclasses.replace(base, normal_force_n=base.buckling_force_n)
    phi = np.linspace(-math.pi, math.pi, 4001)
    w = rim_deflection_m(params, F, phi, curved=False)
    reaction = params.foundation_n_per_m2 * np.trapezoid(w, phi * params.radius_m)
    assert reaction == pytest.approx(F, rel=1e-6)
    near = dataclasses.replace(base, normal_force_n=base.buckling_force_n * (1 + 1e-6))
    w_near = rim_deflection_m(near, F, phi, curved=False)
    np.testing.assert_allclose(w, w_near, rtol=1e-4)


def test_errors() -> None:
    with pytest.raises(RimParameterError, match='radius_m must be finite for the closed rim'):
        rim_deflection_m(RimParameters().straight(), F, 0.0)
    with pytest.raises(RimParameterError, match='angle_rad must be finite'):
        rim_deflection_m(RimParameters(), F, [0.0, math.nan])
    with pytest.raises(RimParameterError, match='force_n must be finite'):
        rim_deflection_m(RimParameters(), math.inf, 0.0)
    buckled = RimParameters(normal_force_n=-1.01 * RimParameters().buckling_force_n)
    with pytest.raises(RimStabilityError, match='no decaying solution'):
        infinite_beam_deflection_m(buckled, F, 0.0)
    assert issubclass(RimError, ValueError)


def test_ring_buckling_mode_is_reported() -> None:
    # w = cos(n s/R) solves EI w'''' + (EI/R² − N0) w'' + c w = 0 for this N0 (n = 2).
    base = RimParameters()
    ei, c, radius = base.bending_stiffness_n_m2, base.foundation_n_per_m2, base.radius_m
    kappa = 2.0 / radius
    n0 = ei / radius**2 - ei * kappa**2 - c / kappa**2
    with pytest.raises(RimStabilityError, match='buckling resonance'):
        rim_deflection_m(dataclasses.replace(base, normal_force_n=n0), F, 0.0)
