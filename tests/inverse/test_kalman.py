"""Augmented-state Kalman filter and RTS smoother: accuracy, calibration, health, invariants."""

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.linalg import solve_discrete_lyapunov

from inverse import EstimatorError, estimate_batch
from inverse.kalman import (
    KalmanEstimator,
    KalmanFilter,
    KalmanParams,
    KalmanResult,
    discretise,
    kalman_batch,
    kalman_smooth,
    nis_consistency,
    predict,
    update,
)
from inverse.metrics import BANDS, VerdictRule, band_metrics, sinusoid_amplitude
from inverse.shaping import german_alignment_variance, shaping_filter, sum_of_cosines
from sim_core import AxleSensor, LinearWheelset, RailGeometry, RunRecord, simulate_run
from vmv import load_scenario
from vmv.scenario import Scenario, scenario_from_flat

NOISE = {'sensor.lateral_noise_std_m': 1e-4, 'sensor.yaw_noise_std_rad': 5e-5}
INNER = slice(200, -200)  # 50 m off each end: run-in and end effects
SKIP = 160  # NIS after the 40 m run-in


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


def params(scenario: Scenario, **changes: Any) -> KalmanParams:
    base = KalmanParams.from_parts(
        vehicle=scenario.vehicle,
        speed_m_s=scenario.run.speed_m_s,
        spacing_m=scenario.estimator_params().spacing_m,
        sensor=scenario.sensor,
    )
    return replace(base, **changes)


@pytest.fixture(scope='module')
def run() -> tuple[Scenario, RunRecord]:
    scenario = scenario_from_flat({'run.distance_m': 1000.0, **NOISE})
    track: Any = GermanTrack(1)  # duck-typed like SinusoidalTrack: sample, level_m
    vertical = scenario.vertical_wheelset()
    return scenario, simulate_run(scenario.run, track, scenario.vehicle, scenario.sensor, vertical)


@pytest.fixture(scope='module')
def smoothed(run: tuple[Scenario, RunRecord]) -> KalmanResult:
    """Conicity estimated jointly, starting from a wrong guess (0.2 for the vehicle's 0.15)."""
    scenario, record = run
    p = params(scenario, vehicle=replace(scenario.vehicle, conicity=0.2))
    return kalman_smooth(p, record.measured[:, 0], record.measured[:, 1])


def test_discretised_shaping_filter_keeps_the_spectrum_variance() -> None:
    F, G = shaping_filter()
    Phi, Q = discretise(F, G[:, None], 0.25)
    stationary = solve_discrete_lyapunov(Phi, Q)
    assert stationary[0, 0] == pytest.approx(german_alignment_variance(), rel=1e-9)
    np.testing.assert_array_equal(Q, Q.T)
    assert np.all(np.linalg.eigvalsh(Q) > 0)


@pytest.mark.parametrize('lateral_bias', [False, True])
def test_fast_step_equals_the_textbook_kernels(lateral_bias: bool) -> None:
    p = KalmanParams(
        vehicle=LinearWheelset(),
        speed_m_s=30.0,
        spacing_m=0.25,
        lateral_noise_std_m=1e-4,
        yaw_noise_std_rad=5e-5,
        estimate_conicity=False,
        estimate_lateral_bias=lateral_bias,
        lateral_bias_walk_m_per_sqrt_m=1e-5,
    )
    f = KalmanFilter(p)
    x, P = f.x.copy(), f.P.copy()
    F, Q = f.J.copy(), f._tables.Q[0]
    H = np.zeros((2, p.dim))
    H[0, 0] = H[1, 1] = H[1, 6] = 1.0  # ψ measured with the yaw bias state
    if lateral_bias:
        H[0, 7] = 1.0  # y measured with the lateral bias state
        assert Q[7, 7] == pytest.approx(1e-10 * 0.25)
    R = np.diag([1e-8, 2.5e-9])
    rng = np.random.default_rng(4)
    for _ in range(50):
        z = rng.normal(0.0, [1e-3, 1e-4])
        f.predict()
        nis = f.update(float(z[0]), float(z[1]))
        x, P = predict(x, P, F, Q)
        x, P, nis_ref = update(x, P, H, R, z)
        np.testing.assert_allclose(f.x, x, rtol=1e-9, atol=1e-15)
        np.testing.assert_allclose(f.P, P, rtol=1e-8, atol=1e-18)
        assert nis == pytest.approx(nis_ref, rel=1e-9)


