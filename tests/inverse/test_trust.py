"""The trust flag's indicators against closed forms, and its refusals."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from inverse import EstimatorError
from inverse.metrics import BANDS, band_pass
from inverse.shaping import german_alignment_psd, sum_of_cosines
from inverse.trust import (
    TrustRule,
    nis_windows,
    optimal_error_spectrum,
    reference_indicators,
    unexplained_fraction,
    unobservable_fraction,
    window_slices,
)

SPACING = 0.25
N = 4000


def _track() -> np.ndarray:
    return sum_of_cosines(SPACING * np.arange(N), np.random.default_rng(3), shortest_m=2.0)


def _flat_response(gain: float, slope: float) -> np.ndarray:
    H = np.empty((N // 2 + 1, 2), dtype=np.complex128)
    H[:, 0], H[:, 1] = gain, slope
    return H


@pytest.mark.parametrize('scale', [1.0, 0.8, 0.5])
def test_a_scaled_estimate_leaves_the_missing_fraction_unexplained(scale: float) -> None:
    """With H = (g, h) constant, â = c a explains c of the measurement: |1 - c| is left."""
    track = _track()
    response = _flat_response(0.6, 0.02)
    lateral, yaw = 0.6 * track, 0.02 * track
    windows = window_slices(N, SPACING, 200.0)
    fractions = unexplained_fraction(scale * track, lateral, yaw, response, SPACING, windows)
    assert fractions == pytest.approx(abs(1.0 - scale), abs=1e-9)


def _best_error_rms(response: np.ndarray, omega: np.ndarray, noise: tuple[float, float]) -> float:
    prior, information, step = optimal_error_spectrum(response, omega, noise, SPACING)
    return float(np.sqrt(np.sum(prior / (1.0 + prior * information)) * step))


def test_the_best_error_is_the_prior_without_response_and_the_noise_with_a_strong_one() -> None:
    omega = 2.0 * math.pi * np.fft.rfftfreq(40_000, SPACING)  # fine grid for the integral
    shortest, longest = BANDS['D1']
    band = (2.0 * math.pi / longest, 2.0 * math.pi / shortest)
    prior_rms = math.sqrt(quad(german_alignment_psd, *band)[0])
    silent = np.zeros((omega.size, 2), dtype=np.complex128)
    assert _best_error_rms(silent, omega, (1e-4, 1e-5)) == pytest.approx(prior_rms, rel=2e-3)
    # |H|² / N ≫ 1/S_a: the error spectrum is N / |H|² (lateral channel only, H_y = 1)
    strong = np.zeros((omega.size, 2), dtype=np.complex128)
    strong[:, 0] = 1.0
    sigma = 1e-6
    noise_rms = sigma * math.sqrt(SPACING / math.pi * (band[1] - band[0]))
    assert _best_error_rms(strong, omega, (sigma, 1.0)) == pytest.approx(noise_rms, rel=2e-3)


def test_unobservable_fraction_runs_from_one_without_information_to_zero_with_much() -> None:
    track = _track()
    windows = window_slices(N, SPACING, 200.0)
    omega = 2.0 * math.pi * np.fft.rfftfreq(N, SPACING)
    silent = optimal_error_spectrum(_flat_response(0.0, 0.0), omega, (1e-4, 1e-5), SPACING)
    assert unobservable_fraction(track, silent, SPACING, windows) == pytest.approx(1.0)
    clear = optimal_error_spectrum(_flat_response(1.0, 0.1), omega, (1e-7, 1e-8), SPACING)
    assert np.all(unobservable_fraction(track, clear, SPACING, windows) < 0.01)
    # the prior follows the estimate's amplitude: a track 10 times smaller is judged alike
    # where the noise does not matter, and worse where it does
    noisy = optimal_error_spectrum(_flat_response(1.0, 0.1), omega, (1e-4, 1e-5), SPACING)
    large = unobservable_fraction(track, noisy, SPACING, windows)
    small = unobservable_fraction(0.1 * track, noisy, SPACING, windows)
    assert np.all(small > large)


def test_windows_nis_and_the_rule() -> None:
    windows = window_slices(1000, SPACING, 100.0)
    assert [(w.start, w.stop) for w in windows] == [(0, 400), (400, 800)]  # remainder dropped
    nis = np.full(1000, 2.0)
    nis[400:800] = np.nan
    nis[0] = 6.0
    means = nis_windows(nis, windows)
    assert means[0] == pytest.approx(2.01)
    assert math.isnan(means[1])
    rule = TrustRule()
    assert rule.trusted(2.0, 0.1, 0.1)
    assert not rule.trusted(float('nan'), 0.1, 0.1)
    assert not rule.trusted(2.0, 0.6, 0.1)
    assert not rule.trusted(2.0, 0.1, 0.6)
    assert not rule.trusted(3.5, 0.1, 0.1)
    with pytest.raises(EstimatorError, match='holds 40 samples; need at least 64'):
        window_slices(1000, SPACING, 10.0)
    with pytest.raises(EstimatorError, match=r'response must have shape \(2001, 2\)'):
        unexplained_fraction(
            np.zeros(N), np.zeros(N), np.zeros(N), np.zeros((3, 2)), SPACING, windows
        )


@pytest.mark.parametrize('scale', [1.0, 0.7, 0.0])
def test_disagreement_is_the_d1_error_relative_to_the_reference(scale: float) -> None:
    """â = c a against the reference a: the D1 difference is |1 - c| of a's D1 RMS; the spread
    is the posterior std over that RMS, the NIS the window mean."""
    track = _track()
    windows = window_slices(N, SPACING, 200.0)
    std = np.full(N, 1e-4)
    nis = np.full(N, 2.0)
    nis[: N // 2] = 5.0
    disagreement, nis_mean, spread = reference_indicators(
        scale * track, track, std, nis, SPACING, windows
    )
    assert disagreement == pytest.approx(abs(1.0 - scale), abs=0.02)
    band = band_pass(track, SPACING, *BANDS['D1'])
    for window, value in zip(windows, spread, strict=True):
        assert value == pytest.approx(1e-4 / np.sqrt(np.mean(band[window] ** 2)), rel=1e-9)
    assert nis_mean[0] == pytest.approx(5.0)
    assert nis_mean[-1] == pytest.approx(2.0)


def test_the_reference_rule() -> None:
    rule = TrustRule()

    def flag(dis: float, nis: float, spread: float, own: bool, linear: bool = False) -> bool:
        return rule.trusted_by_reference(dis, nis, spread, is_reference=own, linear_trusted=linear)

    assert flag(0.0, 2.0, 0.3, own=True)
    assert not flag(0.0, 2.0, 0.9, own=True)  # a wide posterior
    assert not flag(0.0, 20.0, 0.3, own=True)  # the nonlinear model fails
    assert flag(0.3, 2.0, 0.3, own=False)
    assert not flag(0.9, 2.0, 0.3, own=False, linear=True)  # far from a sound posterior
    assert flag(0.9, 2.0, 0.9, own=False, linear=True)  # unsound: the linear flag decides
    assert not flag(0.3, 20.0, 0.3, own=False)
    assert not flag(math.nan, 2.0, 0.3, own=False)
    with pytest.raises(EstimatorError, match='equal length'):
        reference_indicators(np.zeros(10), np.zeros(9), np.zeros(10), np.zeros(10), 0.25, [])
