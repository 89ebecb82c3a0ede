"""Rigid contact geometry: closed forms (four-bar circles, cone on knife edge), mirror symmetry,
S1002/60E1 physics, the fast lookup and the error paths."""

import math
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq, fsolve

from sim_core.contact.geometry import (
    LOOKUP_FIELDS,
    ContactGeometry,
    TrackDimensions,
    WheelsetDimensions,
    build_contact_geometry,
)
from sim_core.contact.profiles import (
    CANT_1_IN_40,
    Profile,
    circular_rail,
    conical_wheel,
    knife_edge_rail,
    rail_60e1,
    toroidal_wheel,
    wheel_s1002,
)
from sim_core.errors import ContactError, FlangeClimbError, ProfileError, WheelLiftError

R0 = 0.46
TAPE = 0.75


@cache
def s1002_60e1() -> ContactGeometry:
    return build_contact_geometry(wheel_s1002(), rail_60e1(cant_rad=CANT_1_IN_40))


def rail_top_position(rail: Profile, gauge_m: float) -> float:
    """Side-local lateral position of an upright symmetric rail's top (at rail y = 0)."""
    gauge_y = brentq(lambda v: float(rail.z(v)) + 0.014, rail.y_m[0] + 1e-9, -1e-6)
    return 0.5 * gauge_m - float(gauge_y)


def test_s1002_60e1_is_exactly_mirror_symmetric() -> None:
    g = s1002_60e1()
    np.testing.assert_array_equal(g.y_m, -g.y_m[::-1])
    np.testing.assert_array_equal(g.delta_r_m, -g.delta_r_m[::-1])
    np.testing.assert_array_equal(g.r_left_m, g.r_right_m[::-1])
    np.testing.assert_array_equal(g.contact_angle_left_rad, g.contact_angle_right_rad[::-1])
    np.testing.assert_array_equal(g.roll_rad, -g.roll_rad[::-1])
    np.testing.assert_array_equal(g.heave_m, g.heave_m[::-1])
    assert g.flange_contact_left_y_m == -g.flange_contact_right_y_m
    assert g.jump_y_m == tuple(sorted(-y for y in g.jump_y_m))


def test_s1002_60e1_is_physically_sensible() -> None:
    g = s1002_60e1()
    centre = int(np.argmin(np.abs(g.y_m)))
    # Tread contact near the tape circle when centred, rolling radius close to nominal.
    assert abs(g.wheel_contact_left_m[centre]) < 5e-3
    assert abs(g.r_left_m[centre] - R0) < 3e-4
    assert g.roll_rad[centre] == 0.0
    # Δr grows with y on the tread and the contact angles there are tread angles (< 0.15 rad).
    tread = (g.y_m > 0) & (g.y_m < 4e-3)
    assert np.all(g.delta_r_m[tread] > 0.0)
    assert np.all(g.contact_angle_left_rad[np.abs(g.y_m) < 4e-3] < 0.15)
    # Flange contact (a jump to the flange root, angle > 0.5 rad) before y = 8 mm, and the
    # flange angle reached is S1002's 70° (tan = 2.7475) to within the roll angle.
    assert 5e-3 < g.flange_contact_left_y_m < 8e-3
    assert any(5e-3 < y < 8e-3 for y in g.jump_y_m)
    flange = g.y_m >= g.flange_contact_left_y_m
    assert np.max(g.contact_angle_left_rad[flange]) == pytest.approx(
        math.atan(2.747477419), abs=0.01
    )
    # Rigid flange climb follows right after flange contact on a 70° flange.
    assert g.flange_contact_left_y_m < g.flange_climb_left_y_m < g.flange_contact_left_y_m + 1e-3
    # Track-frame contact angle = wheel profile slope angle + roll (left), - roll (right).
    wheel = wheel_s1002()
    inside = np.abs(g.y_m) < g.flange_contact_left_y_m
    left = np.arctan(wheel.z(g.wheel_contact_left_m[inside], 1)) + g.roll_rad[inside]
    right = np.arctan(wheel.z(g.wheel_contact_right_m[inside], 1)) - g.roll_rad[inside]
    np.testing.assert_allclose(g.contact_angle_left_rad[inside], left, atol=1e-9)
    np.testing.assert_allclose(g.contact_angle_right_rad[inside], right, atol=1e-9)