def test_smoother_beats_raw_and_kinematic_in_every_band(
    run: tuple[Scenario, RunRecord], smoothed: KalmanResult
) -> None:
    scenario, record = run
    spacing = scenario.estimator_params().spacing_m
    y, psi, z = record.measured[:, 0], record.measured[:, 1], record.vertical_measured[:, 0]
    truth = record.rails.alignment_m[INNER]
    rule = VerdictRule()
    for name, band in BANDS.items():
        ours = band_metrics(truth, smoothed.alignment_m[INNER], spacing, band, rule)['nrmse']
        assert ours <= {'D1': 0.35, 'D2': 0.15}.get(name, 0.3)
        for method in ('raw', 'kinematic'):
            baseline, _ = estimate_batch(scenario.estimator_params(method), y, psi, z)
            theirs = band_metrics(truth, baseline[INNER], spacing, band, rule)['nrmse']
            assert ours < theirs


def test_posterior_std_is_calibrated(
    run: tuple[Scenario, RunRecord], smoothed: KalmanResult
) -> None:
    truth = run[1].rails.alignment_m
    for estimate, std in (
        (smoothed.alignment_m, smoothed.alignment_std_m),
        (smoothed.filtered_alignment_m, smoothed.filtered_alignment_std_m),
    ):
        inside = np.mean((np.abs(estimate - truth) <= 2.0 * std)[INNER])
        assert 0.92 <= inside <= 0.98
    # the smoother knows at least as much as the filter
    assert np.all(smoothed.alignment_std_m <= smoothed.filtered_alignment_std_m * (1 + 1e-9))
    assert np.all(np.isnan(smoothed.gauge_m))
    assert np.all(np.isnan(smoothed.gauge_std_m))


def test_conicity_converges_to_the_vehicles(smoothed: KalmanResult) -> None:
    final, std = smoothed.conicity[-1], smoothed.conicity_std[-1]
    assert abs(final - 0.15) < max(3.0 * std, 0.01)
    assert std < 0.01 < 0.05  # started at 0.2 ± 0.05
    assert abs(smoothed.conicity[0] - 0.15) < 0.015  # smoothed back to the start


def test_nis_is_consistent_for_the_right_model_and_flags_a_wrong_conicity(
    run: tuple[Scenario, RunRecord], smoothed: KalmanResult
) -> None:
    scenario, record = run
    right = nis_consistency(smoothed.nis[SKIP:])
    assert right.consistent
    assert 0.93 <= right.fraction_inside <= 0.97
    wrong_model = params(
        scenario, vehicle=replace(scenario.vehicle, conicity=0.3), estimate_conicity=False
    )
    wrong = kalman_smooth(wrong_model, record.measured[:, 0], record.measured[:, 1])
    assert not nis_consistency(wrong.nis[SKIP:]).consistent


def test_streaming_filter_equals_the_batch_forward_pass_and_keeps_covariances_spd(
    run: tuple[Scenario, RunRecord], smoothed: KalmanResult
) -> None:
    scenario, record = run
    p = params(scenario, vehicle=replace(scenario.vehicle, conicity=0.2))
    estimator = KalmanEstimator(p)
    out = []
    worst = math.inf
    for k, (stamp, s, m, z) in enumerate(
        zip(record.stamps_ns, record.s_m, record.measured, record.vertical_measured, strict=True)
    ):
        out += estimator.push(int(stamp), float(s), float(m[0]), float(m[1]), float(z[0]))
        if k % 10 == 0:
            P = estimator.filter.P
            np.testing.assert_array_equal(P, P.T)
            worst = min(
                worst,
                float(np.linalg.eigvalsh(P / np.sqrt(np.outer(P.diagonal(), P.diagonal()))).min()),
            )
    assert worst > 0.0
    assert estimator.flush() == []
    assert [e.stamp_ns for e in out] == record.stamps_ns.tolist()
    np.testing.assert_allclose([e.alignment_m for e in out], smoothed.filtered_alignment_m)
    np.testing.assert_allclose([e.alignment_std_m for e in out], smoothed.filtered_alignment_std_m)
    np.testing.assert_allclose([e.nis for e in out], smoothed.nis)
    assert all(math.isnan(e.gauge_m) and math.isnan(e.gauge_std_m) for e in out)


