"""Steady-state Kalman/RTS on a full linear state space: the wheelset filter's twin, calibration,
the half car's two wheelsets, refusals, and the extra sensors: the axle box's lateral
acceleration on the linear wheelset (whose model is exact) and the bogie frame's yaw rate on the
half car in its linear range."""

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from inverse import EstimatorError
from inverse.builtin import track_input_vehicle
from inverse.kalman import KalmanParams, kalman_smooth
from inverse.kalman_state_space import (
    StateSpaceKalmanParams,
    state_space_smooth,
)
from inverse.metrics import band_pass, sinusoid_amplitude
from inverse.shaping import sum_of_cosines
from sim_core import RailGeometry, RunRecord, simulate_run
from vmv.estimators import batch_estimate, estimator_context
from vmv.scenario import Scenario, load_scenario, scenario_from_flat

NOISE = {'sensor.lateral_noise_std_m': 1e-4, 'sensor.yaw_noise_std_rad': 5e-5}
INNER = slice(400, -200)  # 100 m after the start (the steady gain's transient), 50 m off the end
TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
REPO = Path(__file__).resolve().parents[2]
ACCELERATION = 'axlebox_lateral_acceleration'


class GermanTrack:
    """Random alignment of the German low spectrum, scaled, with a 40 m run-in."""

    def __init__(self, seed: int, scale: float = 1.0) -> None:
        self.seed, self.scale = seed, scale

    def sample(self, s_m: np.ndarray) -> RailGeometry:
        ramp = 0.5 * (1.0 - np.cos(math.pi * np.clip(s_m / 40.0, 0.0, 1.0)))
        alignment = self.scale * ramp * sum_of_cosines(s_m, np.random.default_rng(self.seed))
        zero = np.zeros_like(s_m)
        return RailGeometry(alignment_m=alignment, gauge_m=zero, level_m=zero)

    def level_m(self, s_m: np.ndarray) -> np.ndarray:
        return np.zeros_like(s_m)


@pytest.fixture(scope='module')
def wheelset_run() -> tuple[Scenario, RunRecord]:
    scenario = scenario_from_flat({'run.distance_m': 1000.0, **NOISE})
    track: Any = GermanTrack(1)
    vertical = scenario.vertical_wheelset()
    return scenario, simulate_run(scenario.run, track, scenario.vehicle, scenario.sensor, vertical)


def _params(scenario: Scenario, **changes: Any) -> StateSpaceKalmanParams:
    base = StateSpaceKalmanParams.from_parts(
        vehicle=track_input_vehicle(estimator_context(scenario)),
        spacing_m=scenario.estimator_params().spacing_m,
        sensor=scenario.sensor,
    )
    return replace(base, **changes)


def test_on_the_linear_wheelset_it_is_the_distance_domain_filter_in_time(
    wheelset_run: tuple[Scenario, RunRecord],
) -> None:
    """Same model, other formulation: the time-domain steady smoother and the distance-domain
    RTS smoother of inverse.kalman (conicity fixed, its model noise negligible) agree."""
    scenario, record = wheelset_run
    y, psi = record.measured[:, 0], record.measured[:, 1]
    full = state_space_smooth(_params(scenario, model_noise_m_sqrt_s=1e-12), y, psi)
    reference = kalman_smooth(
        replace(
            KalmanParams.from_parts(
                vehicle=scenario.vehicle,
                speed_m_s=scenario.run.speed_m_s,
                spacing_m=scenario.estimator_params().spacing_m,
                sensor=scenario.sensor,
                estimate_conicity=False,
            ),
            model_noise_per_sqrt_m=1e-12,
        ),
        y,
        psi,
    )
    truth = record.rails.alignment_m
    scale = np.std(truth[INNER])
    difference = full.alignment_m[INNER] - reference.alignment_m[INNER]
    assert np.max(np.abs(difference)) < 0.02 * scale
    steady_std = reference.alignment_std_m[INNER]
    assert np.median(full.alignment_std_m[INNER]) == pytest.approx(np.median(steady_std), rel=0.02)