def four_bar(
    y: float, wheel_r: float, rail_r: float, alpha: float, rail_y: float
) -> tuple[float, float, float]:
    """Exact contact of a toroidal wheel on a circular rail: the centres stay R_w - R_r apart."""
    centre_w = np.array([TAPE + wheel_r * math.sin(alpha), -R0 - wheel_r * math.cos(alpha)])
    centre_r = np.array([rail_y, -rail_r])
    reach = wheel_r - rail_r

    def centres(phi: float, z: float, side: float) -> np.ndarray:
        s, c = math.sin(side * phi), math.cos(phi)
        x, h = centre_w
        return np.array([side * y + c * x - s * h, z + s * x + c * h])

    def residual(v: np.ndarray) -> list[float]:
        return [
            float(np.sum((centres(v[0], v[1], side) - centre_r) ** 2) - reach**2)
            for side in (1, -1)
        ]

    phi, z = fsolve(residual, [0.0, R0], xtol=1e-12)
    radii = []
    for side in (1.0, -1.0):
        cw = centres(phi, z, side)
        point = cw + wheel_r * (centre_r - cw) / reach
        s, c = math.sin(side * phi), math.cos(phi)
        rel = point - np.array([side * y, z])
        radii.append(-(-s * rel[0] + c * rel[1]))  # depth below the axle in the wheelset frame
    return float(phi), radii[0], radii[1]


@pytest.mark.parametrize(('wheel_r', 'rail_r', 'alpha'), [(0.5, 0.1, 0.025), (0.4, 0.3, 0.01)])
def test_toroid_on_circular_rail_matches_the_four_bar_closed_form(
    wheel_r: float, rail_r: float, alpha: float
) -> None:
    wheel = toroidal_wheel(radius_m=wheel_r, cone_angle_rad=alpha)
    rail = circular_rail(radius_m=rail_r, half_angle_rad=0.4, depth_m=0.04)
    gauge = 2.0 * (TAPE - rail_top_position(rail, 0.0))  # rail top under the tape circle
    g = build_contact_geometry(
        wheel, rail, track=TrackDimensions(gauge_m=gauge), y_max_m=4e-3, step_m=1e-4
    )
    assert g.jump_y_m == ()
    for k in range(0, g.y_m.size, 8):
        phi, r_left, r_right = four_bar(float(g.y_m[k]), wheel_r, rail_r, alpha, TAPE)
        assert g.roll_rad[k] == pytest.approx(phi, abs=1e-10)
        assert g.r_left_m[k] == pytest.approx(r_left, abs=1e-9)
        assert g.r_right_m[k] == pytest.approx(r_right, abs=1e-9)
    np.testing.assert_allclose(g.wheel_curvature_left_per_m, -1.0 / wheel_r, rtol=1e-6)
    np.testing.assert_allclose(g.rail_curvature_left_per_m, 1.0 / rail_r, rtol=1e-6)


def cone_on_knife_edge(
    y: float, conicity: float, edge: float, r0: tuple[float, float]
) -> tuple[float, float]:
    """Exact roll and Δr of conical wheels whose generators pass through the knife edges."""

    def contact(phi: float, side: float) -> tuple[float, float]:
        """Wheel point u of the generator through the edge (edge, 0), and the height offset."""
        s, c = math.sin(side * phi), math.cos(phi)
        radius = r0[0] if side > 0 else r0[1]
        u = (edge - side * y - c * TAPE - s * radius) / (c - s * conicity)
        return u, s * (TAPE + u) - c * (radius - conicity * u)

    phi = brentq(lambda p: contact(p, 1.0)[1] - contact(p, -1.0)[1], -0.05, 0.05, xtol=1e-15)
    u_left, u_right = contact(phi, 1.0)[0], contact(phi, -1.0)[0]
    return phi, (r0[0] - conicity * u_left) - (r0[1] - conicity * u_right)


@pytest.mark.parametrize('radius_difference', [0.0, 1e-3])
def test_cone_on_knife_edge_matches_the_closed_form(radius_difference: float) -> None:
    conicity = 0.05
    wheel, rail = conical_wheel(conicity=conicity), knife_edge_rail()
    edge = rail_top_position(rail, 1.435)
    dims = WheelsetDimensions(radius_difference_m=radius_difference)
    g = build_contact_geometry(wheel, rail, wheelset=dims, y_max_m=8e-3, step_m=2e-4)
    r0 = (R0 + 0.5 * radius_difference, R0 - 0.5 * radius_difference)
    for k in range(0, g.y_m.size, 5):
        phi, delta_r = cone_on_knife_edge(float(g.y_m[k]), conicity, edge, r0)
        assert g.roll_rad[k] == pytest.approx(phi, abs=2e-7)
        assert g.delta_r_m[k] == pytest.approx(delta_r, abs=1e-7)
    assert g.flange_contact_left_y_m == math.inf
    assert g.jump_y_m == ()


