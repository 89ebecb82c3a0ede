"""The unscented smoother on the nonlinear half car: its reduced model against the simulator,
a sinusoid recovered beyond the linear range, agreement with kalman_full inside it, refusals and
divergence."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from inverse import EstimatorError
from inverse.half_car_lateral import LATERAL_DOFS, LateralHalfCar, propagate
from inverse.metrics import band_pass, sinusoid_amplitude
from inverse.unscented import unscented_smooth
from inverse.unscented_estimator import unscented_estimate, unscented_params
from vmv.estimators import batch_estimate, estimator_context
from vmv.scenario import Scenario, load_scenario, scenario_from_flat

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope='module')
def half_car_scenario() -> Scenario:
    base = load_scenario(ROOT / 'config/cases/true_christiansen_pipeline.yaml')
    flat = {**base.flat(), 'half_car_contact_table': ''}  # S1002 on 60E1 1:40
    flat.update(
        {
            'run.distance_m': 500.0,
            'track.alignment_amplitude_m': 2e-3,
            'track.alignment_wavelength_m': 20.0,
            'half_car.shear_modulus_pa': 8.1e10,
            'sensor.lateral_noise_std_m': 1e-4,
            'sensor.yaw_noise_std_rad': 5e-5,
        }
    )
    return scenario_from_flat(flat)


def test_reduced_model_predicts_the_simulated_half_car(half_car_scenario: Scenario) -> None:
    """From the simulator's own states, the reduced model's 10 m prediction of the leading
    wheelset misses its motion by a small fraction (measured 9 % on the German-low S1002 case)."""
    from sim_core.bogie.half_car import static_equilibrium
    from sim_core.bogie.half_car_fast import simulate_fast

    scenario = half_car_scenario
    model, track = scenario.build_vehicle().model, scenario.track_input()  # type: ignore[attr-defined]
    spacing = scenario.estimator_params().spacing_m
    speed = scenario.run.speed_m_s
    run = simulate_fast(
        model, track, speed_m_s=speed, distance_m=400.0,
        x0=static_equilibrium(model, speed), spacing_m=spacing,
    )  # fmt: skip
    keep = np.array(LATERAL_DOFS)
    states = run.states[:, np.r_[keep, 14 + keep]]
    alignment = track.sample(run.s_m).alignment_m
    reduced = LateralHalfCar.from_half_car(model, speed)
    wheelbase = reduced.wheelbase_m
    horizon = round(10.0 / spacing)
    errors, motion = [], []
    for k0 in range(800, run.s_m.size - horizon, 29):
        x = states[k0 : k0 + 1].copy()
        for k in range(k0, k0 + horizon):
            s = run.s_m[k : k + 2]
            lead = alignment[None, k : k + 2].copy()
            trail = np.interp(s - wheelbase, run.s_m, alignment)[None, :]
            propagate(
                x, lead, trail, spacing / speed, 4, reduced.mass, reduced.stiffness,
                reduced.damping, reduced.tables, reduced.u0_m, 1.0 / reduced.step_m, reduced.par,
            )  # fmt: skip
        errors.append(x[0, :2] - states[k0 + horizon, :2])
        motion.append(states[k0 + horizon, :2] - states[k0, :2])
    error_rms = np.sqrt(np.mean(np.square(errors), axis=0))
    motion_rms = np.sqrt(np.mean(np.square(motion), axis=0))
    assert np.all(error_rms < 0.15 * motion_rms)


@pytest.mark.slow
def test_sinusoid_beyond_the_linear_range_is_recovered(half_car_scenario: Scenario) -> None:
    """2 mm at 20 m under the half car on S1002/60E1 (equivalent conicity 0.36 at 1 mm, 0.16
    at 4.5 mm): the smoother's amplitude within 5 % (measured 0.998), closer than the linearised
    half car's (0.66)."""
    record = half_car_scenario.simulate()
    y, psi = record.measured[:, 0], record.measured[:, 1]
    s = half_car_scenario.estimator_params().spacing_m * np.arange(y.size)
    window = slice(y.size // 3, -100)
    amplitudes = {}
    for method in ('unscented_rts', 'kalman_full'):
        estimate = batch_estimate(half_car_scenario, method, y, psi, np.zeros_like(y))
        amplitudes[method] = abs(sinusoid_amplitude(estimate.alignment_m[window], s[window], 20.0))
        assert np.all(np.isfinite(estimate.alignment_std_m))
    assert amplitudes['unscented_rts'] == pytest.approx(2e-3, rel=0.05)
    assert abs(amplitudes['unscented_rts'] - 2e-3) < abs(amplitudes['kalman_full'] - 2e-3)


@pytest.mark.slow
@pytest.mark.parametrize('wavelength_m', [5.0, 20.0])
def test_inside_the_linear_range_it_agrees_with_kalman_full(
    half_car_scenario: Scenario, wavelength_m: float
) -> None:
    """0.1 mm on the DTU table, where the half car is linear (kalman_full's own test case):
    with its model noise scaled to that motion (0.05 of the default, made for 2 mm), the D1
    difference of the two smoothers is below 10 % of the amplitude (measured 4-5 %)."""
    base = load_scenario(ROOT / 'config/cases/true_christiansen_pipeline.yaml')
    flat = {**base.flat(), 'half_car_contact_table': str(ROOT / 'data/dtu-rsgeo/RSGEO_1o40.dat')}
    flat.update(
        {
            'run.distance_m': 700.0,
            'track.alignment_amplitude_m': 1e-4,
            'track.alignment_wavelength_m': wavelength_m,
            'half_car.shear_modulus_pa': 8.1e10,
        }
    )
    scenario = scenario_from_flat(flat)
    record = scenario.simulate()
    y, psi = record.measured[:, 0], record.measured[:, 1]
    window = slice(y.size // 3, -100)
    params = unscented_params(estimator_context(scenario))
    small = replace(
        params,
        lateral_rate_noise_m_s=0.05 * params.lateral_rate_noise_m_s,
        yaw_rate_noise_rad_s=0.05 * params.yaw_rate_noise_rad_s,
    )
    nonlinear = unscented_smooth(small, y, psi)
    linear = batch_estimate(scenario, 'kalman_full', y, psi, np.zeros_like(y))
    difference = band_pass(nonlinear.alignment_m - linear.alignment_m, params.spacing_m, 3.0, 25.0)
    assert np.sqrt(np.mean(difference[window] ** 2)) < 0.1 * 1e-4


def test_refuses_what_it_cannot_represent(half_car_scenario: Scenario) -> None:
    flat = half_car_scenario.flat()
    with pytest.raises(EstimatorError, match='models the half car on its contact table'):
        unscented_params(
            estimator_context(
                scenario_from_flat(
                    {**flat, 'vehicle_model': 'linear_wheelset', 'run.initial_lateral_m': 0.0}
                )
            )
        )
    with pytest.raises(EstimatorError, match='Shen–Hedrick–Elkins'):
        unscented_params(
            estimator_context(scenario_from_flat({**flat, 'half_car.creep_law': 'polach'}))
        )
    fra = {
        **flat,
        'track_model': 'random',
        'random_track.spectrum': 'fra',
        'random_track.level_scale': 0.0,  # the half car has no vertical track input
    }
    fra['random_track.level'] = '3'
    with pytest.raises(EstimatorError, match=r"random_track\.spectrum 'fra'"):
        unscented_params(estimator_context(scenario_from_flat(fra)))
    params = unscented_params(estimator_context(half_car_scenario))
    with pytest.raises(EstimatorError, match='finite'):
        unscented_smooth(params, np.array([0.0, math.nan, 0.0]), np.zeros(3))
    with pytest.raises(EstimatorError, match='at least one spacing'):
        replace(params, spacing_m=3.0)


def test_divergence_ends_the_estimate_with_reason_and_distance(
    half_car_scenario: Scenario,
) -> None:
    """A lateral reading far beyond the flange (a broken sensor) drives the posterior off the
    contact table: the estimate ends there, finite, with the reason and the distance."""
    params = unscented_params(estimator_context(half_car_scenario))
    samples = 400
    y, psi = np.zeros(samples), np.zeros(samples)
    y[300:] = 0.05  # 50 mm: no wheelset on its rails is there
    result = unscented_smooth(params, y, psi)
    assert 'left the contact table' in result.stop_reason
    assert result.stop_s_m == pytest.approx(300 * params.spacing_m, abs=5 * params.spacing_m)
    assert result.alignment_m.size == round(result.stop_s_m / params.spacing_m)
    assert np.all(np.isfinite(result.alignment_m))
    assert np.all(np.isfinite(result.alignment_std_m))
    with pytest.raises(EstimatorError, match=r'stopped at s = 7\d\.\d m'):
        unscented_estimate(estimator_context(half_car_scenario), y, psi)


@pytest.mark.slow
def test_a_record_that_starts_in_motion_is_followed() -> None:
    """A report hands the smoother the record from just before its evaluation, with the half
    car already moving (seed 002's 10 m, 2.5 mm case on the DTU table): from 500 m in, the
    smoother runs through and finds the amplitude within 10 % (measured 0.919)."""
    base = load_scenario(ROOT / 'config/cases/true_christiansen_pipeline.yaml')
    scenario = scenario_from_flat({**base.flat(), 'run.distance_m': 900.0})
    record = scenario.simulate()
    start = 2000
    y, psi = record.measured[start:, 0], record.measured[start:, 1]
    result = unscented_smooth(unscented_params(estimator_context(scenario)), y, psi)
    assert result.stop_reason == ''
    s = scenario.estimator_params().spacing_m * np.arange(y.size)
    amplitude = abs(sinusoid_amplitude(result.alignment_m[400:], s[400:], 10.0))
    assert amplitude == pytest.approx(2.5e-3, rel=0.1)