def test_posterior_is_calibrated_and_the_nis_consistent(
    wheelset_run: tuple[Scenario, RunRecord],
) -> None:
    scenario, record = wheelset_run
    result = state_space_smooth(_params(scenario), record.measured[:, 0], record.measured[:, 1])
    error = result.alignment_m[INNER] - record.rails.alignment_m[INNER]
    coverage = np.mean(np.abs(error) <= 2.0 * result.alignment_std_m[INNER])
    assert 0.9 <= coverage <= 1.0
    assert np.mean(result.nis[INNER]) == pytest.approx(2.0, rel=0.15)  # χ²(2): mean 2
    nrmse = np.sqrt(np.mean(error**2)) / np.std(record.rails.alignment_m[INNER])
    assert nrmse < 0.1


@pytest.fixture(scope='module')
def half_car_scenario() -> Scenario:
    file = Path(__file__).resolve().parents[2] / 'config/cases/true_christiansen_pipeline.yaml'
    base = load_scenario(file)
    flat = {**base.flat(), 'half_car_contact_table': str(TABLE)}
    # the textbook shear modulus: the measured figures below are for that vehicle
    flat.update(
        {
            'run.distance_m': 700.0,
            'track.alignment_amplitude_m': 1e-4,
            'half_car.shear_modulus_pa': 8.1e10,
        }
    )
    return scenario_from_flat(flat)


