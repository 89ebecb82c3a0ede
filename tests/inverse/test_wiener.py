"""Wiener deconvolution with the linear wheelset: beats the baselines, honest std, clear errors."""

import dataclasses
import math
from typing import Any

import numpy as np
import pytest

from inverse import EstimatorError, estimate_batch
from inverse.fir import apply_centred
from inverse.metrics import BANDS, VerdictRule, band_metrics, sinusoid_amplitude
from inverse.shaping import (
    german_alignment_psd,
    german_alignment_variance,
    shaping_filter,
    sum_of_cosines,
)
from inverse.wiener import WienerParams, deconvolve, transfer_functions, wiener_batch
from sim_core import LinearWheelset, RailGeometry, RunRecord, simulate_run
from vmv.scenario import Scenario, scenario_from_flat

NOISE = {'sensor.lateral_noise_std_m': 1e-4, 'sensor.yaw_noise_std_rad': 5e-5}
INNER = slice(200, -200)  # 50 m off each end: run-in and end effects


class GermanTrack:
    """Random alignment of the German low spectrum with the run-in of SinusoidalTrack (40 m)."""

    def __init__(self, seed: int) -> None:
        self.seed = seed

    def sample(self, s_m: np.ndarray) -> RailGeometry:
        ramp = 0.5 * (1.0 - np.cos(math.pi * np.clip(s_m / 40.0, 0.0, 1.0)))
        alignment = ramp * sum_of_cosines(s_m, np.random.default_rng(self.seed))
        zero = np.zeros_like(s_m)
        return RailGeometry(alignment_m=alignment, gauge_m=zero, level_m=zero)

    def level_m(self, s_m: np.ndarray) -> np.ndarray:
        return np.zeros_like(s_m)


def german_run(seed: int = 1) -> tuple[Scenario, RunRecord]:
    scenario = scenario_from_flat({'run.distance_m': 1000.0, **NOISE})
    track: Any = GermanTrack(seed)  # duck-typed like SinusoidalTrack: sample, level_m
    vertical = scenario.vertical_wheelset()
    run = simulate_run(scenario.run, track, scenario.vehicle, scenario.sensor, vertical)
    return scenario, run


def params(scenario: Scenario, prior: str = 'empirical') -> WienerParams:
    return WienerParams.from_parts(
        vehicle=scenario.vehicle,
        speed_m_s=scenario.run.speed_m_s,
        spacing_m=scenario.estimator_params().spacing_m,
        sensor=scenario.sensor,
        prior=prior,  # type: ignore[arg-type]
    )


@pytest.fixture(scope='module')
def run() -> tuple[Scenario, RunRecord]:
    return german_run()


def test_transfer_functions_match_the_wheelset_frequency_response() -> None:
    vehicle = LinearWheelset()
    wavelengths = np.array([2.5, 5.0, 9.0, 30.0, 200.0])
    H = transfer_functions(vehicle, 30.0, 2 * math.pi / wavelengths)
    for row, wavelength in zip(H, wavelengths, strict=True):
        np.testing.assert_allclose(row, vehicle.frequency_response(30.0, wavelength)[:2])


def test_german_spectrum_variance_and_its_shaping_filter() -> None:
    from scipy.integrate import quad
    from scipy.linalg import solve_continuous_lyapunov

    variance, _ = quad(lambda w: float(german_alignment_psd(w)), 0.0, np.inf, limit=200)
    assert german_alignment_variance() == pytest.approx(variance, rel=1e-6)
    F, G = shaping_filter()
    stationary = solve_continuous_lyapunov(F, -np.outer(G, G))
    assert stationary[0, 0] == pytest.approx(variance, rel=1e-9)
    s = 0.25 * np.arange(40_000)
    rng = np.random.default_rng(3)
    sample = sum_of_cosines(s, rng, longest_m=50.0, shortest_m=3.0, bins=200)
    band, _ = quad(lambda w: float(german_alignment_psd(w)), 2 * math.pi / 50, 2 * math.pi / 3)
    assert np.var(sample) == pytest.approx(band, rel=0.1)


@pytest.mark.parametrize('prior', ['empirical', 'german'])
def test_wiener_beats_raw_and_kinematic_in_every_band(
    run: tuple[Scenario, RunRecord], prior: str
) -> None:
    scenario, record = run
    spacing = scenario.estimator_params().spacing_m
    y, psi, z = record.measured[:, 0], record.measured[:, 1], record.vertical_measured[:, 0]
    truth = record.rails.alignment_m[INNER]
    wiener, level, std = wiener_batch(params(scenario, prior), y, psi, z)
    assert level.shape == wiener.shape == std.shape == y.shape
    for band in BANDS.values():
        ours = band_metrics(truth, wiener[INNER], spacing, band, VerdictRule())['nrmse']
        assert ours < 0.2
        for method in ('raw', 'kinematic'):
            baseline, _ = estimate_batch(scenario.estimator_params(method), y, psi, z)
            theirs = band_metrics(truth, baseline[INNER], spacing, band, VerdictRule())['nrmse']
            assert ours < theirs


