"""The nonlinear wheelset as a vehicle of a run: a scenario becomes a RunRecord on the scenario's grid."""

import re
from pathlib import Path

import numpy as np
import pytest

from vmv import ScenarioError, scenario_from_flat

TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
BASE = {
    'scenario': 'nonlinear_wheelset',
    'vehicle_model': 'nonlinear_wheelset',
    'half_car_contact_table': str(TABLE),
    'run.distance_m': 300.0,
    'track.gauge_amplitude_m': 0.0,
    'track.level_amplitude_m': 0.0,
}


def test_long_wavelength_is_followed_and_the_record_fills_the_grid() -> None:
    scenario = scenario_from_flat(BASE | {'track.alignment_wavelength_m': 80.0})
    record = scenario.simulate()
    n = scenario.run.samples
    assert record.states.shape == (n, 4)
    assert record.measured.shape == (n, 4)
    assert record.vertical_states.shape == (n, 2)
    np.testing.assert_array_equal(record.stamps_ns, np.arange(n) * scenario.run.period_ns)
    # far below the kinematic frequency the wheelset moves with the rails, in phase; the springs
    # to the frame on the design centreline hold it back by a third (measured 0.68 of 2 mm)
    tail = slice(n // 2, n)
    lateral, alignment = record.states[tail, 0], record.rails.alignment_m[tail]
    assert np.corrcoef(lateral, alignment)[0, 1] > 0.95
    assert 0.4 < np.max(np.abs(lateral)) / np.max(np.abs(alignment)) < 1.0
    health = record.health
    assert np.all(health.flange_gap_m > 0.0)
    assert np.all(health.derailment_quotient < 0.5)
    # W/2 per wheel, up to the one fixed-point step of the creep forces' vertical part
    np.testing.assert_allclose(health.contact_force_ratio, 1.0, atol=1e-3)
    assert health.critical_speed_m_s > 150.0


def test_model_is_the_half_cars_leading_wheelset() -> None:
    scenario = scenario_from_flat(BASE | {'half_car.wheelset_mass_kg': 1200.0})
    model = scenario.build_vehicle().model
    assert model.params.mass_kg == 1200.0
    assert model.contact.name.endswith('RSGEO_1o40.dat')


def test_level_is_refused_and_a_climb_stops_with_where() -> None:
    with pytest.raises(ScenarioError, match='no vertical track input'):
        scenario_from_flat(BASE | {'track.level_amplitude_m': 1e-3})
    climbing = BASE | {'track.alignment_amplitude_m': 0.03, 'track.alignment_wavelength_m': 10.0}
    record = scenario_from_flat(climbing).simulate()
    assert re.fullmatch(r'nonlinear wheelset: .* at s = .* m, t = .* s', record.stopped)
    assert record.samples < record.params.samples  # published up to the event
    assert np.all(np.isfinite(record.states))


def test_the_nonlinear_wheelset_drives_the_pipeline(tmp_path: Path) -> None:
    from vmv.offline import run_offline

    scenario = scenario_from_flat(
        BASE | {'vehicle_model': 'nonlinear_wheelset', 'track.alignment_wavelength_m': 20.0}
    )
    _, report = run_offline(scenario, tmp_path, plots=False, bag=False)
    assert report['vehicle_model'] == 'nonlinear_wheelset'
    assert report['dropped'] == 0
    assert report['response']['period_ratio'] == '1:1'
    assert 0.0 < report['response']['gain'] < 10.0
    # the estimators model the table's contact, not the linear wheelset's conicity 0.15
    assert report['kinematic_wavelength_m'] > 2 * scenario.vehicle.kinematic_wavelength_m
    assert set(report['estimators']) == {
        'raw',
        'kinematic',
        'wiener',
        'kalman',
        'kalman_rts',
        'kalman_full',
        'unscented_rts',
    }
    # the nonlinear smoother models the half car, not the single wheelset: said, not guessed
    assert 'half car' in report['estimators']['unscented_rts']['unavailable']
