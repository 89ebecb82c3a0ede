"""`vmv invert`: a half-car scenario simulated, one window inverted, the verdict printed."""

import json
from pathlib import Path

import pytest

from vmv.cli import main

TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'


def _scenario(tmp_path: Path, vehicle: str = 'half_car', noise: float = 1e-4) -> Path:
    path = tmp_path / 'scenario.yaml'
    path.write_text(
        '/**:\n  ros__parameters:\n    scenario: invert_test\n'
        f'    vehicle_model: {vehicle}\n    half_car_contact_table: {TABLE}\n'
        '    run: {speed_m_s: 30.0, distance_m: 240.0, spacing_m: 0.25}\n'
        '    track: {alignment_wavelength_m: 20.0, alignment_amplitude_m: 0.003,\n'
        '            gauge_amplitude_m: 0.0, level_amplitude_m: 0.0}\n'
        f'    sensor: {{lateral_noise_std_m: {noise}, yaw_noise_std_rad: {noise}, seed: 4}}\n'
    )
    return path


def test_invert_recovers_the_scenario_track_and_prints_json_last(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ['invert', str(_scenario(tmp_path)), '--starts', '1', '--wavelength-m', '20']
    assert main([*argv, '--components', 'alignment', '--json']) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[1].startswith('verdict: unique')
    report = json.loads(lines[-1])
    assert report['unique'] is True
    assert report['wavelength_source'] == 'given'
    assert report['s_start_m'] == pytest.approx(200.0)
    best = report['alternatives'][0]
    assert set(best['params_m']) == {'alignment_sin_m', 'alignment_cos_m', 'wavelength_m'}
    # the scenario's own track lies inside the confidence region of the fit
    assert report['truth']['delta_chi2_to_best'] <= report['delta_chi2']
    assert best['params_m']['wavelength_m'] == pytest.approx(20.0, abs=0.1)
    assert report['simulator_calls'] > 5


@pytest.mark.parametrize(
    ('vehicle', 'noise', 'match'),
    [
        ('linear_wheelset', 1e-4, 'vehicle_model must be half_car'),
        ('half_car', 0.0, 'needs the noise: sensor.lateral_noise_std_m'),
    ],
)
def test_invert_refuses_what_it_cannot_judge(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], vehicle: str, noise: float, match: str
) -> None:
    assert main(['invert', str(_scenario(tmp_path, vehicle, noise))]) == 2
    assert match in capsys.readouterr().err
