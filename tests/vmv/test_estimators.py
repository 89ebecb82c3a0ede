"""Every estimator through the report: on a random track the model-based ones beat the baselines."""

import cmath
import dataclasses
import math
from pathlib import Path
from typing import Any

import pytest

from inverse import EstimatorError
from inverse.builtin import kinematic_model
from inverse.metrics import sinusoid_amplitude
from vmv import load_scenario
from vmv.estimators import (
    batch_estimate,
    estimator_context,
    estimator_names,
    streaming_estimator,
)
from vmv.offline import run_offline
from vmv.scenario import scenario_from_flat

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope='module')
def report(tmp_path_factory: pytest.TempPathFactory) -> dict[str, object]:
    scenario = load_scenario(REPO / 'config' / 'cases' / 'german_low_30.yaml')
    scenario = dataclasses.replace(
        scenario, run=dataclasses.replace(scenario.run, distance_m=1000.0)
    )
    _, result = run_offline(scenario, tmp_path_factory.mktemp('runs'), plots=False)
    return result


def test_every_estimator_is_in_the_report(report: dict[str, object]) -> None:
    estimators = report['estimators']
    assert isinstance(estimators, dict)
    # all but unscented, the streaming form of unscented_rts, scored only where it runs live
    assert set(estimators) == set(estimator_names()) - {'unscented'}
    assert estimators['kalman']['source'] == '/track/estimate'


def test_model_based_estimators_beat_the_baselines_in_every_band(
    report: dict[str, object],
) -> None:
    estimators = report['estimators']
    assert isinstance(estimators, dict)
    for band in ('D1', 'D2', '3-8', '8-15', '15-25'):
        baseline = min(
            estimators[m]['alignment']['bands'][band]['nrmse'] for m in ('raw', 'kinematic')
        )
        for method in ('wiener', 'kalman', 'kalman_rts'):
            assert estimators[method]['alignment']['bands'][band]['nrmse'] < baseline, (
                method,
                band,
            )
    # issue 5's goals for the smoother: D2 NRMSE <= 0.15, D1 <= 0.35
    assert estimators['kalman_rts']['alignment']['bands']['D2']['nrmse'] <= 0.15
    assert estimators['kalman_rts']['alignment']['bands']['D1']['nrmse'] <= 0.35


def test_uncertainty_is_honest_and_the_filter_is_consistent(report: dict[str, object]) -> None:
    estimators = report['estimators']
    assert isinstance(estimators, dict)
    assert estimators['kalman_rts']['alignment']['within_2_sigma'] == pytest.approx(0.95, abs=0.04)
    assert estimators['kalman_rts']['health']['consistent'] is True


def test_batch_only_methods_have_no_streaming_form() -> None:
    scenario = load_scenario(REPO / 'config' / 'cases' / 'german_low_30.yaml')
    with pytest.raises(EstimatorError, match="'wiener' has no streaming form"):
        streaming_estimator(scenario, 'wiener')


# --- the half car: the estimators take its model -------------------------------------------

HALF_CAR_TABLE = REPO / 'data' / 'dtu-rsgeo' / 'RSGEO_1o40.dat'


def _half_car_scenario(wavelength_m: float, amplitude_m: float) -> Any:
    scenario = scenario_from_flat(
        {
            'vehicle_model': 'half_car',
            'half_car_contact_table': str(HALF_CAR_TABLE),
            'run.speed_m_s': 30.0,
            'run.distance_m': 800.0,
            'track.alignment_wavelength_m': wavelength_m,
            'track.alignment_amplitude_m': amplitude_m,
            'sensor.lateral_noise_std_m': 5e-5,
            'sensor.yaw_noise_std_rad': 5e-6,
        }
    )
    return scenario


def _forcing_error(scenario: Any, record: Any, method: str) -> complex:
    """Estimated over true complex amplitude at the forcing wavelength (200 m … end - 40 m)."""
    measured = record.measured
    estimate = batch_estimate(
        scenario, method, measured[:, 0], measured[:, 1], record.vertical_measured[:, 0]
    ).alignment_m
    keep = (record.s_m > 200.0) & (record.s_m < record.s_m[-1] - 40.0)
    wavelength = scenario.track.alignment_wavelength_m
    truth = sinusoid_amplitude(record.rails.alignment_m[keep], record.s_m[keep], wavelength)
    return sinusoid_amplitude(estimate[keep], record.s_m[keep], wavelength) / truth


@pytest.mark.parametrize(('wavelength_m', 'amplitude_m'), [(10.0, 5e-4), (40.0, 3e-3)])
def test_half_car_estimators_use_the_half_car(wavelength_m: float, amplitude_m: float) -> None:
    # amplitudes at which the half car still responds linearly at 30 m/s (issue 5)
    scenario = _half_car_scenario(wavelength_m, amplitude_m)
    record = scenario.simulate()
    mismatched = dataclasses.replace(scenario, vehicle_model='linear_wheelset')
    wiener = _forcing_error(scenario, record, 'wiener')
    assert abs(wiener) == pytest.approx(1.0, abs=0.1)
    assert abs(math.degrees(cmath.phase(wiener))) < 10.0
    assert abs(_forcing_error(mismatched, record, 'wiener') - 1.0) > 3.0 * abs(wiener - 1.0)
    # kinematic: the table's conicity at the amplitude, far better than the wheelset's 0.15
    kinematic = _forcing_error(scenario, record, 'kinematic')
    assert abs(kinematic - 1.0) < 0.35
    assert abs(_forcing_error(mismatched, record, 'kinematic') - 1.0) > 1.5 * abs(kinematic - 1.0)


def test_half_car_kalman_runs_on_the_equivalent_wheelset() -> None:
    scenario = _half_car_scenario(10.0, 5e-4)
    estimator = streaming_estimator(scenario, 'kalman')
    vehicle = estimator.params.vehicle  # type: ignore[attr-defined]
    assert vehicle.conicity == pytest.approx(0.03, abs=0.005)  # RSGEO 1:40, not 0.15
    assert vehicle.mass_kg == scenario.half_car.wheelset_mass_kg
    kinematic, curve = kinematic_model(estimator_context(scenario), 'kinematic')
    assert curve is not None
    assert kinematic.conicity == curve.conicity[0]
    assert (
        kinematic_model(
            estimator_context(dataclasses.replace(scenario, vehicle_model='linear_wheelset')),
            'kinematic',
        )[1]
        is None
    )
