"""The extra sensors through a run: refused where the vehicle cannot give them, published only
when enabled (a default run's measurement is byte for byte what it was), recorded in the bag,
and scored in the report's sensor ablation."""

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bags import Joints, joints_cdr, read_run_bag
from inverse.metrics import band_sums
from vmv.cli import main
from vmv.messages import WHEELSET_JOINTS, step_messages, step_records
from vmv.offline import run_offline
from vmv.report import build_report, count_losses
from vmv.scenario import parse_scenario, scenario_from_flat
from vmv.sensor_ablation import ABLATION_BANDS, ablation_entry, pooled_ablation

REPO = Path(__file__).resolve().parents[2]
ACCELERATION = {
    'sensor.axlebox_lateral_acceleration': True,
    'sensor.axlebox_lateral_acceleration_noise_std_m_s2': 0.05,
}
FLAT = {
    'run.distance_m': 700.0,
    'track.alignment_wavelength_m': 17.0,
    'sensor.lateral_noise_std_m': 2e-4,
    'sensor.yaw_noise_std_rad': 1e-4,
}


@pytest.mark.parametrize('vehicle', ['linear_wheelset', 'nonlinear_wheelset'])
def test_scenario_check_refuses_a_frame_gyro_without_a_frame(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], vehicle: str
) -> None:
    table = REPO / 'data/dtu-rsgeo/RSGEO_1o40.dat'
    file = tmp_path / 'gyro.yaml'
    file.write_text(
        '/**:\n  ros__parameters:\n'
        f'    vehicle_model: {vehicle}\n'
        + (f'    half_car_contact_table: {table}\n' if vehicle != 'linear_wheelset' else '')
        + '    sensor:\n      frame_yaw_rate: true\n'
    )
    assert main(['scenario', '--check', str(file)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert (
        f'sensor.frame_yaw_rate needs a bogie frame, and vehicle_model {vehicle} has none' in err
    )
    # the accelerometer is there on every wheelset
    file.write_text(file.read_text().replace('frame_yaw_rate', 'axlebox_lateral_acceleration'))
    assert main(['scenario', '--check', str(file)]) == 0


def test_a_default_measurement_is_the_wheelset_joints_byte_for_byte() -> None:
    """Without extra sensors the measurement is the three wheelset joints, each message the
    encoding of the record's values; with the accelerometer one name more, its value in
    position and NaN velocity."""
    plain = scenario_from_flat(FLAT).simulate()
    messages = step_messages(plain)[1]
    for k in (0, 17, plain.samples - 1):
        m, v = plain.measured[k], plain.vertical_measured[k]
        expected = Joints(
            stamp_ns=int(plain.stamps_ns[k]),
            names=WHEELSET_JOINTS,
            positions=(float(m[0]), float(m[1]), float(v[0])),
            velocities=(float(m[2]), float(m[3]), float(v[1])),
        )
        assert messages[k] == joints_cdr(expected)
    record = scenario_from_flat({**FLAT, **ACCELERATION}).simulate()
    assert step_messages(record)[1][5] != messages[5]
    assert record.extra_measured is not None
    m, v = record.measured[5], record.vertical_measured[5]
    extended = Joints(
        stamp_ns=int(record.stamps_ns[5]),
        names=(*WHEELSET_JOINTS, 'wheelset_1/lateral_acceleration'),
        positions=(float(m[0]), float(m[1]), float(v[0]), float(record.extra_measured[5, 1])),
        velocities=(float(m[2]), float(m[3]), float(v[1]), float('nan')),
    )
    assert step_messages(record)[1][5] == joints_cdr(extended)
    # what the simulator node publishes (step_records) is the same, the state noise-free
    measurement, _, state, _ = step_records(record, 5)
    assert joints_cdr(measurement) == step_messages(record)[1][5]
    assert joints_cdr(state) == step_messages(record)[3][5]
    assert record.extra_states is not None
    assert state.positions[3] == record.extra_states[5, 1]


@pytest.fixture(scope='module')
def runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any], dict[str, Any]]:
    out = tmp_path_factory.mktemp('runs')
    plain = run_offline(scenario_from_flat({**FLAT, 'scenario': 'plain'}), out, plots=False)[1]
    scenario = scenario_from_flat({**FLAT, **ACCELERATION, 'scenario': 'sensors'})
    folder, report = run_offline(scenario, out, plots=False)
    return folder, plain, report


