"""Exact kinematic wheelset (seed 000): closed forms, finite amplitude, limits, cross-checks."""

import math

import numpy as np
import pytest

from sim_core.contact.conicity import equivalent_conicity, kinematic_wavelength
from sim_core.contact.geometry import TrackDimensions, WheelsetDimensions, build_contact_geometry
from sim_core.contact.profiles import circular_rail, rail_60e1, toroidal_wheel, wheel_s1002
from sim_core.errors import ContactError, ParameterError
from sim_core.kinematic_wheelset import (
    KinematicWheelset,
    ProfileSide,
    ToroidalSide,
    closed_form_equivalent_conicity,
    closed_form_linear_wavelength_m,
)

SEED = ToroidalSide()  # b = 0.75 m, r0 = 0.45 m, α = 5°, ρr = 0.3 m, ρw = 0.7 m


def test_seed_example_linear_wavelength_from_the_numerical_model() -> None:
    numerical = KinematicWheelset().linear_wavelength_m()
    closed = closed_form_linear_wavelength_m(SEED)
    # Eq. (23) gives 9.170236982 m; the paper prints 9.170246982 m (1.1e-6 away: a typo).
    assert closed == pytest.approx(9.170236982, rel=1e-9)
    assert numerical == pytest.approx(closed, rel=1e-6)
    assert abs(numerical / closed - 1.0) < 1e-8  # what it actually achieves (3e-10)


def test_linearised_system_is_a_centre_with_the_seed_frequency() -> None:
    jac = KinematicWheelset().jacobian()
    assert abs(jac[0, 0]) < 1e-8  # reversible: no damping
    assert abs(jac[1, 1]) < 1e-8
    # dy/ds = ψ (b - r0 γ)/b (Eqs. 15-17: ẏ = vψ + r0 φ̇, φ̇ = -vγψ/b), exactly
    b, r0, g = 0.75, 0.45, math.tan(SEED.cone_angle_rad)
    assert jac[0, 1] == pytest.approx((b - r0 * g) / b, rel=1e-8)


def test_wavelength_grows_with_amplitude_about_1_4_percent_at_0_1_m() -> None:
    wheelset = KinematicWheelset()
    linear = wheelset.linear_wavelength_m()
    small, centimetre, full = wheelset.wavelength_m([1e-4, 0.01, 0.1])
    assert small == pytest.approx(linear, rel=1e-7)  # the tiny orbit is the linear motion
    change = full / linear - 1.0
    assert change == pytest.approx(0.01345, abs=5e-5)  # exact orbit: +1.345 %
    # The asymptotic λ0(1 + c ŷ²) of Eq. (25), c = 1.415 /m² from the 1 cm orbit: +1.42 %.
    c = (centimetre / linear - 1.0) / 0.01**2
    assert 100.0 * c * 0.1**2 == pytest.approx(1.415, abs=0.005)
    assert np.all(np.diff(wheelset.wavelength_m([0.02, 0.04, 0.06])) > 0.0)  # supercritical


@pytest.mark.parametrize('roller_radius_m', [math.inf, 1.0, 0.5])
@pytest.mark.parametrize(
    'side',
    [
        SEED,
        ToroidalSide(rail_profile_radius_m=0.0),  # knife edge
        ToroidalSide(wheel_profile_radius_m=math.inf),  # cone on a circular head
        ToroidalSide(cone_angle_rad=0.05, wheel_profile_radius_m=2.0, rail_profile_radius_m=0.3),
    ],
)
def test_linear_wavelength_matches_eq_22_on_track_and_roller_rig(
    side: ToroidalSide, roller_radius_m: float
) -> None:
    numerical = KinematicWheelset(left=side, roller_radius_m=roller_radius_m)
    closed = closed_form_linear_wavelength_m(side, roller_radius_m=roller_radius_m)
    assert numerical.linear_wavelength_m() == pytest.approx(closed, rel=1e-8)


