"""The extra sensors (bogie-frame yaw rate, axle-box lateral acceleration): their true values are
the derivatives of the simulated motion, their noise is as configured, and enabling them changes
nothing else."""

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from inverse.metrics import sinusoid_amplitude
from sim_core import AxleSensor, RailGeometry
from sim_core.half_car import STATE_NAMES, reference_rhs
from sim_core.sensor_stream import SensorStream
from vmv.scenario import Scenario, load_scenario, scenario_from_flat

REPO = Path(__file__).resolve().parents[2]
BOTH = {'sensor.frame_yaw_rate': True, 'sensor.axlebox_lateral_acceleration': True}


class _Wavy:
    """An alignment of three sinusoids (3.7, 11 and 29 m) after a 10 m cosine run-in."""

    run_in_m = 10.0

    def sample(self, s_m: np.ndarray) -> RailGeometry:
        ramp = 0.5 * (1.0 - np.cos(math.pi * np.clip(s_m / self.run_in_m, 0.0, 1.0)))
        waves = sum(
            a * np.sin(2 * math.pi * s_m / w + p)
            for a, w, p in ((2e-4, 3.7, 0.3), (6e-4, 11.0, 1.1), (1e-3, 29.0, 2.0))
        )
        zero = np.zeros_like(s_m)
        return RailGeometry(alignment_m=ramp * waves, gauge_m=zero, level_m=zero)

    def level_m(self, s_m: np.ndarray) -> np.ndarray:
        return np.zeros_like(s_m)


def _central(values: np.ndarray, dt: float) -> np.ndarray:
    return (values[2:] - values[:-2]) / (2.0 * dt)


@pytest.fixture(scope='module')
def half_car() -> tuple[Scenario, Any, Any]:
    """The DTU-table half car on a wavy track, 50 m on a 0.01 m grid, both sensors perfect."""
    base = load_scenario(REPO / 'config/cases/german_low_30_half_car.yaml')
    scenario = scenario_from_flat(
        {**base.flat(), **BOTH, 'run.distance_m': 50.0, 'run.spacing_m': 0.01}
    )
    vehicle = scenario.build_vehicle()
    track = _Wavy()
    return scenario, vehicle.simulate(scenario.run, track, scenario.sensor), track


def test_half_car_axle_box_acceleration_is_the_derivative_of_the_lateral_velocity(
    half_car: tuple[Scenario, Any, Any],
) -> None:
    """ÿ published against the central difference of the simulated ẏ (its error falls as Δt²:
    measured 11 %, 2.9 % and 0.8 % of the RMS on grids of 0.05, 0.02 and 0.01 m), and against
    the numpy reference right-hand side at a few rows."""
    scenario, record, track = half_car
    dt = scenario.run.period_ns * 1e-9
    acceleration = record.extra_states[:, 1]
    difference = _central(record.states[:, 2], dt)
    inner = slice(2000, None)  # after the run-in
    error = acceleration[1:-1][inner] - difference[inner]
    scale = np.sqrt(np.mean(difference[inner] ** 2))
    assert scale > 0.05  # m/s²: the track excites the wheelset
    assert np.sqrt(np.mean(error**2)) < 0.015 * scale
    model = scenario.build_vehicle()
    rows = model.compiled_run(scenario.run, track).states
    rate = STATE_NAMES.index('wheelset_1/lateral_rate')
    for k in (2500, 3300, 4700):
        dx = reference_rhs(model.model, rows[k], float(record.s_m[k]), 30.0, 0.0, track)
        assert acceleration[k] == pytest.approx(dx[rate], rel=1e-3, abs=1e-4 * scale)


def test_half_car_frame_yaw_rate_is_the_derivative_of_the_frame_yaw(
    half_car: tuple[Scenario, Any, Any],
) -> None:
    scenario, record, track = half_car
    dt = scenario.run.period_ns * 1e-9
    rows = scenario.build_vehicle().compiled_run(scenario.run, track).states
    difference = _central(rows[:, STATE_NAMES.index('frame/yaw')], dt)
    rate = record.extra_states[1:-1, 0]
    scale = np.sqrt(np.mean(difference**2))
    assert scale > 1e-4  # rad/s
    assert np.sqrt(np.mean((rate - difference) ** 2)) < 0.01 * scale
    # perfect sensors: the measurement is the truth
    np.testing.assert_array_equal(record.extra_measured, record.extra_states)


