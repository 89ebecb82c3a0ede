"""`vmv stability` and `vmv half-car` with scenario files (config/cases/ and written here)."""

import json
from pathlib import Path

import pytest

from vmv.cli import main
from vmv.cli.stability import load_vehicle_case
from vmv.errors import ScenarioError

CASES = Path(__file__).resolve().parents[2] / 'config' / 'cases'
TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'


def _case(tmp_path: Path, body: str) -> Path:
    path = tmp_path / 'case.yaml'
    header = (
        '/**:\n  ros__parameters:\n    scenario: test\n    vehicle_model: half_car\n'
        f'    half_car_contact_table: {TABLE}\n    track:\n      level_amplitude_m: 0.0\n'
    )
    path.write_text(header + body, encoding='utf-8')
    return path


@pytest.mark.parametrize('name', ['true_christiansen_30', 'true_christiansen_60'])
def test_shipped_cases_load_and_take_the_gauge_case_by_set(name: str) -> None:
    from sim_core.vehicles.half_car import HalfCarVehicle

    scenario, vehicle = load_vehicle_case(CASES / f'{name}.yaml')
    assert scenario.name == name
    assert isinstance(vehicle, HalfCarVehicle)
    assert scenario.track.alignment_amplitude_m > 0.0
    assert scenario.run.distance_m / scenario.run.speed_m_s == pytest.approx(100.0)
    gauge = [('track.alignment_amplitude_m', 0.0), ('track.gauge_amplitude_m', 0.006)]
    scenario, _ = load_vehicle_case(CASES / f'{name}.yaml', gauge)
    assert scenario.track.gauge_amplitude_m == 0.006
    assert scenario.track.alignment_amplitude_m == 0.0


def test_stability_json_prints_both_critical_speeds(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _case(
        tmp_path,
        '    run:\n      speed_m_s: 60.0\n    stability:\n      scan_first_m_s: 100.0\n'
        '      scan_last_m_s: 160.0\n      scan_count: 4\n      ramp_m_s2: -1.0\n',
    )
    assert main(['stability', str(path), '--json']) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    v_lin, v_nl = out['linear_critical_speed_m_s'], out['nonlinear_critical_speed_m_s']
    assert 100.0 < v_lin < 160.0
    assert 40.0 < v_nl < v_lin
    assert out['speed_regime'].startswith('below' if v_nl > 60.0 else 'between')
    assert len(out['hunting_branch']['speed_m_s']) == len(out['hunting_branch']['amplitude_m'])


def test_half_car_runs_a_case(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ['half-car', str(CASES / 'true_christiansen_30.yaml')]
    assert main([*argv, '--distance-m', '60', '--json']) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out['stop_reason'] == 'completed'
    assert out['distance_m'] == pytest.approx(60.0)
    assert out['leading_lateral_amplitude_m'] > 1e-4
    # seed 002's Fig. 4(a) (10 m, 1 mm at 30 m/s) after 20 s: smaller, with a phase lag of π
    case = _case(
        tmp_path,
        '      alignment_wavelength_m: 10.0\n      alignment_amplitude_m: 0.001\n'
        '      run_in_m: 40.0\n    run:\n      speed_m_s: 30.0\n      distance_m: 1200.0\n'
        '    half_car:\n      shear_modulus_pa: 1.43836e+11\n',
    )
    assert main(['half-car', str(case), '--transient-s', '20', '--json']) == 0
    response = json.loads(capsys.readouterr().out.strip().splitlines()[-1])['response']
    assert response['period_ratio'] == '1:1'
    assert response['gain'] < 1.0
    assert abs(response['phase_rad']) > 2.8
    assert response['cycles'] == 60


@pytest.mark.parametrize(
    ('body', 'match'),
    [
        (
            '    half_car:\n      wheelset_mass_kg: -1.0\n',
            r'half_car\.wheelset_mass_kg must be > 0',
        ),
        (
            '    half_car:\n      wheel_mass: 1.0\n',
            r'unknown scenario key\(s\) half_car\.wheel_mass',
        ),
        ('    run:\n      speed_m_s: 0.0\n', r'run\.speed_m_s must be > 0'),
        ('      alignment_wavelength_m: -2.0\n', r'track\.alignment_wavelength_m must be > 0'),
        (
            '      gauge_amplitude_m: 0.02\n',
            r'track\.gauge_amplitude_m = 0\.02: half of it must stay below the flange clearance',
        ),
        ('    stability:\n      ramp_m_s2: 0.5\n', r'ramp_m_s2 must be < 0'),
        ('    vehicle_model: linear_wheelset\n', 'vehicle_model must be half_car or full_car'),
    ],
)
def test_bad_cases_are_refused_naming_the_key(tmp_path: Path, body: str, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        load_vehicle_case(_case(tmp_path, body))


def test_missing_table_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / 'case.yaml'
    path.write_text(
        '/**:\n  ros__parameters:\n    vehicle_model: half_car\n'
        '    half_car_contact_table: nowhere.dat\n',
        encoding='utf-8',
    )
    assert main(['stability', str(path), '--json']) == 2
    assert "half_car_contact_table: no contact table file '" in capsys.readouterr().err


def test_dytsi_full_car_case(capsys: pytest.CaptureFixture[str]) -> None:
    """The shipped DYTSI case is the full car; `vmv stability` gives DYTSI's linear critical
    speed (109.05 m/s from DYTSI's own Jacobians, tests/sim_core/dytsi_full_car.json) within 1 %."""
    from sim_core.bogie.full_car import FullCarModel

    path = CASES / 'dytsi_full_car.yaml'
    scenario, vehicle = load_vehicle_case(path)
    assert scenario.vehicle_model == 'full_car'
    assert isinstance(vehicle.model, FullCarModel)
    assert main(['stability', str(path), '--json']) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out['linear_critical_speed_m_s'] == pytest.approx(109.05, rel=0.01)
    assert 50.0 < out['nonlinear_critical_speed_m_s'] < 70.0
    assert main(['half-car', str(path), '--distance-m', '20', '--json']) == 0
    run = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert run['stop_reason'] == 'completed'


def test_full_car_errors_name_the_full_car_section(tmp_path: Path) -> None:
    path = tmp_path / 'case.yaml'
    path.write_text(
        "/**:\n  ros__parameters:\n    vehicle_model: full_car\n    half_car_contact_table: ''\n"
        '    track: {level_amplitude_m: 0.0}\n    full_car: {car_yaw_inertia_kg_m2: -1.0}\n',
        encoding='utf-8',
    )
    with pytest.raises(ScenarioError, match=r'full_car\.car_yaw_inertia_kg_m2'):
        load_vehicle_case(path)