def test_the_report_scores_each_sensor_set_and_the_base_is_the_run_without_them(
    runs: tuple[Path, dict[str, Any], dict[str, Any]],
) -> None:
    folder, plain, report = runs
    ablation = report['estimators']['kalman_full']['alignment']['sensor_ablation']
    assert set(ablation) == {'base', 'axlebox_lateral_acceleration'}
    assert ablation['axlebox_lateral_acceleration']['sensors'] == ['axlebox_lateral_acceleration']
    full = report['estimators']['kalman_full']['alignment']['bands']
    for band in ('D1', '3-8'):
        base = ablation['base']['bands'][band]
        assert base == plain['estimators']['kalman_full']['alignment']['bands'][band]
        assert ablation['axlebox_lateral_acceleration']['bands'][band] == full[band]
    # the other estimators use none: their figures are the run's without the sensor
    for method in ('kinematic', 'wiener', 'kalman_rts'):
        entry = report['estimators'][method]['alignment']
        assert 'sensor_ablation' not in entry
        assert entry['bands'] == plain['estimators'][method]['alignment']['bands']
    assert 'sensor_ablation' not in plain['estimators']['kalman_full']['alignment']
    on_disk = json.loads((folder / 'report.json').read_text())['estimators']['kalman_full']
    assert on_disk['alignment']['sensor_ablation'] == ablation
    markdown = (folder / 'report.md').read_text()
    nrmse = ablation['base']['bands']['D1']['nrmse']
    assert f'| lateral displacement and yaw only (base) | {nrmse:.3g} |' in markdown


def test_the_bag_holds_the_sensor_and_its_report_is_the_offline_one(
    runs: tuple[Path, dict[str, Any], dict[str, Any]],
) -> None:
    folder, _, report = runs
    bag = read_run_bag(folder / 'bag')
    series = bag.joints['/vehicle/measurement']
    assert series.names == (*WHEELSET_JOINTS, 'wheelset_1/lateral_acceleration')
    assert np.all(np.isfinite(series.position('wheelset_1/lateral_acceleration')))
    scenario = parse_scenario(bag.custom_data['vmv/scenario'])
    again = build_report(bag, scenario, count_losses(bag, scenario))
    assert (
        again['estimators']['kalman_full']['alignment']['sensor_ablation']
        == report['estimators']['kalman_full']['alignment']['sensor_ablation']
    )


def test_a_sensor_set_unavailable_in_one_section_is_unavailable_pooled() -> None:
    """Sections' sums add; a set one section could not estimate is reported with its reason."""
    rng = np.random.default_rng(2)
    truth, estimate = rng.standard_normal((2, 4000)) * 1e-3
    first, second = (
        band_sums(truth[part], estimate[part], 0.25, ABLATION_BANDS)
        for part in (slice(0, 2000), slice(2000, None))
    )
    method = 'kalman_full'
    pooled = pooled_ablation(
        [
            {method: {'base': first, 'axlebox_lateral_acceleration': first}},
            {method: {'base': second, 'axlebox_lateral_acceleration': 'diverged at s = 12 m'}},
        ]
    )
    base = pooled[method]['base']
    assert not isinstance(base, str)
    assert base['D1'].n == 4000
    assert base['D1'].error_sq == pytest.approx(first['D1'].error_sq + second['D1'].error_sq)
    scenario = scenario_from_flat({**FLAT, **ACCELERATION})
    entry = ablation_entry(scenario, method, pooled[method])
    assert entry['axlebox_lateral_acceleration'] == {
        'sensors': ['axlebox_lateral_acceleration'],
        'unavailable': 'diverged at s = 12 m',
    }
    assert entry['base']['sensors'] == []
    assert set(entry['base']['bands']) == {'D1', '3-8'}