def test_lookup_interpolates_the_table_and_refuses_flange_climb() -> None:
    g = s1002_60e1()
    k = int(np.argmin(np.abs(g.y_m - 2e-3)))
    exact = g.lookup(float(g.y_m[k]))
    assert exact == pytest.approx([getattr(g, name)[k] for name in LOOKUP_FIELDS], abs=1e-15)
    y = 0.5 * float(g.y_m[k] + g.y_m[k + 1])
    mid = g.lookup(y)
    for value, name in zip(mid, LOOKUP_FIELDS, strict=True):
        column = getattr(g, name)
        assert value == pytest.approx(0.5 * (column[k] + column[k + 1]), rel=1e-12, abs=1e-18)
        assert value == pytest.approx(float(g.interpolate(np.array([y]), name)[0]), abs=1e-15)
    with pytest.raises(FlangeClimbError, match='beyond flange climb'):
        g.lookup(g.flange_climb_left_y_m + 1e-4)
    with pytest.raises(FlangeClimbError, match='beyond flange climb'):
        g.interpolate(np.array([0.0, g.flange_climb_right_y_m - 1e-4]), 'r_left_m')
    cone = build_contact_geometry(conical_wheel(conicity=0.05), knife_edge_rail(), y_max_m=1e-3)
    with pytest.raises(ContactError, match='outside the table'):
        cone.lookup(2e-3)
    with pytest.raises(ContactError, match='must be finite'):
        cone.lookup(math.nan)


def test_bad_dimensions_and_profiles_are_refused() -> None:
    wheel, rail = wheel_s1002(), rail_60e1()
    with pytest.raises(
        ProfileError, match=r'nominal_radius_m must be between .* \(a value in mm\?\)'
    ):
        WheelsetDimensions(nominal_radius_m=460.0)
    with pytest.raises(ProfileError, match='gauge_m must be between'):
        TrackDimensions(gauge_m=1435.0)
    with pytest.raises(ProfileError, match='does not overlap rail'):
        build_contact_geometry(wheel, rail, track=TrackDimensions(gauge_m=1.8))
    off = toroidal_wheel(radius_m=0.4, cone_angle_rad=0.05)  # contact beyond the wheel's 50 mm
    with pytest.raises(ContactError, match='reaches the end of the wheel or rail profile'):
        build_contact_geometry(off, circular_rail(radius_m=0.3, half_angle_rad=0.4), y_max_m=1e-3)
    with pytest.raises(ProfileError, match='is a rail profile'):
        build_contact_geometry(rail, rail)
    with pytest.raises(ProfileError, match='step_m must be between'):
        build_contact_geometry(wheel, rail, step_m=0.01)


def test_penetration_off_the_rigid_contact_and_wheel_lift() -> None:
    g = s1002_60e1()
    k = int(np.argmin(np.abs(g.y_m - 2e-3)))
    y, roll, heave = float(g.y_m[k]), float(g.roll_rad[k]), float(g.heave_m[k])
    assert g.penetration_m(y, roll, heave) == pytest.approx((0.0, 0.0), abs=1e-15)
    left, right = g.penetration_m(y, roll, heave - 5e-5)  # axle lowered by 50 µm
    assert left == pytest.approx(5e-5 * math.cos(g.contact_angle_left_rad[k]), rel=1e-12)
    assert right == pytest.approx(5e-5 * math.cos(g.contact_angle_right_rad[k]), rel=1e-12)
    left, right = g.penetration_m(y, roll - 1e-5, heave - 2e-5)  # rolled onto the left wheel
    assert left > 2e-5 > right > 0.0
    with pytest.raises(WheelLiftError, match='the left wheel is lifted'):
        g.penetration_m(y, roll + 1e-4, heave)
    with pytest.raises(WheelLiftError, match='wheel is lifted'):
        g.penetration_m(y, roll, heave + 1e-5)
    with pytest.raises(FlangeClimbError):
        g.penetration_m(0.011, 0.0, 0.0)


@settings(max_examples=8, deadline=None)
@given(
    wheel_r=st.floats(0.35, 1.0),
    rail_r=st.floats(0.08, 0.3),
    alpha=st.floats(0.0, 0.03),
    offset_mm=st.floats(-3.0, 3.0),
)
def test_mirror_symmetry_is_exact_for_any_symmetric_pair(
    wheel_r: float, rail_r: float, alpha: float, offset_mm: float
) -> None:
    wheel = toroidal_wheel(radius_m=wheel_r, cone_angle_rad=alpha)
    rail = circular_rail(radius_m=rail_r, half_angle_rad=0.4, depth_m=0.04)
    # rail top within ±3 mm of the tape circle
    track = TrackDimensions(gauge_m=2 * (TAPE + 1e-3 * offset_mm - rail_top_position(rail, 0.0)))
    g = build_contact_geometry(wheel, rail, track=track, y_max_m=3e-3, step_m=1e-4)
    np.testing.assert_array_equal(g.delta_r_m, -g.delta_r_m[::-1])
    np.testing.assert_array_equal(g.contact_angle_left_rad, g.contact_angle_right_rad[::-1])
    np.testing.assert_array_equal(g.roll_rad, -g.roll_rad[::-1])