@pytest.mark.slow
@pytest.mark.parametrize('wavelength_m', [5.0, 20.0])
def test_half_car_sinusoid_in_the_linear_range_is_recovered(
    half_car_scenario: Scenario, wavelength_m: float
) -> None:
    """Against the nonlinear half car's own simulation at 0.1 mm: amplitude within 3 %, closer
    than the Kalman filter on the equivalent single wheelset."""
    scenario = scenario_from_flat(
        {**half_car_scenario.flat(), 'track.alignment_wavelength_m': wavelength_m}
    )
    record = scenario.simulate()
    y, psi = record.measured[:, 0], record.measured[:, 1]
    estimate = batch_estimate(scenario, 'kalman_full', y, psi, np.zeros_like(y))
    s = scenario.estimator_params().spacing_m * np.arange(y.size)
    window = slice(y.size // 3, -100)
    amplitude = abs(sinusoid_amplitude(estimate.alignment_m[window], s[window], wavelength_m))
    assert amplitude == pytest.approx(1e-4, rel=0.03)
    reduced = batch_estimate(scenario, 'kalman_rts', y, psi, np.zeros_like(y))
    reduced_amplitude = abs(
        sinusoid_amplitude(reduced.alignment_m[window], s[window], wavelength_m)
    )
    # measured: 5 m 0.987 against 1.04, 20 m 1.027 against 2.57 (×1e-4 m)
    assert abs(reduced_amplitude / 1e-4 - 1.0) > abs(amplitude / 1e-4 - 1.0)


def test_refusals_name_the_problem(half_car_scenario: Scenario) -> None:
    vehicle = track_input_vehicle(estimator_context(half_car_scenario))
    with pytest.raises(EstimatorError, match='unstable at 30 m/s'):
        replace(vehicle, state_matrix=vehicle.state_matrix + 50.0 * np.eye(30))
    with pytest.raises(EstimatorError, match=r'lead_input must be finite with shape \(30,\)'):
        replace(vehicle, lead_input=np.zeros(4))
    params = _params(half_car_scenario)
    with pytest.raises(EstimatorError, match='at least one spacing'):
        replace(params, spacing_m=3.0)
    with pytest.raises(EstimatorError, match='finite'):
        state_space_smooth(params, np.array([0.0, math.nan, 0.0]), np.zeros(3))


def _nrmse(estimate: np.ndarray, truth: np.ndarray, keep: Any = INNER) -> float:
    """D1 NRMSE (3–25 m) of an estimate on the 0.25 m grid over the samples ``keep``."""
    error = band_pass(estimate - truth, 0.25, 3.0, 25.0)[keep]
    return float(np.sqrt(np.mean(error**2)) / np.std(band_pass(truth, 0.25, 3.0, 25.0)[keep]))


def test_an_exact_accelerometer_on_the_linear_wheelset_helps_and_noise_does_not_hurt() -> None:
    """Measured: D1 NRMSE 0.052 with y, ψ only, 0.023 with a perfect accelerometer, 0.034 with
    0.05 m/s² of noise; the NIS (of y and ψ) stays a χ²(2)'s."""
    flat = {
        'run.distance_m': 1000.0,
        'sensor.lateral_noise_std_m': 1e-4,
        'sensor.yaw_noise_std_rad': 5e-5,
        'sensor.axlebox_lateral_acceleration': True,
    }
    scenario = scenario_from_flat(flat)
    record = simulate_run(
        scenario.run, GermanTrack(1), scenario.vehicle, scenario.sensor,
        scenario.vertical_wheelset(),
    )  # fmt: skip
    y, psi, z = record.measured[:, 0], record.measured[:, 1], record.vertical_measured[:, 0]
    truth = record.rails.alignment_m
    base = batch_estimate(scenario, 'kalman_full', y, psi, z)
    perfect = batch_estimate(
        scenario, 'kalman_full', y, psi, z, {ACCELERATION: record.extra_states[:, 1]}
    )
    noisy_scenario = scenario_from_flat(
        {**flat, 'sensor.axlebox_lateral_acceleration_noise_std_m_s2': 0.05}
    )
    noisy_values = noisy_scenario.sensor.measure_extra(record.extra_states)[:, 1]
    noisy = batch_estimate(noisy_scenario, 'kalman_full', y, psi, z, {ACCELERATION: noisy_values})
    base_error = _nrmse(base.alignment_m, truth)
    assert _nrmse(perfect.alignment_m, truth) < 0.6 * base_error
    assert _nrmse(noisy.alignment_m, truth) <= base_error
    assert perfect.nis is not None
    assert np.mean(perfect.nis[INNER]) == pytest.approx(2.0, rel=0.15)
    # an estimator without extra sensors ignores them
    kalman = batch_estimate(scenario, 'kalman_rts', y, psi, z)
    again = batch_estimate(scenario, 'kalman_rts', y, psi, z, {ACCELERATION: noisy_values})
    np.testing.assert_array_equal(kalman.alignment_m, again.alignment_m)


@pytest.mark.slow
def test_a_perfect_frame_gyro_helps_the_half_car_in_its_linear_range() -> None:
    """The DTU-table half car on a tenth of the German-low track (about 0.07 mm RMS, where its
    linearisation holds and the lateral noise of 0.1 mm hides most of the motion): measured D1
    NRMSE 1.42 from y, ψ, 0.17 with a noise-free frame yaw rate, 1.31 with 1e-3 rad/s of noise."""
    base = load_scenario(REPO / 'config/cases/german_low_30_half_car_sensors.yaml')
    flat = {**base.flat(), 'random_track.alignment_scale': 0.1, 'run.distance_m': 1200.0}
    scenario = scenario_from_flat({**flat, 'sensor.frame_yaw_rate_noise_std_rad_s': 0.0})
    record = scenario.simulate()
    y, psi, z = record.measured[:, 0], record.measured[:, 1], record.vertical_measured[:, 0]
    truth = record.rails.alignment_m
    keep = slice(800, -200)  # after the 50 m run-in and 150 m of filter start
    plain = batch_estimate(scenario, 'kalman_full', y, psi, z)
    gyro = batch_estimate(
        scenario, 'kalman_full', y, psi, z, {'frame_yaw_rate': record.extra_states[:, 0]}
    )
    noisy_scenario = scenario_from_flat(flat)
    noisy_gyro = noisy_scenario.sensor.measure_extra(record.extra_states)[:, 0]
    with_noise = batch_estimate(
        noisy_scenario, 'kalman_full', y, psi, z, {'frame_yaw_rate': noisy_gyro}
    )
    base_error = _nrmse(plain.alignment_m, truth, keep)
    assert _nrmse(gyro.alignment_m, truth, keep) < 0.3 * base_error
    assert _nrmse(with_noise.alignment_m, truth, keep) <= base_error


def test_a_sensor_the_model_cannot_predict_is_refused() -> None:
    scenario = scenario_from_flat({})
    with pytest.raises(EstimatorError, match='cannot predict the extra sensor frame_yaw_rate'):
        StateSpaceKalmanParams.from_parts(
            vehicle=track_input_vehicle(estimator_context(scenario)),
            spacing_m=0.25,
            sensor=scenario.sensor,
            extra_sensors=('frame_yaw_rate',),
        )
    with pytest.raises(EstimatorError, match='measured axlebox_lateral_acceleration must be'):
        batch_estimate(
            scenario, 'kalman_full', np.zeros(100), np.zeros(100), np.zeros(100),
            {ACCELERATION: np.full(100, np.nan)},
        )  # fmt: skip
