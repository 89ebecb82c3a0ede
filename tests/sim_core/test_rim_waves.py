"""Free waves in the rim (eq. 3.4): minimum phase velocity, group velocity."""

import dataclasses

import numpy as np
import pytest

from sim_core.rim.errors import RimParameterError, RimStabilityError
from sim_core.rim.params import SEED_FOUNDATION_N_PER_M2, RimParameters
from sim_core.rim.waves import (
    angular_frequency_rad_s,
    critical_phase_velocity_m_s,
    critical_wavenumber_1_m,
    dispersion,
    group_velocity_m_s,
    phase_velocity_m_s,
)


@pytest.mark.parametrize('c', SEED_FOUNDATION_N_PER_M2)
def test_minimum_phase_velocity_of_plain_beam(c: float) -> None:
    p = RimParameters(foundation_n_per_m2=c).straight()
    ei, rho_a = p.bending_stiffness_n_m2, p.mass_per_length_kg_m
    c_min = (4 * c * ei / rho_a**2) ** 0.25
    k_min = (c / ei) ** 0.25
    assert critical_phase_velocity_m_s(p) == pytest.approx(c_min, rel=1e-12)
    assert critical_wavenumber_1_m(p) == pytest.approx(k_min, rel=1e-12)
    k = np.linspace(0.2 * k_min, 5 * k_min, 20001)
    vf = phase_velocity_m_s(p, k)
    assert np.min(vf) == pytest.approx(c_min, rel=1e-6)
    assert k[np.argmin(vf)] == pytest.approx(k_min, rel=1e-3)


@pytest.mark.parametrize('n0', [-3e6, 0.0, 5e6])
def test_group_equals_phase_velocity_at_the_minimum(n0: float) -> None:
    p = RimParameters(normal_force_n=n0)
    k = np.array([critical_wavenumber_1_m(p)])
    vf = phase_velocity_m_s(p, k)[0]
    assert group_velocity_m_s(p, k)[0] == pytest.approx(vf, rel=1e-12)
    assert vf == pytest.approx(critical_phase_velocity_m_s(p), rel=1e-12)
    # below the minimum v_g < v_f, above it v_g > v_f
    assert group_velocity_m_s(p, 0.5 * k)[0] < phase_velocity_m_s(p, 0.5 * k)[0]
    assert group_velocity_m_s(p, 2.0 * k)[0] > phase_velocity_m_s(p, 2.0 * k)[0]


def test_group_velocity_is_derivative_of_frequency() -> None:
    p = RimParameters(normal_force_n=-1e6, foundation_n_per_m2=2.26e7)
    k = np.linspace(0.5, 30.0, 400)
    h = 1e-6
    numeric = (angular_frequency_rad_s(p, k + h) - angular_frequency_rad_s(p, k - h)) / (2 * h)
    np.testing.assert_allclose(group_velocity_m_s(p, k), numeric, rtol=1e-6)


def test_eq_3_4_satisfies_the_wave_equation_3_2() -> None:
    p = RimParameters(normal_force_n=2e6)
    rho_a = p.mass_per_length_kg_m
    a2 = p.bending_stiffness_n_m2 / rho_a
    ks = 1 / p.radius_m
    t = p.normal_force_n / rho_a
    c0 = p.foundation_n_per_m2 / rho_a
    k = np.array([1.0, 3.0, 10.0])
    v = phase_velocity_m_s(p, k)
    # W = sin k(s − v t) in eq. 3.2: −k²v² + a²k⁴ − (a²ks² − T)k² + c0 = 0
    residual = -(k**2) * v**2 + a2 * k**4 - (a2 * ks**2 - t) * k**2 + c0
    np.testing.assert_allclose(residual, 0.0, atol=1e-9 * c0)


def test_curvature_and_compression_lower_the_critical_velocity() -> None:
    p = RimParameters()
    straight = critical_phase_velocity_m_s(p.straight())
    curved = critical_phase_velocity_m_s(p)
    compressed = critical_phase_velocity_m_s(dataclasses.replace(p, normal_force_n=-5e6))
    assert compressed < curved < straight
    ei, rho_a, c = p.bending_stiffness_n_m2, p.mass_per_length_kg_m, p.foundation_n_per_m2
    expected = np.sqrt((2 * np.sqrt(c * ei) - ei / p.radius_m**2) / rho_a)
    assert curved == pytest.approx(expected, rel=1e-12)


def test_dispersion_result_is_read_only_and_consistent() -> None:
    p = RimParameters()
    d = dispersion(p, [1.0, 2.0, 4.0])
    assert d.phase_velocity_m_s.shape == (3,)
    with pytest.raises(ValueError, match='read-only'):
        d.phase_velocity_m_s[0] = 0.0
    assert d.critical_phase_velocity_m_s == critical_phase_velocity_m_s(p)


def test_no_real_wave_beyond_buckling_gives_nan_and_errors() -> None:
    p = RimParameters(normal_force_n=-1.5 * RimParameters().buckling_force_n)
    vf = phase_velocity_m_s(p, [critical_wavenumber_1_m(p)])
    assert np.isnan(vf[0])
    with pytest.raises(RimStabilityError, match='buckling'):
        critical_phase_velocity_m_s(p)
    with pytest.raises(RimParameterError, match='wavenumber_1_m must be finite and > 0'):
        phase_velocity_m_s(RimParameters(), [0.0, 1.0])
    with pytest.raises(RimParameterError, match='must not be empty'):
        group_velocity_m_s(RimParameters(), [])
