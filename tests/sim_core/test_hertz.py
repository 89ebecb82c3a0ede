"""Hertz contact: the classic m, n coefficients, the sphere closed form, Johnson's penetration,
the δ^1.5 law and bad input."""

import math

import numpy as np
import pytest
from scipy.special import ellipk

from sim_core.contact.hertz import (
    contact_modulus,
    curvature_sums,
    hertz_contact,
    hertz_m_n,
    hertz_normal_force,
)
from sim_core.errors import ContactError


@pytest.mark.parametrize(
    ('theta_deg', 'm', 'n'), [(30.0, 2.731, 0.493), (60.0, 1.486, 0.717), (90.0, 1.0, 1.0)]
)
def test_classic_m_n_coefficients(theta_deg: float, m: float, n: float) -> None:
    cos_theta = math.cos(math.radians(theta_deg))
    a_sum, b_sum = 1.0, (1.0 + cos_theta) / (1.0 - cos_theta)  # cos θ = |B - A|/(A + B)
    got_m, got_n = hertz_m_n(a_sum, b_sum)
    assert float(got_m) == pytest.approx(m, abs=5e-4)
    assert float(got_n) == pytest.approx(n, abs=5e-4)
    swapped_m, swapped_n = hertz_m_n(b_sum, a_sum)  # the shape does not depend on orientation
    assert float(swapped_m) == pytest.approx(float(got_m), rel=1e-12)
    assert float(swapped_n) == pytest.approx(float(got_n), rel=1e-12)


def test_sphere_on_plane_closed_form() -> None:
    radius, force = 0.1, 1.0e3
    modulus = contact_modulus()
    h = hertz_contact(
        normal_force_n=force, curvature_a_per_m=0.5 / radius, curvature_b_per_m=0.5 / radius
    )
    a = (3.0 * force * radius / (4.0 * modulus)) ** (1.0 / 3.0)
    assert float(h.a_m) == pytest.approx(a, rel=1e-10)
    assert float(h.b_m) == pytest.approx(a, rel=1e-10)
    assert float(h.penetration_m) == pytest.approx(a * a / radius, rel=1e-10)
    assert float(h.max_pressure_pa) == pytest.approx(3 * force / (2 * math.pi * a * a), rel=1e-12)


def test_wheel_on_rail_ellipse_matches_johnson_and_scales_as_delta_to_1_5() -> None:
    a_sum, b_sum = curvature_sums(
        rolling_radius_m=0.46,
        contact_angle_rad=0.03,
        wheel_curvature_per_m=-1 / 0.33,
        rail_curvature_per_m=1 / 0.3,
    )
    force = np.array([30e3, 66.6e3, 120e3])
    h = hertz_contact(normal_force_n=force, curvature_a_per_m=a_sum, curvature_b_per_m=b_sum)
    assert np.all(h.b_m > h.a_m)  # B < A: the ellipse is elongated laterally
    minor, major = h.a_m, h.b_m
    p0 = 3 * force / (2 * math.pi * minor * major)
    johnson = p0 * minor * ellipk(1 - (minor / major) ** 2) / contact_modulus()  # δ = p0 b K / E*
    np.testing.assert_allclose(h.penetration_m, johnson, rtol=1e-10)
    np.testing.assert_allclose(h.penetration_m / h.penetration_m[1], (force / force[1]) ** (2 / 3))
    np.testing.assert_allclose(h.stiffness_n_per_m, 1.5 * force / h.penetration_m)
    back = hertz_normal_force(
        penetration_m=h.penetration_m, curvature_a_per_m=a_sum, curvature_b_per_m=b_sum
    )
    np.testing.assert_allclose(back, force, rtol=1e-10)
    lifted = hertz_normal_force(
        penetration_m=-1e-5, curvature_a_per_m=a_sum, curvature_b_per_m=b_sum
    )
    assert float(lifted) == 0.0


def test_conformal_or_bad_input_is_refused() -> None:
    with pytest.raises(ContactError, match='outside Hertz theory'):
        hertz_contact(normal_force_n=1e4, curvature_a_per_m=1.0, curvature_b_per_m=-0.1)
    with pytest.raises(ContactError, match='normal_force_n must be finite and > 0'):
        hertz_contact(normal_force_n=0.0, curvature_a_per_m=1.0, curvature_b_per_m=1.0)
    with pytest.raises(ContactError, match='poisson_ratio must be in'):
        contact_modulus(2.1e11, 0.6)
    with pytest.raises(ContactError, match='curvature sums must be finite'):
        hertz_m_n(math.nan, 1.0)
