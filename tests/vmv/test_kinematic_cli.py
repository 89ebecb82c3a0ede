"""`vmv kinematic` in-process through argparse, on the shipped seed-000 case and bad files."""

import argparse
import json
import re
from pathlib import Path

import pytest

from vmv.cli.kinematic import add_parsers
from vmv.scenario import load_scenario

CASE = Path(__file__).resolve().parents[2] / 'config' / 'cases' / 'meijaard2016.yaml'


def run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog='vmv')
    add_parsers(parser.add_subparsers(dest='command', required=True))
    args = parser.parse_args(argv)
    return int(args.func(args))


def write(tmp_path: Path, body: str) -> Path:
    path = tmp_path / 'case.yaml'
    path.write_text('/**:\n  ros__parameters:\n' + body)
    return path


def test_shipped_case_prints_the_seed_wavelengths(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['kinematic', str(CASE), '--amplitudes-m', '0.05', '0.1', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['linear_wavelength_m'] == pytest.approx(9.170236982, rel=1e-6)
    assert out['closed_form_linear_wavelength_m'] == pytest.approx(9.170236982, rel=1e-9)
    assert out['amplitude_m'] == [0.05, 0.1]
    assert len(out['wavelength_m']) == 2
    assert out['wavelength_m'][1] / out['linear_wavelength_m'] - 1.0 == pytest.approx(
        0.01345, abs=1e-4
    )


def test_text_output_and_roller_rig(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = write(
        tmp_path, '    kinematic:\n      support: roller_rig\n      roller_radius_m: 1\n'
        '      amplitudes_m: [0.01]\n',
    )  # fmt: skip
    assert run(['kinematic', str(path)]) == 0
    text = capsys.readouterr().out
    assert 'linear wavelength 8.3659469' in text  # Eq. (22) with R = 1 m


@pytest.mark.parametrize(
    ('body', 'match'),
    [
        (
            '    kinematic:\n      cone_angle_deg: 5.0\n',
            r'unknown scenario key\(s\) kinematic.cone_angle_deg',
        ),
        ("    kinematic:\n      rolling_radius_m: '0.45'\n", 'kinematic.rolling_radius_m must be'),
        ('    kinematic:\n      support: curve\n', 'kinematic.support must be'),
        ('    kinematic:\n      amplitudes_m: [0.01, -0.02]\n', 'kinematic.amplitudes_m must be'),
        ('    kinematic:\n      amplitudes_m: 0.01\n', 'kinematic.amplitudes_m must be a list'),
        (
            '    kinematic:\n      rail_profile_radius_m: 0.8\n',
            'must exceed rail_profile_radius_m',
        ),
        ('    kinematic:\n      contact_half_distance_m: -0.75\n', 'contact_half_distance_m must'),
        (
            '    kinematic:\n      profiles: tabulated\n      wheel: nowhere.prw\n',
            "kinematic.wheel profile 'nowhere.prw' is neither",
        ),
    ],
)
def test_bad_cases_are_refused_naming_the_key(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], body: str, match: str
) -> None:
    path = write(tmp_path, body)
    assert run(['kinematic', str(path), '--json']) == 2
    err = capsys.readouterr().err
    assert err.startswith('vmv kinematic: error:')
    assert re.search(match, err), err


def test_tabulated_s1002_on_60e1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = write(tmp_path, '    kinematic:\n      profiles: tabulated\n      wheel: s1002\n')
    assert run(['kinematic', str(path), '--amplitudes-m', '0.0002', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert 11.0 < out['linear_wavelength_m'] < 11.4  # before the contact jump at 0.3 mm
    assert out['wavelength_m'][0] == pytest.approx(out['linear_wavelength_m'], rel=0.02)


def test_amplitude_beyond_the_profiles_is_an_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['kinematic', str(CASE), '--amplitudes-m', '0.4']) == 2
    assert 'left the circular profile' in capsys.readouterr().err


def test_the_shipped_case_is_a_scenario() -> None:
    case = load_scenario(CASE).kinematic
    assert case.support == 'tangent'
    assert case.contact_half_distance_m == 0.75
    assert case.amplitudes_m[-1] == 0.1


def test_registered_on_the_vmv_command_line(capsys: pytest.CaptureFixture[str]) -> None:
    from vmv.cli import main

    assert main(['kinematic', str(CASE), '--amplitudes-m', '0.01', '--json']) == 0
    assert json.loads(capsys.readouterr().out)['wavelength_m'][0] > 9.17