def test_knife_edge_rail_gives_klingel() -> None:
    knife = ToroidalSide(rail_profile_radius_m=0.0)
    gamma = math.tan(knife.cone_angle_rad)
    assert closed_form_equivalent_conicity(knife) == gamma  # Eq. (23), ρr = 0
    klingel = 2.0 * math.pi * math.sqrt(0.75 * 0.45 / gamma)
    assert KinematicWheelset(left=knife).linear_wavelength_m() == pytest.approx(klingel, rel=1e-8)
    # and the knife edge is the limit of a sharp head
    sharp = KinematicWheelset(left=ToroidalSide(rail_profile_radius_m=1e-3))
    assert sharp.linear_wavelength_m() == pytest.approx(klingel, rel=2e-3)


def test_roller_rig_shortens_the_wavelength_and_tends_to_track() -> None:
    track = KinematicWheelset().linear_wavelength_m()
    rig = KinematicWheelset(roller_radius_m=1.0).linear_wavelength_m()
    big = KinematicWheelset(roller_radius_m=1e4).linear_wavelength_m()
    assert rig < 0.95 * track
    assert big == pytest.approx(track, rel=1e-4)


def test_contact_geometry_at_zero_yaw_matches_the_tabulated_contact() -> None:
    wheel = toroidal_wheel(radius_m=0.7, cone_angle_rad=math.radians(5.0))
    rail = circular_rail(radius_m=0.3, half_angle_rad=0.4)
    track = TrackDimensions(gauge_m=1.3704)  # puts the central contact near the tape circle
    wheelset = WheelsetDimensions(nominal_radius_m=0.45)
    side = ProfileSide.from_profiles(wheel, rail, track=track, wheelset=wheelset)
    table = build_contact_geometry(wheel, rail, track=track, wheelset=wheelset, y_max_m=0.004)
    model = KinematicWheelset(left=side)
    guess = None
    for y, roll, dr in zip(
        table.y_m[::10], table.roll_rad[::10], table.delta_r_m[::10], strict=True
    ):
        guess = model.geometry(float(y), 0.0, guess)
        r_left, r_right = side.wheel(guess[0])[0], side.wheel(guess[2])[0]
        assert r_left - r_right == pytest.approx(dr, abs=2e-8)
        assert guess[5] == pytest.approx(roll, abs=2e-8)
    # spline profiles reproduce the closed form at the local cone angle of the contact point
    slope = -side.wheel(0.0)[1]
    local = ToroidalSide(
        contact_half_distance_m=side.contact_half_distance_m,
        rolling_radius_m=side.rolling_radius_m,
        cone_angle_rad=math.atan(slope),
    )
    closed = closed_form_linear_wavelength_m(local)
    assert model.linear_wavelength_m() == pytest.approx(closed, rel=1e-6)


def test_en15302_conicity_cross_check() -> None:
    """EN 15302 uses Δr only: γe = γeq b/(b - r0 sin α) to first order for this pair."""
    model = KinematicWheelset()
    y = np.linspace(-0.005, 0.005, 201)
    guess, dr = None, []
    for value in y:
        guess = model.geometry(float(value), 0.0, guess)
        dr.append(SEED.wheel(guess[0])[0] - SEED.wheel(guess[2])[0])
    tan_e = float(equivalent_conicity(y, dr, 2e-4, r0_m=0.45, contact_half_distance_m=0.75))
    linear = model.linear_wavelength_m()
    gamma_eq = (2.0 * math.pi / linear) ** 2 * 0.75 * 0.45
    factor = 0.75 / (0.75 - 0.45 * math.sin(SEED.cone_angle_rad))
    assert tan_e == pytest.approx(gamma_eq * factor, rel=2e-3)
    en_wavelength = 2.0 * math.pi * math.sqrt(0.75 * 0.45 / tan_e)
    assert en_wavelength == pytest.approx(linear, rel=0.04)  # 2.7 % shorter