@pytest.mark.parametrize('lateral_bias', [False, True])
def test_fixed_lag_estimate_equals_the_smoother_on_the_data_so_far(
    run: tuple[Scenario, RunRecord], lateral_bias: bool
) -> None:
    scenario, record = run
    n, lag = 400, 12
    y, psi = record.measured[:n, 0], record.measured[:n, 1]
    p = params(scenario, lag_samples=lag, estimate_lateral_bias=lateral_bias)
    estimator = KalmanEstimator(p)
    assert estimator.delay_m == pytest.approx(lag * p.spacing_m)
    out = []
    for k in range(n):
        out += estimator.push(k, float(record.s_m[k]), float(y[k]), float(psi[k]), 0.0)
        if k == 250:
            assert len(out) == k + 1 - lag
            partial = kalman_smooth(p, y[: k + 1], psi[: k + 1])
            assert out[-1].alignment_m == pytest.approx(partial.alignment_m[k - lag], rel=1e-8)
            std = partial.alignment_std_m[k - lag]
            assert out[-1].alignment_std_m == pytest.approx(std, rel=1e-8)
    out += estimator.flush()
    full = kalman_smooth(p, y, psi)
    np.testing.assert_allclose([e.alignment_m for e in out[-lag:]], full.alignment_m[-lag:])
    assert [e.stamp_ns for e in out] == list(range(n))


