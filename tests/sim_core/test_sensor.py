"""Sensor drift (random walk, Gauss–Markov) and odometry error against their closed forms."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from sim_core import AxleSensor, ParameterError
from sim_core.sensor import gauss_markov, random_walk
from vmv import load_scenario
from vmv.messages import step_records
from vmv.scenario import SCHEMA

REPO = Path(__file__).resolve().parents[2]
T = 1.0 / 120.0  # the sample period of 0.25 m at 30 m/s [s]


def test_random_walk_variance_grows_linearly_in_time() -> None:
    q, n, realisations = 2e-4, 400, 4000
    r = random_walk(np.random.default_rng(1).standard_normal((realisations, n)), T, q)
    assert np.all(r[:, 0] == 0.0)
    k = np.array([50, 100, 200, 399])
    var = r[:, k].var(axis=0)
    # the sample variance of N normals has relative std √(2/N) = 2.2 %: allow 4 of them
    np.testing.assert_allclose(var, q**2 * k * T, rtol=4 * math.sqrt(2 / realisations))
    # independent increments: the walk at 100 and at 200 samples correlate as √(100/200)
    rho = np.corrcoef(r[:, 100], r[:, 200])[0, 1]
    assert rho == pytest.approx(math.sqrt(0.5), abs=0.03)


def test_gauss_markov_is_stationary_with_exponential_autocorrelation() -> None:
    std, tau, n, realisations = 1e-3, 20 * T, 300, 4000
    g = gauss_markov(np.random.default_rng(2).standard_normal((realisations, n)), T, std, tau)
    tolerance = 4 * math.sqrt(2 / realisations)
    np.testing.assert_allclose(g[:, [0, 50, 299]].var(axis=0), std**2, rtol=tolerance)
    for lag in (5, 20, 60):
        rho = np.mean(g[:, 100] * g[:, 100 + lag]) / std**2
        assert rho == pytest.approx(math.exp(-lag * T / tau), abs=0.05), lag


def test_sensor_drift_has_the_configured_statistics_and_its_own_stream() -> None:
    base = AxleSensor(lateral_noise_std_m=1e-4, yaw_noise_std_rad=5e-5, seed=4)
    sensor = dataclasses.replace(
        base,
        lateral_drift_m_per_sqrt_s=2e-4,
        yaw_drift_std_rad=3e-5,
        yaw_drift_time_s=0.5,
    )
    n = 200_000
    zeros = np.zeros((n, 4))
    measured, _ = sensor.measure(zeros, np.zeros((n, 2)), step_s=T)
    clean, _ = base.measure(zeros, np.zeros((n, 2)))
    drift = measured[:, :2] - clean[:, :2]  # the white noise is unchanged by the drift
    np.testing.assert_allclose(drift, sensor.drift(n, T), rtol=1e-12, atol=1e-18)
    # lateral: a random walk, white increments of variance q² T
    increments = np.diff(drift[:, 0])
    assert increments.std() == pytest.approx(2e-4 * math.sqrt(T), rel=0.01)
    assert abs(np.corrcoef(increments[:-1], increments[1:])[0, 1]) < 0.01
    # yaw: a Gauss–Markov process of std σ; one long record has n T/(2τ) = 1667 dof
    assert drift[:, 1].std() == pytest.approx(3e-5, rel=0.08)
    lag = 60  # 0.5 s = τ
    rho = np.mean(drift[:-lag, 1] * drift[lag:, 1]) / drift[:, 1].var()
    assert rho == pytest.approx(math.exp(-1.0), abs=0.06)
    np.testing.assert_array_equal(measured[:, 2:], clean[:, 2:])  # rates: white noise only


def test_drift_and_odometry_are_reproducible_by_seed() -> None:
    sensor = AxleSensor(
        lateral_drift_std_m=1e-3,
        yaw_drift_rad_per_sqrt_s=1e-5,
        odometry_scale_drift_std=2e-3,
        odometry_noise_std_m=1e-3,
        seed=9,
    )
    s = 0.25 * np.arange(2000)
    np.testing.assert_array_equal(sensor.drift(2000, T), sensor.drift(2000, T))
    np.testing.assert_array_equal(sensor.odometry(s, 30.0)[0], sensor.odometry(s, 30.0)[0])
    other = dataclasses.replace(sensor, seed=10)
    assert not np.allclose(sensor.drift(2000, T), other.drift(2000, T))
    assert not np.allclose(sensor.odometry(s, 30.0)[0], other.odometry(s, 30.0)[0])


def test_odometry_scale_error_is_exact_and_the_drift_slow_and_monotonic() -> None:
    s = 0.25 * np.arange(40_000)  # 10 km
    scaled, speed = AxleSensor(odometry_scale_error=-0.01).odometry(s, 30.0)
    np.testing.assert_allclose(scaled, 0.99 * s, rtol=1e-14)
    np.testing.assert_allclose(speed, 0.99 * 30.0)
    sensor = AxleSensor(
        odometry_scale_error=0.005,
        odometry_scale_drift_std=2e-3,
        odometry_scale_drift_length_m=50.0,
        odometry_noise_std_m=1e-3,
        seed=1,
    )
    measured, speed = sensor.odometry(s, 30.0)
    assert np.all(np.diff(measured) > 0.0)
    # the scale wander δε = ṽ/v - 1 - ε: std 2e-3 (10 km / 2L = 100 dof) and correlation e^(-1)
    wander = speed / 30.0 - 1.005
    assert wander.std() == pytest.approx(2e-3, rel=0.3)
    rho = np.mean(wander[:-200] * wander[200:]) / wander.var()  # 200 samples = 50 m = L
    assert rho == pytest.approx(math.exp(-1.0), abs=0.2)
    # s̃ - (1 + ε) s is the integral of δε plus the reading noise
    slow = np.concatenate([[0.0], np.cumsum(wander[:-1] * 0.25)])
    residual = measured - 1.005 * s - slow
    assert residual.std() == pytest.approx(1e-3, rel=0.03)


@pytest.mark.parametrize(
    ('changes', 'match'),
    [
        ({'odometry_scale_error': -1.5}, r'odometry_scale_error must lie in \[-0.05, 0.05\]'),
        ({'odometry_scale_error': 0.2}, r'odometry_scale_error must lie in \[-0.05, 0.05\]'),
        ({'odometry_scale_drift_std': 0.05}, 'odometry_scale_drift_std must be <= 0.01'),
        ({'odometry_scale_drift_length_m': 0.0}, 'odometry_scale_drift_length_m must be > 0'),
        ({'lateral_drift_time_s': 0.0}, 'lateral_drift_time_s must be > 0'),
        ({'yaw_drift_rad_per_sqrt_s': -1e-5}, 'yaw_drift_rad_per_sqrt_s must be >= 0'),
        ({'lateral_drift_std_m': math.nan}, 'lateral_drift_std_m must be finite'),
        ({'odometry_noise_std_m': -1.0}, 'odometry_noise_std_m must be >= 0'),
    ],
)
def test_bad_sensor_is_rejected(changes: dict[str, float], match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        AxleSensor(**changes)  # type: ignore[arg-type]


def test_odometry_and_drift_refuse_what_would_break_them() -> None:
    s = 0.25 * np.arange(100)
    with pytest.raises(
        ParameterError, match=r'odometry_noise_std_m must be <= 0.01 of the sample'
    ):
        AxleSensor(odometry_noise_std_m=0.01).odometry(s, 30.0)
    with pytest.raises(ParameterError, match='s_m must be strictly increasing'):
        AxleSensor().odometry(s[::-1], 30.0)
    with pytest.raises(ParameterError, match=r'step_s \(the sample period\) is needed'):
        AxleSensor(yaw_drift_std_rad=1e-5).measure(np.zeros((10, 4)), np.zeros((10, 2)))


def test_scenario_keys_and_the_odometry_message() -> None:
    for key in ('lateral_drift_m_per_sqrt_s', 'yaw_drift_time_s', 'odometry_scale_error'):
        assert f'sensor.{key}' in SCHEMA
    scenario = load_scenario(REPO / 'config' / 'cases' / 'german_low_30_drift.yaml')
    assert scenario.sensor.odometry_scale_error == 0.005
    assert scenario.sensor.yaw_drift_rad_per_sqrt_s == 1e-5
    scenario = dataclasses.replace(
        scenario, run=dataclasses.replace(scenario.run, distance_m=200.0)
    )
    record = scenario.simulate()
    k = record.s_m.size - 1
    _, odometry, _, truth = step_records(record, k)
    assert odometry.s_m == record.odometry_s_m[k] != record.s_m[k]
    # the wander δε is clipped at 6 std (0.012): a deterministic bound on s̃ and ṽ
    assert odometry.s_m == pytest.approx(1.005 * record.s_m[k], abs=0.012 * record.s_m[k])
    assert odometry.speed_m_s == pytest.approx(30.0 * 1.005, abs=30.0 * 0.012)
    assert truth.positions[0] == record.rails.alignment_m[k]  # truth on the true s
    # records built without odometry (the half car's) report perfect odometry
    plain = dataclasses.replace(record, measured_s_m=None, measured_speed_m_s=None)
    _, odometry, _, _ = step_records(plain, k)
    assert (odometry.s_m, odometry.speed_m_s) == (record.s_m[k], 30.0)
