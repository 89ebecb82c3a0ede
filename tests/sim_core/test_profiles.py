"""Profiles: S1002 against the Manchester benchmark file, 60E1 geometry, analytic shapes, loaders
and their error messages."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from sim_core.contact.profile_files import load_profile, load_profile_text_mm, load_simpack_profile
from sim_core.contact.profiles import (
    CANT_1_IN_20,
    CANT_1_IN_40,
    Profile,
    _s1002_radius_offset_mm,  # the piecewise definition itself
    circular_rail,
    conical_wheel,
    rail_60e1,
    toroidal_wheel,
    wheel_s1002,
)
from sim_core.errors import ProfileError

DATA = Path(__file__).resolve().parents[1] / 'data'
PRW = DATA / 'profiles' / 'MBench_S1002_v3.prw'
PRR = DATA / 'profiles' / 'MBench_UIC60_v3.prr'


def test_s1002_matches_the_manchester_benchmark_file_to_1e_3_mm() -> None:
    bench = load_simpack_profile(PRW)
    assert bench.kind == 'wheel'
    s1002 = wheel_s1002()
    deviation_mm = np.max(np.abs(s1002.z(bench.y_m) - bench.z_m)) * 1e3
    assert deviation_mm < 1e-3  # measured 1.3e-5 mm


def test_s1002_definition_checks() -> None:
    s1002 = wheel_s1002()
    assert float(s1002.z(0.0)) == pytest.approx(0.0, abs=1e-12)
    assert -float(s1002.z(-0.055)) == pytest.approx(0.028, abs=1e-9)  # flange height 28 mm
    assert float(s1002.z(0.05, 1)) == pytest.approx(1.0 / 15.0, rel=1e-6)  # field side 1:15
    # Continuity of the piecewise definition at the section joints to about 1e-4 mm.
    joints = np.array([32.15796, -26.0, -35.0, -38.426669071, -39.764473993, -49.662510381])
    jumps = _s1002_radius_offset_mm(joints - 1e-9) - _s1002_radius_offset_mm(joints + 1e-9)
    assert np.max(np.abs(jumps)) < 1.5e-4  # measured 1.2e-4 mm at S = -35


def test_60e1_canted_1_in_40_has_the_reference_top_and_gauge_point() -> None:
    rail = rail_60e1(cant_rad=CANT_1_IN_40)
    top = minimize_scalar(lambda y: -float(rail.z(y)), bracket=(0.005, 0.0075, 0.01), tol=1e-12)
    z_top = float(rail.z(top.x))
    gauge = brentq(lambda y: float(rail.z(y)) - (z_top - 0.014), -0.045, -0.03, xtol=1e-13)
    assert top.x * 1e3 == pytest.approx(7.496, abs=0.005)  # REFERENCE.md §3
    assert (top.x - gauge) * 1e3 == pytest.approx(43.031, abs=0.005)


def test_60e1_arcs_are_tangent_and_the_upright_head_symmetric() -> None:
    rail = rail_60e1(cant_rad=0.0)
    for joint_mm in (10.228, 26.0265):
        q = joint_mm * 1e-3
        assert float(rail.z(q - 1e-6, 1)) == pytest.approx(float(rail.z(q + 1e-6, 1)), abs=3e-4)
    assert float(rail.z(0.0362, 1)) == pytest.approx(-20.0, rel=1e-6)  # the 1:20 flank
    np.testing.assert_allclose(rail.z(-rail.y_m), rail.z_m, atol=1e-12)
    assert float(rail.curvature(0.0)) == pytest.approx(-1.0 / 0.3, rel=1e-4)
    steep = rail_60e1(cant_rad=CANT_1_IN_20)  # the 1:20 flank becomes vertical and is cut
    assert np.all(np.diff(steep.y_m) > 0.0)


def test_analytic_profiles_have_their_defining_shape() -> None:
    cone = conical_wheel(conicity=0.05)
    np.testing.assert_allclose(cone.z(cone.y_m, 1), 0.05, atol=1e-12)
    toroid = toroidal_wheel(radius_m=0.3, cone_angle_rad=0.025)
    assert float(toroid.z(0.0)) == pytest.approx(0.0, abs=1e-15)
    assert float(toroid.z(0.0, 1)) == pytest.approx(math.tan(0.025), abs=1e-9)
    np.testing.assert_allclose(toroid.curvature(np.linspace(-0.02, 0.02, 9)), -1 / 0.3, rtol=1e-6)
    head = circular_rail(radius_m=0.3, half_angle_rad=0.3)
    np.testing.assert_allclose(head.curvature(np.linspace(-0.05, 0.05, 9)), -1 / 0.3, rtol=1e-6)


def test_the_manchester_rail_is_canted_toward_the_gauge_side() -> None:
    rail = load_simpack_profile(PRR, kind='rail')
    top = rail.y_m[np.argmax(rail.z_m)]
    assert abs(top) < 1e-3
    assert np.max(rail.z_m) == pytest.approx(0.0, abs=1e-6)
    assert rail.y_m[0] < -0.04 < 0.03 < rail.y_m[-1]  # gauge side at negative y, 14 mm deeper


def test_text_loader_round_trips_in_mm(tmp_path: Path) -> None:
    s1002 = wheel_s1002(spacing_m=5e-4)
    path = tmp_path / 'wheel.txt'
    lines = [f'{-y * 1e3:.9f} {-z * 1e3:.9f}' for y, z in zip(s1002.y_m, s1002.z_m, strict=True)]
    path.write_text('# y z in mm, mirrored, z down\n' + '\n'.join(lines) + '\n')
    loaded = load_profile_text_mm(path, kind='wheel', mirror_y=True, z_down=True)
    np.testing.assert_allclose(loaded.y_m, s1002.y_m, atol=1e-12)
    np.testing.assert_allclose(loaded.z_m, s1002.z_m, atol=1e-12)
    assert load_profile(path, kind='wheel').y_m[0] == pytest.approx(-0.06, abs=1e-9)


@pytest.mark.parametrize(
    ('text', 'match'),
    [
        ('0 0\n1 0.1\n2 nan\n3 0.2\n4 0.3\n', r'wheel\.txt:3: point is not finite'),
        ('0 0\n10 0.1\n5 0.2\n30 0.3\n40 0.3\n', r'wheel\.txt:3: profile is not single-valued'),
        ('0 0\n10 0.1\nten 0.2\n30 0.3\n', r'wheel\.txt:3: expected two numbers'),
        ('0 0\n0.01 0\n0.02 0\n0.03 0\n', r'lateral extent .* \(wrong unit\?\)'),
        ('0 0\n1 1\n', 'at least 4 profile points'),
    ],
)
def test_text_loader_names_file_and_line_of_bad_input(
    tmp_path: Path, text: str, match: str
) -> None:
    path = tmp_path / 'wheel.txt'
    path.write_text(text)
    with pytest.raises(ProfileError, match=match):
        load_profile_text_mm(path, kind='wheel')


def test_simpack_loader_and_names_refuse_mismatches(tmp_path: Path) -> None:
    with pytest.raises(ProfileError, match='header type says wheel profile'):
        load_simpack_profile(PRW, kind='rail')
    empty = tmp_path / 'empty.prr'
    empty.write_text('header.begin\n type = 0\nheader.end\n')
    with pytest.raises(ProfileError, match=r'no points between point\.begin and point\.end'):
        load_simpack_profile(empty)
    with pytest.raises(ProfileError, match='neither a built-in name nor a file'):
        load_profile('s1003', kind='wheel')
    with pytest.raises(ProfileError, match='cant_rad applies to rails only'):
        load_profile('s1002', kind='wheel', cant_rad=CANT_1_IN_40)


def test_profile_validation_messages() -> None:
    y = np.linspace(-0.05, 0.05, 11)
    with pytest.raises(ProfileError, match="kind must be 'wheel' or 'rail'"):
        Profile(y_m=y, z_m=y, kind='axle')  # type: ignore[arg-type]
    with pytest.raises(ProfileError, match=r'point 3 is not finite'):
        Profile(y_m=y, z_m=np.where(np.arange(11) == 3, np.nan, y), kind='rail')
    with pytest.raises(ProfileError, match='not single-valued in y: point 5'):
        Profile(y_m=np.where(np.arange(11) == 5, y[4], y), z_m=y, kind='rail')
    assert Profile(y_m=y, z_m=y, kind='rail').y_m.flags.writeable is False