def test_linear_wheelset_acceleration_on_a_sinusoid_is_minus_omega_squared_times_y() -> None:
    """Steady state on a 20 m sinusoid at 30 m/s: ÿ = -ω² y with ω = 2π V/λ (complex amplitudes
    of the fitted sinusoids)."""
    scenario = scenario_from_flat(
        {
            'sensor.axlebox_lateral_acceleration': True,
            'track.alignment_wavelength_m': 20.0,
            'run.distance_m': 800.0,
        }
    )
    record = scenario.simulate()
    last = slice(record.samples // 2, None)
    s = record.s_m[last]
    y = sinusoid_amplitude(record.states[last, 0], s, 20.0)
    acceleration = sinusoid_amplitude(record.extra_states[last, 1], s, 20.0)
    omega = 2.0 * math.pi * scenario.run.speed_m_s / 20.0
    assert abs(y) > 1e-4
    assert acceleration == pytest.approx(-(omega**2) * y, rel=1e-3)
    assert np.all(np.isnan(record.extra_measured[:, 0]))  # no frame, no gyro
    assert record.extra_sensors == ('axlebox_lateral_acceleration',)


def test_nonlinear_wheelset_acceleration_is_the_derivative_of_its_lateral_velocity() -> None:
    base = load_scenario(REPO / 'config/cases/german_low_30_half_car.yaml')
    scenario = scenario_from_flat(
        {
            **base.flat(),
            'vehicle_model': 'nonlinear_wheelset',
            'sensor.axlebox_lateral_acceleration': True,
            'run.distance_m': 40.0,
            'run.spacing_m': 0.01,
        }
    )
    record = scenario.build_vehicle().simulate(scenario.run, _Wavy(), scenario.sensor)
    difference = _central(record.states[:, 2], scenario.run.period_ns * 1e-9)[2000:]
    error = record.extra_states[1:-1, 1][2000:] - difference
    assert np.sqrt(np.mean(error**2)) < 0.015 * np.sqrt(np.mean(difference**2))


def test_noise_is_as_configured_in_its_own_stream_and_the_same_in_chunks() -> None:
    sensor = AxleSensor(
        lateral_noise_std_m=1e-4,
        frame_yaw_rate=True,
        frame_yaw_rate_noise_std_rad_s=1e-3,
        axlebox_lateral_acceleration=True,
        axlebox_lateral_acceleration_noise_std_m_s2=0.05,
        seed=5,
    )
    n = 40_000
    truth = np.column_stack([np.linspace(0, 1e-2, n), np.sin(np.arange(n) * 0.01)])
    measured = sensor.measure_extra(truth)
    std = np.std(measured - truth, axis=0)
    # the std of n normal draws is within 3/sqrt(2n) of σ (3 sigma)
    np.testing.assert_allclose(std, [1e-3, 0.05], rtol=3 / math.sqrt(2 * n))
    stream = SensorStream(sensor, n, 0.01)
    chunks = [stream.measure_extra(truth[i : i + 7000]) for i in range(0, n, 7000)]
    np.testing.assert_array_equal(np.concatenate(chunks), measured)
    off = AxleSensor(frame_yaw_rate=True, seed=5)
    assert off.extra_sensors == ('frame_yaw_rate',)
    assert np.all(np.isnan(off.measure_extra(truth)[:, 1]))


def test_enabling_the_extra_sensors_leaves_the_base_measurement_unchanged() -> None:
    flat = {'sensor.lateral_noise_std_m': 1e-4, 'sensor.yaw_noise_std_rad': 5e-5}
    plain = scenario_from_flat(flat).simulate()
    extra = scenario_from_flat({**flat, 'sensor.axlebox_lateral_acceleration': True}).simulate()
    np.testing.assert_array_equal(plain.measured, extra.measured)
    np.testing.assert_array_equal(plain.odometry_s_m, extra.odometry_s_m)
    assert plain.extra_states is None
    assert plain.extra_measured is None
    assert plain.extra_sensors == ()


def test_full_car_sensors_sit_on_the_measuring_wheelset_and_its_bogie() -> None:
    """Wheelset 3 measures: the gyro is on frame 2, the accelerometer on wheelset 3's axle box
    (both against central differences of the simulated states)."""
    from sim_core.full_car import STATE_NAMES as FULL_NAMES

    base = load_scenario(REPO / 'config/cases/dytsi_full_car.yaml')
    scenario = scenario_from_flat(
        {
            **base.flat(),
            **BOTH,
            'full_car.measuring_wheelset': 3,
            'run.distance_m': 40.0,
            'run.spacing_m': 0.01,
        }
    )
    vehicle = scenario.build_vehicle()
    record = vehicle.simulate(scenario.run, _Wavy(), scenario.sensor)
    rows = vehicle.compiled_run(scenario.run, _Wavy()).states[: record.samples]
    dt = scenario.run.period_ns * 1e-9
    # the derivative of frame 2's yaw, of wheelset 3's lateral velocity
    for column, state in ((0, 'frame_2/yaw'), (1, 'wheelset_3/lateral_rate')):
        difference = _central(rows[:, FULL_NAMES.index(state)], dt)[2000:]
        true = record.extra_states[1:-1, column][2000:]
        scale = np.sqrt(np.mean(difference**2))
        assert scale > 0.0
        assert np.sqrt(np.mean((true - difference) ** 2)) < 0.015 * scale, state
