"""`vmv contact` and `vmv conicity` in-process through argparse (no `vmv` executable needed)."""

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

from vmv.cli.contact import add_parsers

DATA = Path(__file__).resolve().parents[1] / 'data'


def run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog='vmv')
    add_parsers(parser.add_subparsers(dest='command', required=True))
    args = parser.parse_args(argv)
    return int(args.func(args))


def test_contact_json_for_s1002_on_60e1_is_physically_sensible(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert run(['contact', '--wheel', 's1002', '--rail', '60e1', '--cant', '40', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    y = np.array(out['y_m'])
    assert y.size == 481  # ±12 mm at 0.05 mm
    for name in ('delta_r_m', 'r_left_m', 'r_right_m', 'contact_angle_left_rad',
                 'contact_angle_right_rad', 'roll_rad'):  # fmt: skip
        assert len(out[name]) == y.size
    delta_r = np.array(out['delta_r_m'])
    np.testing.assert_array_equal(delta_r, -delta_r[::-1])
    assert np.all(delta_r[(y > 0) & (y < 6e-3)] > 0.0)  # y > 0 to the left: Δr > 0
    centre = int(np.argmin(np.abs(y)))
    assert out['r_left_m'][centre] == pytest.approx(0.46, abs=3e-4)  # near the tape circle
    assert 5e-3 < out['flange_contact_left_y_m'] < 8e-3
    assert out['flange_contact_right_y_m'] == -out['flange_contact_left_y_m']


def test_conicity_json_for_s1002_on_60e1_1_in_40(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ['conicity', '--wheel', 's1002', '--rail', '60e1', '--cant', '40', '--json']
    assert run(argv) == 0
    out = json.loads(capsys.readouterr().out)
    amplitude = np.array(out['amplitude_m'])
    tan_e = np.array(out['tan_gamma_e'])
    assert tan_e[np.argmin(np.abs(amplitude - 3e-3))] == pytest.approx(0.18, abs=0.02)
    # The default amplitudes stop where the valid Δr range (short of flange climb) ends.
    assert 5e-3 <= amplitude.max() < 7e-3


def test_conicity_from_a_dr_table_reproduces_en15302_e1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    values = (DATA / 'en15302' / 'dr_ce_E1.dat').read_text().split()
    table = tmp_path / 'dr.txt'
    rows = [f'{-6.8 + 0.1 * k:.1f} {v}' for k, v in enumerate(values)]
    table.write_text('# y [mm]  Δr [mm]\n' + '\n'.join(rows) + '\n')
    assert (
        run(['conicity', '--dr-table', str(table), '--amplitudes-mm', '1', '3', '5', '--json'])
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out['tan_gamma_e'] == pytest.approx([0.125, 0.188, 0.254], abs=0.008)


def test_text_output_and_table_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / 'table.txt'
    assert (
        run(['contact', '--y-max-mm', '3', '--step-mm', '0.5', '--table-file', str(target)]) == 0
    )
    lines = [line for line in target.read_text().splitlines() if not line.startswith('#')]
    assert len(lines) == 13
    assert run(['conicity', '--amplitudes-mm', '3']) == 0
    assert '3.00' in capsys.readouterr().out


@pytest.mark.parametrize('command', ['contact', 'conicity'])
def test_plots_are_written(command: str, tmp_path: Path) -> None:
    pytest.importorskip('matplotlib')
    target = tmp_path / f'{command}.png'
    assert run([command, '--y-max-mm', '4', '--step-mm', '0.1', '--plot', str(target)]) == 0
    assert target.stat().st_size > 1000


def test_bad_input_gives_exit_code_2_and_a_reason(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert run(['contact', '--wheel', 's1003']) == 2
    assert 'neither a built-in name nor a file' in capsys.readouterr().err
    assert run(['contact', '--r0-mm', '0.46']) == 2  # a radius of 0.46 given as mm
    assert 'nominal_radius_m must be between' in capsys.readouterr().err
    table = tmp_path / 'dr.txt'
    table.write_text('-1 -0.3\n0 0\n1 x\n')
    assert run(['conicity', '--dr-table', str(table)]) == 2
    assert 'dr.txt:3: expected two numbers' in capsys.readouterr().err
    assert run(['conicity', '--amplitudes-mm', '20']) == 2
    assert 'beyond the Δr table' in capsys.readouterr().err
    with pytest.raises(SystemExit):
        run(['conicity', '--cant', 'steep'])
