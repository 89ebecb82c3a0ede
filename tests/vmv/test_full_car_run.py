"""The full car as the pipeline's vehicle (vehicle_model: full_car), the sensor on any wheelset."""

from pathlib import Path

import numpy as np
import pytest

from sim_core import ParameterError
from vmv import ScenarioError, scenario_from_flat
from vmv.offline import run_offline

TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
BASE = {
    'scenario': 'full_car',
    'vehicle_model': 'full_car',
    'half_car_contact_table': str(TABLE),
    'run.distance_m': 600.0,
    'track.alignment_wavelength_m': 150.0,
    'track.gauge_amplitude_m': 0.0,
    'track.level_amplitude_m': 0.0,
}


def test_full_car_drives_the_pipeline(tmp_path: Path) -> None:
    scenario = scenario_from_flat(BASE)
    _, report = run_offline(scenario, tmp_path, plots=False, bag=False)
    assert report['samples'] == scenario.run.samples
    assert report['dropped'] == 0
    # far below the kinematic frequency the wheelset follows the centreline
    assert report['response']['period_ratio'] == '1:1'
    assert report['response']['gain'] == pytest.approx(1.0, abs=0.1)
    # DYTSI's linear critical speed (tests/sim_core/dytsi_full_car.json)
    assert report['critical_speed_m_s'] == pytest.approx(109.05, rel=0.01)


def test_the_sensor_sits_on_the_measuring_wheelset(tmp_path: Path) -> None:
    """Each wheelset, placed at s on the grid, meets the same track: on a long wavelength all
    four measure nearly the same lateral history, and the record is that of the chosen one."""
    measured = []
    for wheelset in (1, 4):
        scenario = scenario_from_flat(
            BASE | {'full_car.measuring_wheelset': wheelset, 'sensor.lateral_noise_std_m': 0.0}
        )
        record = scenario.simulate()
        measured.append(record.states[:, 0])
    tail = slice(len(measured[0]) // 2, None)
    amplitude = np.max(np.abs(measured[0][tail]))
    assert amplitude > 1e-3
    # the same track under both: the histories differ by the vehicle's lag, far below the motion
    assert np.max(np.abs(measured[0][tail] - measured[1][tail])) < 0.2 * amplitude
    assert not np.allclose(measured[0], measured[1])


def test_full_car_parameters_are_validated_by_name() -> None:
    with pytest.raises((ScenarioError, ParameterError), match='measuring_wheelset'):
        scenario_from_flat(BASE | {'full_car.measuring_wheelset': 5})
    with pytest.raises((ScenarioError, ParameterError), match='car_mass_kg'):
        scenario_from_flat(BASE | {'full_car.car_mass_kg': -1.0})