def test_s1002_on_60e1_follows_the_contact_jump_and_agrees_with_en15302() -> None:
    side = ProfileSide.from_profiles(wheel_s1002(), rail_60e1())  # 1:40, 1435 mm, r0 0.46 m
    table = side.table
    assert table is not None
    assert table.jump_y_m  # the contact point of this pair jumps near the centre
    model = KinematicWheelset(left=side)
    exact = float(model.wavelength_m(2e-3, rtol=1e-8))
    low, high = table.valid_range_m
    inside = (table.y_m >= low) & (table.y_m <= high)
    en15302 = kinematic_wavelength(
        table.y_m[inside], table.delta_r_m[inside], 2e-3, r0_m=0.46, contact_half_distance_m=0.75
    )
    assert exact == pytest.approx(float(en15302), rel=0.02)  # 7.94 m against 7.85 m


def test_no_slip_rates_satisfy_the_holonomic_constraints() -> None:
    """dφ/ds and dz/ds of Eq. (5) equal the derivatives of the solved roll and heave."""
    model = KinematicWheelset()
    y, psi, h = 0.02, 0.01, 1e-6
    x = model.geometry(y, psi)
    rates = model.velocities(y, psi, x)
    ahead = model.geometry(y + h * rates[0], psi + h * rates[3], x)
    behind = model.geometry(y - h * rates[0], psi - h * rates[3], x)
    assert (ahead[5] - behind[5]) / (2 * h) == pytest.approx(rates[2], rel=1e-6, abs=1e-10)
    assert (ahead[4] - behind[4]) / (2 * h) == pytest.approx(rates[1], rel=1e-5, abs=1e-10)


def _eq20_wavelength_m(left: ToroidalSide, right: ToroidalSide, roller_radius_m: float) -> float:
    """Seed 000 Eqs. (19)-(20): the general asymmetric wheelset (the paper's formula)."""
    ratio = left.rolling_radius_m / roller_radius_m
    b_sum = left.contact_half_distance_m + right.contact_half_distance_m
    g_sum = math.tan(left.cone_angle_rad) + math.tan(right.cone_angle_rad)
    gamma_eq = 0.0
    for side in (left, right):
        g, rho_w, rho_r = (
            math.tan(side.cone_angle_rad),
            side.wheel_profile_radius_m,
            side.rail_profile_radius_m,
        )
        first = (rho_w + rho_r * ratio) / (rho_w - rho_r)
        second = (
            rho_w * rho_r * (1 + ratio) * g_sum / ((rho_w - rho_r) * b_sum * math.sqrt(1 + g * g))
        )
        gamma_eq += 0.5 * g * (first + second)
    return 2.0 * math.pi * math.sqrt(b_sum * left.rolling_radius_m / (2.0 * gamma_eq))


@pytest.mark.parametrize('roller_radius_m', [math.inf, 0.8])
def test_asymmetric_wheelset_matches_eq_20(roller_radius_m: float) -> None:
    right = ToroidalSide(
        contact_half_distance_m=0.74,
        cone_angle_rad=0.06,
        wheel_profile_radius_m=0.9,
        rail_profile_radius_m=0.25,
    )
    model = KinematicWheelset(right=right, roller_radius_m=roller_radius_m)
    assert abs(model.central_position_m()) < 1e-12  # equal r0 at the tangent points, y = 0
    closed = _eq20_wavelength_m(SEED, right, roller_radius_m)
    assert model.linear_wavelength_m() == pytest.approx(closed, rel=1e-7)


def test_bad_parameters_and_impossible_orbits_are_refused() -> None:
    with pytest.raises(ParameterError, match='wheel_profile_radius_m must exceed'):
        ToroidalSide(wheel_profile_radius_m=0.2)
    with pytest.raises(ParameterError, match='cone_angle_rad must be in'):
        ToroidalSide(cone_angle_rad=-0.1)
    with pytest.raises(ParameterError, match='roller_radius_m must be > 0'):
        KinematicWheelset(roller_radius_m=-1.0)
    with pytest.raises(ParameterError, match='central rolling radii'):
        KinematicWheelset(right=ToroidalSide(rolling_radius_m=0.46))
    with pytest.raises(ParameterError, match='amplitude_m must be finite and > 0'):
        KinematicWheelset().wavelength_m([0.01, 0.0])
    with pytest.raises(ContactError, match='left the circular profile'):
        KinematicWheelset().wavelength_m(0.35)
