"""Wheel on sinusoidal corrugation (seed 001, section 4, Fig. 15)."""

import math

import numpy as np
import pytest

from sim_core.rim.corrugation import (
    ElasticContact,
    SinusoidalCorrugation,
    elastic_wheel_response,
    rigid_wheel_acceleration_m_s2,
    trough_acceleration_m_s2,
    wheel_centre_path,
)
from sim_core.rim.errors import CorrugationError, RimParameterError

CORR = SinusoidalCorrugation(wavelength_m=0.05, amplitude_m=100e-6)


def test_radius_of_curvature() -> None:
    k = 2 * math.pi / 0.05
    assert CORR.min_radius_of_curvature_m == pytest.approx(1 / (100e-6 * k**2))


def test_small_wheel_follows_the_rail() -> None:
    r = 1e-6  # the parallel curve differs from z(x_c) + r by O(r z'²)
    x = np.linspace(0, 0.05, 201)
    path = wheel_centre_path(CORR, r, x)
    np.testing.assert_allclose(path.centre_z_m - r, CORR.height_m(x), atol=1e-9)
    v = 30.0
    acc = rigid_wheel_acceleration_m_s2(path, v)
    expected = (
        -(v**2) * CORR.amplitude_m * CORR.wavenumber_1_m**2 * np.cos(CORR.wavenumber_1_m * x)
    )
    np.testing.assert_allclose(acc, expected, rtol=1e-3, atol=1e-3 * np.max(np.abs(expected)))


@pytest.mark.parametrize('ratio', [0.3, 0.8, 0.95])
def test_trough_curvature_is_one_over_rho_minus_r(ratio: float) -> None:
    rho = CORR.min_radius_of_curvature_m
    r = ratio * rho
    h = 2e-6
    x = 0.025 + h * np.arange(-2, 3)
    path = wheel_centre_path(CORR, r, x)
    z = path.centre_z_m
    numeric = (z[3] - 2 * z[2] + z[1]) / h**2
    assert numeric == pytest.approx(1 / (rho - r), rel=2e-3)
    assert path.curvature_1_m[2] == pytest.approx(1 / (rho - r), rel=1e-9)
    v = 20.0
    assert trough_acceleration_m_s2(CORR, r, v) == pytest.approx(v**2 / (rho - r))
    # crest: −1/(ρ + r)
    crest = wheel_centre_path(CORR, r, h * np.arange(-1, 2)).centre_z_m
    assert (crest[2] - 2 * crest[1] + crest[0]) / h**2 == pytest.approx(-1 / (rho + r), rel=2e-3)


def test_acceleration_grows_without_bound_as_radius_approaches_rho() -> None:
    rho = CORR.min_radius_of_curvature_m
    peaks = [trough_acceleration_m_s2(CORR, q * rho, 30.0) for q in (0.9, 0.99, 0.999)]
    assert peaks[0] < peaks[1] < peaks[2]
    assert peaks[2] / peaks[0] == pytest.approx(100.0)
    with pytest.raises(CorrugationError, match='bridges the trough'):
        trough_acceleration_m_s2(CORR, rho, 30.0)


def test_bridging_wheel_has_kink_and_contact_jump() -> None:
    rho = CORR.min_radius_of_curvature_m
    x = np.linspace(0.0, 0.05, 2001)
    path = wheel_centre_path(CORR, 1.5 * rho, x)
    assert path.bridging
    assert np.max(np.abs(np.diff(path.contact_x_m))) > 100 * (x[1] - x[0])
    slope = np.diff(path.centre_z_m) / np.diff(x)
    assert np.max(np.abs(np.diff(slope))) > 50 * np.median(np.abs(np.diff(slope)))
    # the wheel never penetrates the rail
    u = np.linspace(-0.02, 0.02, 401)
    for xc, zc in zip(x[::50], path.centre_z_m[::50], strict=True):
        gap = (zc - np.sqrt((1.5 * rho) ** 2 - u**2)) - CORR.height_m(xc + u)
        assert np.min(gap) > -1e-12


def test_contact_point_speeds_up_in_the_trough() -> None:
    rho = CORR.min_radius_of_curvature_m
    path = wheel_centre_path(CORR, 0.9 * rho, np.array([0.0, 0.025]))
    crest, trough = path.contact_speed_ratio
    assert trough == pytest.approx(10.0, rel=1e-9)
    assert crest == pytest.approx(1 / 1.9, rel=1e-9)


def test_elastic_contact_linear_response() -> None:
    contact = ElasticContact(damping_ratio=0.05)
    v = 12.0
    response = elastic_wheel_response(CORR, 1e-4, v, contact, samples=256)
    omega = 2 * math.pi * v / CORR.wavelength_m
    m, k = contact.unsprung_mass_kg, contact.contact_stiffness_n_per_m
    c = 2 * 0.05 * math.sqrt(k * m)
    gain = abs((k + 1j * omega * c) / (k - m * omega**2 + 1j * omega * c))
    amplitude = 0.5 * (np.max(response.centre_z_m) - np.min(response.centre_z_m))
    assert amplitude == pytest.approx(CORR.amplitude_m * gain, rel=1e-3)
    force_amplitude = 0.5 * (np.max(response.contact_force_n) - np.min(response.contact_force_n))
    assert force_amplitude == pytest.approx(m * omega**2 * CORR.amplitude_m * gain, rel=1e-3)
    assert np.mean(response.contact_force_n) == pytest.approx(contact.static_load_n)


def test_elastic_contact_limits_the_acceleration_peak() -> None:
    corr = SinusoidalCorrugation(wavelength_m=0.05, amplitude_m=20e-6)
    rho = corr.min_radius_of_curvature_m
    contact = ElasticContact()
    v = 30.0  # 600 Hz passing frequency, above the 198 Hz contact resonance
    rigid = trough_acceleration_m_s2(corr, 0.999 * rho, v)
    coarse = elastic_wheel_response(corr, 0.999 * rho, v, contact, samples=1024)
    fine = elastic_wheel_response(corr, 0.999 * rho, v, contact, samples=4096)
    peak = np.max(np.abs(fine.acceleration_m_s2))
    assert peak < 1e-3 * rigid
    assert np.max(np.abs(coarse.acceleration_m_s2)) == pytest.approx(peak, rel=0.05)
    assert not fine.loses_contact


def test_contact_resonance() -> None:
    contact = ElasticContact(damping_ratio=0.02)
    v_res = contact.natural_frequency_rad_s * CORR.wavelength_m / (2 * math.pi)
    amplitudes = [
        np.ptp(elastic_wheel_response(CORR, 1e-4, q * v_res, contact, samples=64).centre_z_m)
        for q in (0.5, 1.0, 2.0)
    ]
    assert amplitudes[1] > 10 * amplitudes[0] > amplitudes[2]


def test_errors() -> None:
    with pytest.raises(RimParameterError, match='amplitude_m must be > 0'):
        SinusoidalCorrugation(amplitude_m=0.0)
    with pytest.raises(RimParameterError, match='wheel_radius_m must be > 0'):
        wheel_centre_path(CORR, -0.1, [0.0])
    with pytest.raises(CorrugationError, match='samples must be an even integer'):
        elastic_wheel_response(CORR, 0.46, 10.0, ElasticContact(), samples=15)
    with pytest.raises(RimParameterError, match='damping_ratio must be >= 0'):
        ElasticContact(damping_ratio=-0.1)
    with pytest.raises(RimParameterError, match='speed_m_s must be > 0'):
        elastic_wheel_response(CORR, 0.46, 0.0, ElasticContact())
