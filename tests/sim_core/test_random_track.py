"""Random tracks by sum of cosines: variance vs ∫S dΩ, Welch spectrum, seeds, grids, errors."""

import itertools
import math

import numpy as np
import pytest
from scipy.signal import welch

from sim_core.errors import ParameterError
from sim_core.track.random_track import CosineSum, RandomTrack, filtered_white_noise, run_in_window
from sim_core.track.sinusoidal import SinusoidalTrack
from sim_core.track.spectra import COMPONENTS, spectrum

SHORT, LONG = 2.0, 200.0
BAND = (2 * math.pi / LONG, 2 * math.pi / SHORT)


@pytest.mark.parametrize(
    ('family', 'level'), [('german', 'low'), ('german', 'high'), ('fra', '5')]
)
def test_component_variance_equals_the_spectrum_integral(family: str, level: str) -> None:
    """Σ a_k²/2 = ∫ S dΩ: a = √(S ΔΩ) instead of √(2 S ΔΩ) would give a ratio of 0.5."""
    track = RandomTrack(spectrum=family, level=level, seed=3, shortest_wavelength_m=SHORT,
                        longest_wavelength_m=LONG)  # fmt: skip
    for component in ('alignment', 'level', 'gauge'):
        target = track.spectrum_of(component).variance_m2(*BAND)
        if target == 0.0:  # FRA has no gauge spectrum
            assert track.cosine_sum(component).variance_m2 == 0.0
            continue
        assert track.cosine_sum(component).variance_m2 / target == pytest.approx(1.0, abs=0.01)


def test_sample_variance_of_long_records_within_sampling_error() -> None:
    s = np.arange(0.0, 40_000.0, 1.0)
    ratios = []
    for seed in range(3):
        track = RandomTrack(seed=seed, shortest_wavelength_m=SHORT, longest_wavelength_m=LONG,
                            components=300, run_in_m=0.0)  # fmt: skip
        for component in COMPONENTS:
            values = getattr(track, f'{component}_m')(s)
            ratios.append(np.mean(values**2) / track.spectrum_of(component).variance_m2(*BAND))
    # 40 km hold 200 independent 200 m wavelengths: each ratio is within about ±10 %
    assert np.all(np.abs(np.array(ratios) - 1.0) < 0.12), ratios
    assert np.mean(ratios) == pytest.approx(1.0, abs=0.05)


def test_welch_spectrum_of_a_synthesised_track_matches_the_psd() -> None:
    h = 0.5
    s = np.arange(0.0, 40_000.0, h)
    track = RandomTrack(seed=11, shortest_wavelength_m=SHORT, longest_wavelength_m=LONG,
                        components=400, run_in_m=0.0)  # fmt: skip
    f, pxx = welch(track.alignment_m(s), fs=1.0 / h, nperseg=4096)  # per cycle/m
    omega, s_omega = 2 * math.pi * f, pxx / (2 * math.pi)  # S_Ω = S_f / 2π
    psd = spectrum('german', 'low', 'alignment').psd(omega)
    edges = 2 * math.pi / np.array([100.0, 50.0, 25.0, 12.0, 6.0, 3.0])
    for low, high in itertools.pairwise(edges):
        inside = (omega >= low) & (omega < high)
        ratio = np.sum(s_omega[inside]) / np.sum(psd[inside])
        assert ratio == pytest.approx(1.0, abs=0.15), (low, high, ratio)


def test_deterministic_for_a_seed_and_independent_of_the_grid() -> None:
    coarse = np.arange(0.0, 2000.0, 1.0)
    fine = np.arange(0.0, 2000.0, 0.25)
    a, b = RandomTrack(seed=7), RandomTrack(seed=7)
    np.testing.assert_array_equal(a.alignment_m(coarse), b.alignment_m(coarse))
    np.testing.assert_allclose(a.gauge_m(fine)[::4], a.gauge_m(coarse), rtol=0, atol=1e-15)
    scattered = np.array([3.3, 1777.7, 12.25, 999.0])
    one_by_one = [float(a.level_m(x)) for x in scattered]
    np.testing.assert_allclose(a.level_m(scattered), one_by_one, rtol=0, atol=1e-15)
    assert not np.allclose(a.alignment_m(coarse), RandomTrack(seed=8).alignment_m(coarse))


