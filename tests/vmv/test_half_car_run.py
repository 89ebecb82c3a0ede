"""The half car of seed 002 as the pipeline's vehicle (vehicle_model: half_car)."""

import json
from pathlib import Path

import numpy as np
import pytest

from bags import read_run_bag
from sim_core import ParameterError
from vmv import ScenarioError, scenario_from_flat
from vmv.errors import VehicleStoppedError
from vmv.offline import run_offline

TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
BASE = {
    'scenario': 'half_car',
    'vehicle_model': 'half_car',
    'run.distance_m': 500.0,
    'track.gauge_amplitude_m': 0.0,
    'track.level_amplitude_m': 0.0,
}


def test_half_car_drives_the_pipeline_and_follows_long_wavelengths(tmp_path: Path) -> None:
    scenario = scenario_from_flat(BASE | {'track.alignment_wavelength_m': 60.0})
    _, report = run_offline(scenario, tmp_path, plots=False)
    assert report['samples'] == scenario.run.samples
    assert report['dropped'] == 0
    # far below the kinematic frequency the leading wheelset follows the centreline
    assert report['response']['period_ratio'] == '1:1'
    assert report['response']['gain'] == pytest.approx(1.0, abs=0.1)
    assert abs(report['response']['phase_rad']) < 0.1
    # the 30 m/s case lies below the half car's linear critical speed
    assert report['critical_speed_m_s'] > 30.0


def test_half_car_refuses_a_vertical_level_before_anything_runs() -> None:
    with pytest.raises(ScenarioError, match=r'vehicle_model half_car \(it has no vertical track'):
        scenario_from_flat(BASE | {'track.level_amplitude_m': 0.001})


def test_half_car_parameters_are_validated_by_name() -> None:
    with pytest.raises((ScenarioError, ParameterError), match='wheelset_mass_kg'):
        scenario_from_flat(BASE | {'half_car.wheelset_mass_kg': -1.0})
    with pytest.raises(ScenarioError, match='vehicle_model must be one of'):
        scenario_from_flat(BASE | {'vehicle_model': 'tram'})


def test_an_initial_offset_lets_an_unstable_centred_motion_give_way(tmp_path: Path) -> None:
    # On DTU's table the centred motion is unstable on this symmetric gauge variation (10 m,
    # rails ±3 mm): a perfect vehicle leaves it only through rounding errors (1e-16 m, still
    # micrometres after 300 m), a 0.1 mm offset grows into the 2:1 motion of seed 002's Fig. 6.
    gauge = BASE | {
        'half_car_contact_table': str(TABLE),
        'run.distance_m': 300.0,
        'track.alignment_amplitude_m': 0.0,
        'track.gauge_wavelength_m': 10.0,
        'track.gauge_amplitude_m': 0.006,
        'comparator.transient_s': 3.0,
    }
    _, perfect = run_offline(scenario_from_flat(gauge), tmp_path, plots=False, bag=False)
    assert perfect['response']['amplitude_m'] < 1e-4
    offset = scenario_from_flat(gauge | {'run.initial_lateral_m': 1e-4})
    _, real = run_offline(offset, tmp_path, plots=False, bag=False)
    assert real['response']['period_ratio'] == '2:1'
    assert real['response']['amplitude_m'] > 1e-3
    with pytest.raises(ScenarioError, match='initial_lateral_m applies to the nonlinear'):
        scenario_from_flat({'run.initial_lateral_m': 1e-4})


def test_a_run_that_loses_a_wheel_is_published_up_to_the_event(tmp_path: Path) -> None:
    # rails ±4 mm in opposition every 5 m at 30 m/s: the wheelset's 2:1 motion grows until a
    # wheel lifts off its rail (seed 002 stays below 6 mm; this vehicle does not)
    scenario = scenario_from_flat(
        BASE
        | {
            'half_car_contact_table': str(TABLE),
            'run.distance_m': 600.0,
            'run.initial_lateral_m': 1e-4,
            'track.alignment_amplitude_m': 0.0,
            'track.gauge_wavelength_m': 5.0,
            'track.gauge_amplitude_m': 0.008,
        }
    )
    record = scenario.simulate()
    assert record.stopped.startswith('half car: a wheel lifted off its rail')
    stop_s = float(record.stopped.split('s = ')[1].split(' m')[0])
    assert record.samples < scenario.run.samples
    assert record.s_m[-1] <= stop_s < record.s_m[-1] + scenario.run.spacing_m + 1e-9
    assert np.all(np.isfinite(record.states))
    assert np.all(np.isfinite(record.measured))
    folder, report = run_offline(scenario, tmp_path, plots=False)
    assert report['stopped'] == record.stopped
    assert (report['samples'], report['planned_samples']) == (record.samples, scenario.run.samples)
    assert report['dropped'] == 0  # what was never simulated is not lost
    assert 'The vehicle stopped before the end of the run' in (folder / 'report.md').read_text()
    statuses = [s for _, batch in read_run_bag(folder / 'bag').diagnostics for s in batch]
    final = [s for s in statuses if s.name == 'vmv/simulator/run'][-1]
    assert final.level == 2
    assert final.message == f'stopped: {record.stopped}'


def test_a_random_track_with_a_level_is_refused_for_the_half_car() -> None:
    random = BASE | {'track_model': 'random', 'run.distance_m': 300.0}
    with pytest.raises(ScenarioError, match=r'set random_track\.level_scale to 0'):
        scenario_from_flat(random).simulate()
    record = scenario_from_flat(random | {'random_track.level_scale': 0.0}).simulate()
    assert record.samples == record.params.samples


def test_a_run_stopped_before_it_can_be_scored_still_says_why(tmp_path: Path) -> None:
    flat = BASE | {
        'half_car_contact_table': str(TABLE),
        'run.distance_m': 600.0,
        'run.initial_lateral_m': 1e-4,
        'track.alignment_amplitude_m': 0.0,
        'track.gauge_wavelength_m': 5.0,
        'track.gauge_amplitude_m': 0.01,  # the flange climbs at s ≈ 103 m, 63 m after the run-in
    }
    with pytest.raises(VehicleStoppedError, match='flange-climb limit'):
        run_offline(scenario_from_flat(flat), tmp_path, plots=False)
    report = json.loads((tmp_path / 'half_car' / 'report.json').read_text())
    assert report['stopped'].startswith('half car: a wheel passed the flange-climb limit')
    assert report['samples'] < report['planned_samples']
    assert report['dropped'] == 0
    assert (tmp_path / 'half_car' / 'bag').is_dir()  # the run up to the event, for inspection
