"""Equivalent conicity: EN 15302 reference cases E1–E9, closed forms for cones and asymmetric
piecewise cones, the flat Δr case, S1002/60E1, and error paths."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim_core.contact.conicity import equivalent_conicity, kinematic_wavelength
from sim_core.contact.geometry import build_contact_geometry
from sim_core.contact.profile_files import load_simpack_profile
from sim_core.contact.profiles import CANT_1_IN_40, rail_60e1, wheel_s1002
from sim_core.errors import ConicityError

DATA = Path(__file__).resolve().parents[1] / 'data' / 'en15302'
# First lateral position [mm] of each dr_ce_E*.dat (0.1 mm grid), from data/README.md.
FIRST_Y_MM = {1: -6.8, 2: -6.8, 3: -6.8, 4: -7.1, 5: -6.8, 6: -6.9, 7: -6.8, 8: -7.1, 9: -6.8}


def en15302_case(number: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(y [m], Δr [m], reference rows) of case E<number>; rows: ŷ mm, tan γe, bounds."""
    lines = (DATA / f'dr_ce_E{number}.dat').read_text().split()
    delta_r_mm = np.array([float(v) for v in lines])
    y_mm = FIRST_Y_MM[number] + 0.1 * np.arange(delta_r_mm.size)
    return y_mm * 1e-3, delta_r_mm * 1e-3, np.loadtxt(DATA / f'ben_E{number}.dat')


def reachable(y: np.ndarray, delta_r: np.ndarray, amplitude_m: float) -> bool:
    try:
        equivalent_conicity(y, delta_r, amplitude_m)
    except ConicityError:
        return False
    return True


@pytest.mark.parametrize('number', range(1, 10))
def test_en15302_reference_cases(number: int) -> None:
    y, delta_r, rows = en15302_case(number)
    ok = np.array([reachable(y, delta_r, a * 1e-3) for a in rows[:, 0]])
    # Every amplitude the Δr range allows is computed; the others are refused, never guessed.
    assert ok[rows[:, 0] <= 5.0].all()
    tan_e = equivalent_conicity(y, delta_r, rows[ok, 0] * 1e-3)
    reference = rows[ok, 1]
    small = rows[ok, 0] <= 6.0
    assert np.max(np.abs(tan_e - reference)[small]) <= 0.008  # measured ≤ 0.0062 (E5)
    assert np.all(tan_e <= rows[ok, 2] + 1e-12)  # inside the standard's tolerance band
    assert np.all(tan_e >= rows[ok, 3] - 1e-12)
    assert np.all(np.abs(tan_e - reference) <= np.maximum(np.minimum(0.05, 0.5 * reference), 0.01))
    with pytest.raises(ConicityError, match='beyond the Δr table'):
        equivalent_conicity(y, delta_r, rows[~ok, 0][0] * 1e-3 if (~ok).any() else 0.02)


def test_cone_gives_its_conicity_and_the_klingel_wavelength() -> None:
    y = np.linspace(-0.01, 0.01, 201)
    gamma = 0.15
    amplitudes = np.array([0.5e-3, 2e-3, 4.9e-3])
    np.testing.assert_allclose(equivalent_conicity(y, 2 * gamma * y, amplitudes), gamma, rtol=1e-8)
    klingel = 2 * math.pi * math.sqrt(0.46 * 0.75 / gamma)
    wavelength = kinematic_wavelength(
        y, 2 * gamma * y, 3e-3, r0_m=0.46, contact_half_distance_m=0.75
    )
    assert float(wavelength) == pytest.approx(klingel, rel=1e-10)


def test_asymmetric_piecewise_cone_is_exact_at_the_turning_points() -> None:
    # Slopes 2γ1 (y < y0) and 2γ2 (y > y0): each half of the oscillation is harmonic, so
    # λ = π sqrt(e r0) (1/sqrt(γ1) + 1/sqrt(γ2)) and tan γe = 4 / (1/sqrt(γ1) + 1/sqrt(γ2))².
    g1, g2, y0 = 0.05, 0.3, 1e-3
    y = np.linspace(-0.01, 0.012, 221)
    delta_r = np.where(y < y0, 2 * g1 * (y - y0), 2 * g2 * (y - y0))
    expected = 4.0 / (1 / math.sqrt(g1) + 1 / math.sqrt(g2)) ** 2
    result = equivalent_conicity(y, delta_r, np.array([1e-3, 3e-3, 5e-3]))
    np.testing.assert_allclose(result, expected, rtol=1e-6)  # measured 5e-8