def test_interface_of_sinusoidal_track_with_run_in_and_scales() -> None:
    s = np.linspace(0.0, 200.0, 801)
    track = RandomTrack(seed=1, run_in_m=40.0, gauge_scale=0.0, level_scale=2.0)
    np.testing.assert_allclose(track.window(s), SinusoidalTrack(run_in_m=40.0).window(s))
    geometry = track.sample(s)
    assert geometry.alignment_m[0] == 0.0
    assert np.all(geometry.gauge_m == 0.0)
    np.testing.assert_allclose(geometry.left_m - geometry.right_m, geometry.gauge_m)
    doubled = RandomTrack(seed=1, run_in_m=40.0).level_m(s) * 2.0
    np.testing.assert_allclose(geometry.level_m, doubled, rtol=1e-13, atol=1e-18)
    assert np.std(geometry.alignment_m[s > 40]) == pytest.approx(2.8e-3, rel=0.6)  # mm scale
    fra = RandomTrack(spectrum='fra', level='6')
    assert np.all(fra.gauge_m(s) == 0.0)


def test_cosine_sum_jitter_and_phases_are_drawn_from_the_generator() -> None:
    rng = np.random.default_rng(0)
    spec = spectrum('german', 'high', 'level')
    a = CosineSum.from_spectrum(spec, omega_min_rad_m=0.1, omega_max_rad_m=3.0, components=50,
                                rng=rng)  # fmt: skip
    edges = np.geomspace(0.1, 3.0, 51)
    assert np.all((a.omega_rad_m >= edges[:-1]) & (a.omega_rad_m <= edges[1:]))
    assert np.all((a.phase_rad >= 0.0) & (a.phase_rad < 2 * math.pi))
    assert not a.omega_rad_m.flags.writeable
    np.testing.assert_allclose(run_in_window([0.0, 5.0, 20.0], 10.0), [0.0, 0.5, 1.0], atol=1e-15)


def test_filtered_white_noise_has_the_german_variance() -> None:
    spec = spectrum('german', 'low', 'alignment')
    a, wr, wc, _ = spec.german_parameters
    closed = math.pi * a * wc / (2 * wr * (wr + wc))
    y = filtered_white_noise(spec, spacing_m=2.0, samples=100_000, rng=np.random.default_rng(5))
    # 200 km hold about 2000 correlation lengths 1/Ω_r: ±6 %
    assert np.var(y) / closed == pytest.approx(1.0, abs=0.08)
    with pytest.raises(ParameterError, match='German alignment and level'):
        filtered_white_noise(spectrum('german', 'low', 'gauge'), spacing_m=1.0, samples=10,
                             rng=np.random.default_rng(0))  # fmt: skip


@pytest.mark.parametrize(
    ('kwargs', 'match'),
    [
        ({'seed': -1}, 'seed must be an integer >= 0'),
        ({'seed': 1.5}, 'seed must be an integer >= 0'),
        ({'spectrum': 'pink'}, "spectrum must be 'german' or 'fra'"),
        ({'level': 'medium'}, 'level of the german spectrum'),
        ({'shortest_wavelength_m': 50.0, 'longest_wavelength_m': 20.0}, 'must exceed shortest'),
        ({'shortest_wavelength_m': 0.0}, 'shortest_wavelength_m must be > 0'),
        ({'components': 5}, 'components must be in 10..100000'),
        ({'gauge_scale': -1.0}, 'gauge_scale must be >= 0'),
        ({'run_in_m': float('nan')}, 'run_in_m must be finite'),
    ],
)
def test_bad_random_tracks_are_refused(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        RandomTrack(**kwargs)  # type: ignore[arg-type]
