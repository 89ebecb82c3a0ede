"""The streaming fixed-lag unscented smoother (``unscented``) against the batch smoother
``unscented_rts`` (RTS over the whole record), its gaps, refusals and divergence."""

import re
from pathlib import Path

import numpy as np
import pytest

from inverse import EstimatorError
from inverse.unscented import unscented_smooth
from inverse.unscented_estimator import unscented_params
from inverse.unscented_lag import UnscentedLagEstimator
from vmv.estimators import batch_estimate, estimator_context, streaming_estimator
from vmv.scenario import Scenario, load_scenario, scenario_from_flat

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope='module')
def scenario() -> Scenario:
    """The half car on S1002/60E1 over a 20 m, 2 mm sinusoid (beyond its linear range)."""
    base = load_scenario(ROOT / 'config/cases/true_christiansen_pipeline.yaml')
    flat = {**base.flat(), 'half_car_contact_table': ''}
    flat.update(
        {
            'run.distance_m': 250.0,
            'track.alignment_amplitude_m': 2e-3,
            'track.alignment_wavelength_m': 20.0,
            'half_car.shear_modulus_pa': 8.1e10,
            'sensor.lateral_noise_std_m': 1e-4,
            'sensor.yaw_noise_std_rad': 5e-5,
            'estimator.method': 'unscented',
        }
    )
    return scenario_from_flat(flat)


