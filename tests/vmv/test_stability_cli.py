"""`vmv stability` and `vmv half-car` with the case files of config/cases/."""

import json
from pathlib import Path

import pytest

from vmv.cli import main
from vmv.errors import ScenarioError
from vmv.stability_cli import load_half_car_case

CASES = Path(__file__).resolve().parents[2] / 'config' / 'cases'
TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'


def _case(tmp_path: Path, body: str) -> Path:
    path = tmp_path / 'case.yaml'
    header = f'/**:\n  ros__parameters:\n    scenario: test\n    half_car:\n      contact:\n        table: rsgeo\n        path: {TABLE}\n'
    path.write_text(header + body, encoding='utf-8')
    return path


@pytest.mark.parametrize('name', ['true_christiansen_30', 'true_christiansen_60'])
def test_shipped_cases_load_with_centreline_and_gauge_variants(name: str) -> None:
    case = load_half_car_case(CASES / f'{name}.yaml')
    assert case.name == name
    assert {'base', 'centreline', 'gauge'} <= set(case.tracks)
    assert case.tracks['gauge'].gauge_amplitude_m > 0.0
    assert case.tracks['gauge'].alignment_amplitude_m == 0.0
    assert case.distance_m / case.speed_m_s == pytest.approx(100.0)


def test_stability_json_prints_both_critical_speeds(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _case(
        tmp_path,
        '      speed_m_s: 60.0\n      stability:\n        scan_speeds_m_s: [100.0, 160.0, 4]\n'
        '        ramp_m_s2: -1.0\n',
    )
    assert main(['stability', str(path), '--json']) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    v_lin, v_nl = out['linear_critical_speed_m_s'], out['nonlinear_critical_speed_m_s']
    assert 100.0 < v_lin < 160.0
    assert 40.0 < v_nl < v_lin
    assert out['speed_regime'].startswith('below' if v_nl > 60.0 else 'between')
    assert len(out['hunting_branch']['speed_m_s']) == len(out['hunting_branch']['amplitude_m'])


def test_half_car_runs_a_case(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ['half-car', str(CASES / 'true_christiansen_30.yaml'), '--variant', 'centreline']
    assert main([*argv, '--distance-m', '60', '--json']) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out['stop_reason'] == 'completed'
    assert out['distance_m'] == pytest.approx(60.0)
    assert out['leading_lateral_amplitude_m'] > 1e-4
    # seed 002's Fig. 4(a) (10 m, 1 mm at 30 m/s) after 20 s: smaller, with a phase lag of π
    case = _case(
        tmp_path,
        '      speed_m_s: 30.0\n      distance_m: 1200.0\n      vehicle:\n'
        '        shear_modulus_pa: 1.43836e+11\n      track:\n'
        '        alignment_wavelength_m: 10.0\n        alignment_amplitude_m: 0.001\n'
        '        run_in_m: 40.0\n',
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
            '      vehicle:\n        wheelset_mass_kg: -1.0\n',
            r'half_car\.vehicle\.wheelset_mass_kg must be > 0',
        ),
        (
            '      vehicle:\n        wheel_mass: 1.0\n',
            r'unknown key half_car\.vehicle\.wheel_mass',
        ),
        ('      speed: 30.0\n', r'unknown key half_car\.speed'),
        ('      speed_m_s: 0.0\n', r'half_car\.speed_m_s must be finite and > 0'),
        (
            '      track:\n        alignment_wavelength_m: -2.0\n',
            r'half_car\.track\.alignment_wavelength_m must be > 0',
        ),
        (
            '      variants:\n        gauge:\n          gauge_amplitude_m: 0.02\n',
            r'half_car\.variants\.gauge\.gauge_amplitude_m .* flange clearance',
        ),
        (
            '      stability:\n        ramp_m_s2: 0.5\n',
            r'half_car\.stability\.ramp_m_s2 must be < 0',
        ),
    ],
)
def test_bad_cases_are_refused_naming_the_key(tmp_path: Path, body: str, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        load_half_car_case(_case(tmp_path, body))


def test_missing_table_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / 'case.yaml'
    path.write_text(
        '/**:\n  ros__parameters:\n    half_car:\n      contact:\n        table: rsgeo\n'
        '        path: nowhere.dat\n',
        encoding='utf-8',
    )
    assert main(['stability', str(path), '--json']) == 2
    assert 'half_car.contact' in capsys.readouterr().err


def test_dytsi_full_car_case(capsys: pytest.CaptureFixture[str]) -> None:
    """The shipped DYTSI case is the full car; `vmv stability` gives DYTSI's linear critical
    speed (109.05 m/s from DYTSI's own Jacobians, tests/sim_core/dytsi_full_car.json) within 1 %."""
    from sim_core.full_car import FullCarModel

    path = CASES / 'dytsi_full_car.yaml'
    case = load_half_car_case(path)
    assert case.vehicle == 'full_car'
    assert isinstance(case.model, FullCarModel)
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
        '/**:\n  ros__parameters:\n    full_car:\n      contact: {table: s1002_60e1}\n'
        '      vehicle: {car_yaw_inertia_kg_m2: -1.0}\n',
        encoding='utf-8',
    )
    with pytest.raises(ScenarioError, match=r'full_car\.vehicle\.car_yaw_inertia_kg_m2'):
        load_half_car_case(path)
    path.write_text(
        '/**:\n  ros__parameters:\n    full_car: {}\n    half_car: {}\n', encoding='utf-8'
    )
    with pytest.raises(ScenarioError, match='one half_car or full_car section'):
        load_half_car_case(path)