def test_posterior_std_is_calibrated_with_the_true_prior(run: tuple[Scenario, RunRecord]) -> None:
    scenario, record = run
    p = params(scenario, 'german')
    result = deconvolve(p, record.measured[:, 0], record.measured[:, 1])
    h, _ = p.design().kernels()
    error = (result.alignment_m - apply_centred(h, record.rails.alignment_m))[INNER]
    inside = float(np.mean(np.abs(error) <= 2.0 * result.alignment_std_m[INNER]))
    assert 0.9 <= inside <= 0.99
    assert np.all(np.isnan(result.gauge_m))


@pytest.mark.parametrize('wavelength_m', [5.0, 10.0, 30.0])
def test_sinusoids_of_seed_002_are_recovered_in_amplitude_and_phase(wavelength_m: float) -> None:
    scenario = scenario_from_flat(
        {
            'run.distance_m': 400.0,
            'track.alignment_wavelength_m': wavelength_m,
            'track.alignment_amplitude_m': 0.002,
            **NOISE,
        }
    )
    record = scenario.simulate()
    result = deconvolve(params(scenario), record.measured[:, 0], record.measured[:, 1])
    keep = slice(None, -200)
    ratio = sinusoid_amplitude(result.alignment_m[keep], record.s_m[keep], wavelength_m) / (
        sinusoid_amplitude(record.rails.alignment_m[keep], record.s_m[keep], wavelength_m)
    )
    assert abs(ratio) == pytest.approx(1.0, abs=0.02)
    assert abs(np.angle(ratio)) < 0.02


def test_bad_input_and_parameters_are_rejected_by_name() -> None:
    p = params(scenario_from_flat(NOISE))
    with pytest.raises(EstimatorError, match='equal length'):
        deconvolve(p, np.zeros(100), np.zeros(99))
    with pytest.raises(EstimatorError, match='finite'):
        deconvolve(p, np.full(100, np.nan), np.zeros(100))
    with pytest.raises(EstimatorError, match='at least 64'):
        deconvolve(p, np.zeros(10), np.zeros(10))
    with pytest.raises(EstimatorError, match="prior must be 'empirical' or 'german'"):
        WienerParams(
            vehicle=LinearWheelset(),
            speed_m_s=30.0,
            spacing_m=0.25,
            lateral_noise_std_m=1e-4,
            yaw_noise_std_rad=1e-5,
            prior='flat',  # type: ignore[arg-type]
        )
    with pytest.raises(EstimatorError, match='speed_m_s must be a finite number > 0'):
        WienerParams(
            vehicle=LinearWheelset(),
            speed_m_s=0.0,
            spacing_m=0.25,
            lateral_noise_std_m=1e-4,
            yaw_noise_std_rad=1e-5,
        )


def test_a_perfect_sensor_is_floored_not_divided_by_zero() -> None:
    scenario = scenario_from_flat({'run.distance_m': 200.0})
    record = scenario.simulate()
    result = deconvolve(params(scenario), record.measured[:, 0], record.measured[:, 1])
    assert np.all(np.isfinite(result.alignment_m))
    error = (result.alignment_m - record.rails.alignment_m)[INNER]
    assert np.sqrt(np.mean(error**2)) < 0.02 * np.sqrt(np.mean(record.rails.alignment_m**2))


class _Response:
    """A linear vehicle given only by its transfer functions (here: the linear wheelset's)."""

    def __init__(self, vehicle: LinearWheelset, shape_error: bool = False) -> None:
        self.vehicle, self.shape_error = vehicle, shape_error

    def alignment_response(self, speed_m_s: float, omega_rad_m: Any) -> np.ndarray:
        H = transfer_functions(self.vehicle, speed_m_s, omega_rad_m)
        return H[:, :1] if self.shape_error else H


def test_any_linear_model_by_its_transfer_functions(run: tuple[Scenario, RunRecord]) -> None:
    scenario, record = run
    y, psi = record.measured[:, 0], record.measured[:, 1]
    reference = deconvolve(params(scenario), y, psi)
    other = dataclasses.replace(params(scenario), vehicle=_Response(scenario.vehicle))
    result = deconvolve(other, y, psi)
    np.testing.assert_array_equal(result.alignment_m, reference.alignment_m)
    np.testing.assert_array_equal(result.alignment_std_m, reference.alignment_std_m)
    broken = dataclasses.replace(params(scenario), vehicle=_Response(scenario.vehicle, True))
    with pytest.raises(EstimatorError, match='alignment_response must return finite values'):
        deconvolve(broken, y, psi)
    with pytest.raises(EstimatorError, match='vehicle must be a LinearWheelset or have'):
        dataclasses.replace(params(scenario), vehicle=object())  # type: ignore[arg-type]