@pytest.fixture(scope='module')
def measured(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    record = scenario.simulate()
    return record.measured[:, 0].copy(), record.measured[:, 1].copy()


def _stream(
    estimator: UnscentedLagEstimator, y: np.ndarray, psi: np.ndarray, skip: int = -1
) -> list:
    spacing, period = estimator.params.spacing_m, 8_333_333
    out = []
    for k in range(y.size):
        if k != skip:
            out += estimator.push(k * period, k * spacing, float(y[k]), float(psi[k]), 0.0)
    return out + estimator.flush()


def test_a_lag_as_long_as_the_record_is_the_batch_smoother(
    scenario: Scenario, measured: tuple[np.ndarray, np.ndarray]
) -> None:
    """The augmented lag is the RTS smoother with the batch's own gains: over a record no longer
    than the lag, every estimate and std equal unscented_rts's to rounding (measured 1e-17 m)."""
    y, psi = (v[:400] for v in measured)
    params = unscented_params(estimator_context(scenario))
    batch = unscented_smooth(params, y, psi)
    out = _stream(UnscentedLagEstimator(params, y.size, 'unscented'), y, psi)
    assert [e.stamp_ns for e in out] == [k * 8_333_333 for k in range(y.size)]
    alignment = np.array([e.alignment_m for e in out])
    std = np.array([e.alignment_std_m for e in out])
    np.testing.assert_allclose(alignment, batch.alignment_m, rtol=0, atol=1e-10)
    np.testing.assert_allclose(std, batch.alignment_std_m, rtol=0, atol=1e-10)
    np.testing.assert_allclose([e.nis for e in out], batch.nis, rtol=1e-6)


def test_the_scenario_lag_stays_near_the_batch_smoother_over_the_whole_run(
    scenario: Scenario, measured: tuple[np.ndarray, np.ndarray]
) -> None:
    """With ``estimator.unscented_lag_m`` (20 m) against RTS over the whole run: the RMS
    difference is below 2 % of the alignment's RMS (measured 0.2 % on the German-low S1002
    case), the std within 5 % of the batch's (measured 2 %), finite and positive, the delay
    the lag."""
    y, psi = measured
    batch = batch_estimate(scenario, 'unscented_rts', y, psi, np.zeros_like(y))
    live = batch_estimate(scenario, 'unscented', y, psi, np.zeros_like(y))
    assert streaming_estimator(scenario).delay_m == pytest.approx(20.0)
    assert live.alignment_std_m is not None
    assert batch.alignment_std_m is not None
    window = slice(100, None)
    difference = live.alignment_m[window] - batch.alignment_m[window]
    rms = np.sqrt(np.mean(batch.alignment_m[window] ** 2))
    assert np.sqrt(np.mean(difference**2)) < 0.02 * rms
    assert np.all(np.isfinite(live.alignment_std_m))
    assert np.all(live.alignment_std_m > 0)
    np.testing.assert_allclose(
        live.alignment_std_m[window], batch.alignment_std_m[window], rtol=0.05
    )
    # the filter without lag knows less: its std is larger wherever the lag had data to use
    params = unscented_params(estimator_context(scenario))
    causal = _stream(UnscentedLagEstimator(params, 0, 'unscented'), y, psi)
    inside = slice(100, -80)
    assert np.all(
        np.array([e.alignment_std_m for e in causal])[inside] > live.alignment_std_m[inside]
    )


def test_a_missing_sample_is_bridged(
    scenario: Scenario, measured: tuple[np.ndarray, np.ndarray]
) -> None:
    """A lost sample is predicted over: one estimate per received sample at its own stamp,
    finite, within two of its posterior std of the estimate with the sample; a distance that
    does not advance by whole spacings is refused."""
    y, psi = (v[:300] for v in measured)
    params = unscented_params(estimator_context(scenario))
    full = _stream(UnscentedLagEstimator(params, 40, 'unscented'), y, psi)
    gap = _stream(UnscentedLagEstimator(params, 40, 'unscented'), y, psi, skip=200)
    assert [e.stamp_ns for e in gap] == [k * 8_333_333 for k in range(300) if k != 200]
    with_sample = [e for e in full if e.stamp_ns != 200 * 8_333_333]
    for bridged, reference in zip(gap, with_sample, strict=True):
        assert np.isfinite(bridged.alignment_m)
        assert bridged.alignment_std_m > 0
        assert abs(bridged.alignment_m - reference.alignment_m) < 2 * bridged.alignment_std_m
    estimator = UnscentedLagEstimator(params, 4, 'unscented')
    estimator.push(0, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(EstimatorError, match='whole spacings'):
        estimator.push(1, 0.1, 0.0, 0.0, 0.0)


def test_refuses_what_it_cannot_represent_before_it_starts(scenario: Scenario) -> None:
    flat = scenario.flat()
    linear = scenario_from_flat(
        {**flat, 'vehicle_model': 'linear_wheelset', 'run.initial_lateral_m': 0.0}
    )
    with pytest.raises(EstimatorError, match='unscented models the half car on its contact'):
        streaming_estimator(linear)
    with pytest.raises(EstimatorError, match='Shen–Hedrick–Elkins'):
        streaming_estimator(scenario_from_flat({**flat, 'half_car.creep_law': 'polach'}))


def test_divergence_ends_the_estimate_with_reason_and_distance(scenario: Scenario) -> None:
    """A lateral reading far beyond the flange (a broken sensor) drives the posterior off the
    contact table: push raises with the reason and the distance, what came before is finite,
    nothing more comes (flush is empty, a further push raises the same)."""
    estimator = streaming_estimator(scenario)
    y = np.zeros(400)
    y[300:] = 0.05  # 50 mm: no wheelset on its rails is there
    published, error = [], ''
    for k in range(y.size):
        try:
            published += estimator.push(k * 8_333_333, k * 0.25, float(y[k]), 0.0, 0.0)
        except EstimatorError as stop:
            error = str(stop)
            break
    assert re.fullmatch(r'unscented stopped at s = 7\d\.\d m: a wheelset left .*', error), error
    assert 0 < len(published) < 300
    assert all(np.isfinite([e.alignment_m, e.alignment_std_m]).all() for e in published)
    assert estimator.flush() == []
    with pytest.raises(EstimatorError, match='unscented stopped at s = 7'):
        estimator.push(400 * 8_333_333, 100.0, 0.0, 0.0, 0.0)