def test_gaps_are_bridged_and_bad_samples_rejected(run: tuple[Scenario, RunRecord]) -> None:
    scenario, record = run
    keep = np.r_[0:300, 340:600]  # a 10 m gap
    y, psi, s = record.measured[keep, 0], record.measured[keep, 1], record.s_m[keep]
    result = kalman_smooth(params(scenario), y, psi, s)
    std = result.filtered_alignment_std_m
    assert std[300] > 2.0 * np.median(std[100:300])  # first sample after the gap
    error = np.abs(result.alignment_m - record.rails.alignment_m[keep])[200:]
    assert np.mean(error <= 2.0 * result.alignment_std_m[200:]) > 0.9
    lagged = KalmanEstimator(params(scenario, lag_samples=8))
    stream = []
    for k in range(keep.size):
        stream += lagged.push(int(record.stamps_ns[keep[k]]), float(s[k]), y[k], psi[k], 0.0)
    stream += lagged.flush()
    assert [e.s_m for e in stream] == s.tolist()
    np.testing.assert_allclose([e.alignment_m for e in stream[-8:]], result.alignment_m[-8:])
    estimator = KalmanEstimator(params(scenario))
    estimator.push(0, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(EstimatorError, match='increasing stamp order'):
        estimator.push(0, 0.25, 0.0, 0.0, 0.0)
    with pytest.raises(EstimatorError, match='whole spacings'):
        estimator.push(1, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(EstimatorError, match='whole spacings'):
        estimator.push(1, 0.375, 0.0, 0.0, 0.0)
    with pytest.raises(EstimatorError, match='non-finite'):
        estimator.push(1, 0.25, math.nan, 0.0, 0.0)
    with pytest.raises(EstimatorError, match='equal length'):
        kalman_smooth(params(scenario), y, psi[:-1])


def test_parameters_are_validated_by_name() -> None:
    base = KalmanParams.from_parts(
        vehicle=LinearWheelset(),
        speed_m_s=30.0,
        spacing_m=0.25,
        sensor=scenario_from_flat({}).sensor,
    )
    assert base.lateral_noise_std_m > 0  # a perfect sensor is floored, not divided by zero
    with pytest.raises(EstimatorError, match='speed_m_s must be a finite number > 0'):
        replace(base, speed_m_s=0.0)
    with pytest.raises(EstimatorError, match='lag_samples must be >= 0'):
        replace(base, lag_samples=-1)
    with pytest.raises(EstimatorError, match=r'vehicle.conicity must lie in'):
        replace(base, vehicle=LinearWheelset(conicity=0.9))
    with pytest.raises(EstimatorError, match='at least 10 finite NIS'):
        nis_consistency([1.0, 2.0])


def test_batch_function_parallel_to_the_kinematic_one(run: tuple[Scenario, RunRecord]) -> None:
    scenario, record = run
    n = 300
    alignment, level, std = kalman_batch(
        params(scenario, estimate_conicity=False),
        record.measured[:n, 0],
        record.measured[:n, 1],
        record.vertical_measured[:n, 0],
    )
    assert alignment.shape == level.shape == std.shape == (n,)
    np.testing.assert_array_equal(level, record.vertical_measured[:n, 0])


@pytest.mark.parametrize('wavelength_m', [5.0, 10.0, 30.0])
def test_sinusoids_of_seed_002_with_the_conicity_fixed(wavelength_m: float) -> None:
    """A pure sinusoid does not identify γ (module docstring): fix it, and it is recovered."""
    scenario = scenario_from_flat(
        {
            'run.distance_m': 400.0,
            'track.alignment_wavelength_m': wavelength_m,
            'track.alignment_amplitude_m': 0.002,
            **NOISE,
        }
    )
    record = scenario.simulate()
    p = params(scenario, estimate_conicity=False)
    result = kalman_smooth(p, record.measured[:, 0], record.measured[:, 1])
    keep = slice(None, -200)
    ratio = sinusoid_amplitude(result.alignment_m[keep], record.s_m[keep], wavelength_m) / (
        sinusoid_amplitude(record.rails.alignment_m[keep], record.s_m[keep], wavelength_m)
    )
    assert abs(ratio) == pytest.approx(1.0, abs=0.03)
    assert abs(np.angle(ratio)) < 0.02


def test_nis_flags_a_track_far_outside_the_prior() -> None:
    """A 2 mm sinusoid at 2.5 m is ~100 times the German low spectrum there: NIS says so."""
    scenario = scenario_from_flat(
        {
            'run.distance_m': 300.0,
            'track.alignment_wavelength_m': 2.5,
            'track.alignment_amplitude_m': 0.002,
            **NOISE,
        }
    )
    record = scenario.simulate()
    result = kalman_smooth(
        params(scenario, estimate_conicity=False), record.measured[:, 0], record.measured[:, 1]
    )
    health = nis_consistency(result.nis[SKIP:])
    assert not health.consistent
    assert health.mean > 5.0


def test_sensor_bias_is_absorbed_and_the_yaw_bias_estimated(
    run: tuple[Scenario, RunRecord],
) -> None:
    scenario, record = run
    spacing = scenario.estimator_params().spacing_m
    y, psi = record.measured[:, 0], record.measured[:, 1]
    truth = record.rails.alignment_m[INNER]
    p = params(scenario, estimate_conicity=False)
    yaw_biased = kalman_smooth(p, y, psi + 1e-4)
    bias, std = yaw_biased.yaw_bias_rad[-1], yaw_biased.yaw_bias_std_rad[-1]
    assert abs(bias - 1e-4) < 3.0 * std < 1e-5
    assert nis_consistency(yaw_biased.nis[SKIP:]).consistent
    both = kalman_smooth(p, y + 1e-3, psi + 1e-4)
    assert nis_consistency(both.nis[SKIP:]).consistent
    clean = kalman_smooth(p, y, psi)
    for band in BANDS.values():
        nrmse = [
            band_metrics(truth, r.alignment_m[INNER], spacing, band, VerdictRule())['nrmse']
            for r in (clean, both)
        ]
        assert nrmse[1] == pytest.approx(nrmse[0], rel=0.05)
    unmodelled = kalman_smooth(replace(p, estimate_yaw_bias=False), y + 1e-3, psi)
    assert not nis_consistency(unmodelled.nis[SKIP:]).consistent


def test_from_parts_maps_the_sensor_drift_to_bias_walks() -> None:
    sensor = AxleSensor(
        lateral_drift_m_per_sqrt_s=2e-4,
        lateral_drift_std_m=1e-3,
        lateral_drift_time_s=5.0,
        yaw_drift_rad_per_sqrt_s=1e-5,
    )
    pieces = {'vehicle': LinearWheelset(), 'speed_m_s': 30.0, 'spacing_m': 0.25}
    p = KalmanParams.from_parts(sensor=sensor, **pieces)  # type: ignore[arg-type]
    # eq. (1) of inverse.kalman_model: q_b² = q_0² + (q² + 2σ²/τ)/v, σ_b0² = σ_0² + σ²
    assert p.lateral_bias_walk_m_per_sqrt_m == pytest.approx(
        math.sqrt(1e-14 + (4e-8 + 2e-6 / 5.0) / 30.0)
    )
    assert p.yaw_bias_walk_rad_per_sqrt_m == pytest.approx(math.sqrt(1e-14 + 1e-10 / 30.0))
    assert p.lateral_bias_std_m == pytest.approx(math.hypot(1e-2, 1e-3))
    assert p.estimate_lateral_bias
    assert (p.dim, p.lateral_bias_index) == (9, 7)
    ignored = KalmanParams.from_parts(sensor=sensor, sensor_drift=False, **pieces)  # type: ignore[arg-type]
    assert not ignored.estimate_lateral_bias
    assert ignored.yaw_bias_walk_rad_per_sqrt_m == 1e-7
    plain = KalmanParams.from_parts(sensor=AxleSensor(), **pieces)  # type: ignore[arg-type]
    assert (plain.dim, plain.lateral_bias_index) == (8, None)  # no drift: the filter as before


@pytest.fixture(scope='module')
def drift_runs() -> dict[str, Any]:
    """german_low_30 over 1 km with the sensor of german_low_30_drift and without drift."""
    cases = Path(__file__).resolve().parents[2] / 'config' / 'cases'
    out: dict[str, Any] = {}
    for name in ('german_low_30', 'german_low_30_drift'):
        scenario = load_scenario(cases / f'{name}.yaml')
        scenario = replace(scenario, run=replace(scenario.run, distance_m=1000.0))
        out[name] = (scenario, scenario.simulate())
    return out


def _score(scenario: Scenario, record: RunRecord, **changes: Any) -> dict[str, Any]:
    p = KalmanParams.from_parts(
        vehicle=scenario.vehicle,
        speed_m_s=scenario.run.speed_m_s,
        spacing_m=scenario.estimator_params().spacing_m,
        sensor=scenario.sensor,
        estimate_conicity=False,
        **changes,
    )
    result = kalman_smooth(p, record.measured[:, 0], record.measured[:, 1])
    steady = record.s_m >= 50.0
    truth = record.rails.alignment_m[steady]
    error = result.alignment_m[steady] - truth
    return {
        'result': result,
        'D1': band_metrics(
            truth, result.alignment_m[steady], p.spacing_m, BANDS['D1'], VerdictRule()
        )['nrmse'],
        'D2': band_metrics(
            truth, result.alignment_m[steady], p.spacing_m, BANDS['D2'], VerdictRule()
        )['nrmse'],
        'coverage': float(np.mean(np.abs(error) <= 2 * result.alignment_std_m[steady])),
        'nis': nis_consistency(result.nis[steady]),
    }


def test_the_smoother_copes_with_realistic_drift_when_it_models_it(
    drift_runs: dict[str, Any],
) -> None:
    clean = _score(*drift_runs['german_low_30'])
    scenario, record = drift_runs['german_low_30_drift']
    modelled = _score(scenario, record)
    ignored = _score(scenario, record, sensor_drift=False)
    # measured: no drift D1 0.051, D2 0.008; modelled 0.056, 0.024; ignored 0.161, 0.115
    assert modelled['D1'] <= clean['D1'] + 0.015
    assert modelled['D2'] <= clean['D2'] + 0.025
    assert ignored['D1'] >= 2.5 * modelled['D1']
    assert ignored['D2'] >= 4.0 * modelled['D2']
    # never over-confident with the model (1.00: σ holds the prior's long-wavelength track
    # content, which b_y hides and this track lacks), badly so without it (0.07)
    assert modelled['coverage'] >= 0.95
    assert ignored['coverage'] < 0.3
    assert clean['coverage'] == pytest.approx(0.95, abs=0.04)
    assert modelled['nis'].consistent
    assert not ignored['nis'].consistent
    # the lateral bias state follows the sensor's true drift
    true_drift = scenario.sensor.drift(record.s_m.size, scenario.run.period_ns * 1e-9)[:, 0]
    found = modelled['result'].lateral_bias_m
    steady = record.s_m >= 50.0
    assert np.std((found - true_drift)[steady]) < 0.5 * np.std(true_drift[steady])


def test_odometry_error_changes_labels_not_estimates(drift_runs: dict[str, Any]) -> None:
    scenario, record = drift_runs['german_low_30_drift']
    assert np.all(np.diff(record.odometry_s_m) > 0)
    p = params(scenario, lag_samples=8, estimate_conicity=False)
    n = 400
    streams = []
    for s in (record.s_m, record.odometry_s_m):
        estimator = KalmanEstimator(p)
        out = []
        for k in range(n):
            sample = (float(record.measured[k, 0]), float(record.measured[k, 1]), 0.0)
            out += estimator.push(int(record.stamps_ns[k]), float(s[k]), *sample)
        streams.append(out + estimator.flush())
    true_s, measured_s = streams
    assert [e.alignment_m for e in true_s] == [e.alignment_m for e in measured_s]
    assert [e.stamp_ns for e in measured_s] == record.stamps_ns[:n].tolist()  # truth's clock
    assert [e.s_m for e in measured_s] == record.odometry_s_m[:n].tolist()