@settings(max_examples=40, deadline=None)
@given(
    g1=st.floats(0.01, 0.6),
    g2=st.floats(0.01, 0.6),
    node=st.integers(-20, 20),
    amplitude=st.floats(2e-4, 5e-3),
)
def test_piecewise_cone_property(g1: float, g2: float, node: int, amplitude: float) -> None:
    # Any two half-cones joined at a zero y0 on a table point: tan γe is amplitude independent.
    y = np.linspace(-0.015, 0.015, 301)
    y0 = float(y[150 + node])
    delta_r = np.where(y < y0, 2 * g1 * (y - y0), 2 * g2 * (y - y0))
    expected = 4.0 / (1 / math.sqrt(g1) + 1 / math.sqrt(g2)) ** 2
    assert float(equivalent_conicity(y, delta_r, amplitude)) == pytest.approx(expected, rel=1e-5)


def test_flat_delta_r_gives_zero_conicity_inside_the_flat_band() -> None:
    y = np.linspace(-0.008, 0.008, 161)
    delta_r = np.sign(y) * np.maximum(np.abs(y) - 1e-3, 0.0) * 0.3
    assert float(equivalent_conicity(y, delta_r, 0.5e-3)) == 0.0
    assert 0.0 < float(equivalent_conicity(y, delta_r, 3e-3)) < 0.15


def test_s1002_on_60e1_1_in_40_is_about_0_18_at_3_mm() -> None:
    g = build_contact_geometry(wheel_s1002(), rail_60e1(cant_rad=CANT_1_IN_40), y_max_m=6e-3)
    tan_e = float(equivalent_conicity(g.y_m, g.delta_r_m, 3e-3, r0_m=g.nominal_radius_m))
    assert tan_e == pytest.approx(0.18, abs=0.02)  # REFERENCE.md: ≈ 0.18; measured 0.177


def test_bad_input_is_refused_with_a_reason() -> None:
    y = np.linspace(-0.005, 0.005, 11)
    with pytest.raises(ConicityError, match=r'in metres .* \(a table in mm\?\)'):
        equivalent_conicity(y * 1e3, 0.3 * y * 1e3, 1e-3)
    with pytest.raises(ConicityError, match='no zero crossing'):
        equivalent_conicity(y, 0.3 * y + 0.01, 1e-3)
    with pytest.raises(ConicityError, match='strictly increasing'):
        equivalent_conicity(y[::-1], 0.3 * y, 1e-3)
    with pytest.raises(ConicityError, match='amplitude_m must be finite and > 0'):
        equivalent_conicity(y, 0.3 * y, -1e-3)
    with pytest.raises(ConicityError, match='beyond the Δr table'):
        equivalent_conicity(y, 0.3 * y, 6e-3)


def test_manchester_benchmark_profiles_give_the_same_conicity_as_the_built_in_pair() -> None:
    profiles = DATA.parent / 'profiles'
    wheel = load_simpack_profile(profiles / 'MBench_S1002_v3.prw')
    rail = load_simpack_profile(profiles / 'MBench_UIC60_v3.prr')  # already canted 1:40
    files = build_contact_geometry(wheel, rail, y_max_m=6e-3)
    built_in = build_contact_geometry(
        wheel_s1002(), rail_60e1(cant_rad=CANT_1_IN_40), y_max_m=6e-3
    )
    amplitudes = np.array([2e-3, 3e-3, 4e-3])
    from_files = equivalent_conicity(files.y_m, files.delta_r_m, amplitudes)
    ours = equivalent_conicity(built_in.y_m, built_in.delta_r_m, amplitudes)
    np.testing.assert_allclose(from_files, ours, atol=0.015)  # UIC60 vs 60E1: measured 0.008
