"""`vmv rim …` in-process through argparse (no `vmv` executable needed)."""

import argparse
import json
import math
from pathlib import Path

import pytest

from sim_core.rim.params import RimParameters
from vmv.cli.rim import add_parsers


def run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog='vmv')
    add_parsers(parser.add_subparsers(dest='command', required=True))
    args = parser.parse_args(argv)
    return int(args.func(args))


def test_dispersion_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['rim', 'dispersion', '--json', '--radius-m', 'inf', '--points', '50']) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out['wavenumber_1_m']) == len(out['phase_velocity_m_s']) == 50
    assert len(out['group_velocity_m_s']) == 50
    p = RimParameters()
    ei, rho_a, c = p.bending_stiffness_n_m2, p.mass_per_length_kg_m, p.foundation_n_per_m2
    assert out['critical_phase_velocity_m_s'] == pytest.approx((4 * c * ei / rho_a**2) ** 0.25)
    assert min(out['phase_velocity_m_s']) >= out['critical_phase_velocity_m_s']


def test_dispersion_beyond_buckling_is_an_error(capsys: pytest.CaptureFixture[str]) -> None:
    # N0 = −2.6e7 N is 0.95 of 2√(cEI); with the curvature force EI/R² on top the rim buckles
    assert run(['rim', 'dispersion', '--json', '--normal-force-n=-2.6e7']) == 2
    assert 'buckling' in capsys.readouterr().err


def test_deflection_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert (
        run(['rim', 'deflection', '--json', '--points', '1001', '--foundation-n-per-m2', '2.26e7'])
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    (case,) = out['cases']
    phi = out['angle_rad']
    radius = 0.4325
    reaction = sum(
        0.5 * (a + b) * (phi[i + 1] - phi[i]) * radius
        for i, (a, b) in enumerate(zip(case['curved_m'][:-1], case['curved_m'][1:], strict=True))
    )
    assert 2.26e7 * reaction == pytest.approx(1.2e5, rel=1e-4)
    assert case['curved_m'][500] > case['straight_m'][500] > 0


def test_moving_load_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert (
        run(['rim', 'moving-load', '--json', '--speed-ratio', '1.5', '--frequency-ratio', '0'])
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out['region'] == 3
    assert len(out['propagating_wavenumbers']) == 4
    assert out['critical_speed'] == pytest.approx(1.0)
    assert (
        run(['rim', 'moving-load', '--json', '--normal-force-b', '-0.36', '--speed-ratio', '0.7'])
        == 0
    )
    assert json.loads(capsys.readouterr().out)['critical_speed'] == pytest.approx(0.8)


def test_corrugation_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['rim', 'corrugation', '--json', '--speed-m-s', '20']) == 0
    out = json.loads(capsys.readouterr().out)
    k = 2 * math.pi / 0.05
    rho = 1 / (50e-6 * k**2)
    assert out['radius_of_curvature_m'] == pytest.approx(rho)
    assert out['rigid_trough_acceleration_m_s2'] == pytest.approx(20**2 / (rho - 0.46))
    assert not out['bridging']


def test_errors(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['rim', 'dispersion', '--k-min-per-m', '0']) == 2
    assert 'wavenumber_1_m must be finite and > 0' in capsys.readouterr().err
    assert run(['rim', 'corrugation', '--amplitude-m', '-1']) == 2
    assert 'amplitude_m must be > 0' in capsys.readouterr().err
    with pytest.raises(SystemExit):
        run(['rim', 'deflection', '--points', '2'])
    with pytest.raises(SystemExit):
        run(['rim'])


@pytest.mark.parametrize('command', ['deflection', 'dispersion', 'moving-load', 'corrugation'])
def test_plots_are_written(command: str, tmp_path: Path) -> None:
    pytest.importorskip('matplotlib')
    target = tmp_path / f'{command}.png'
    assert run(['rim', command, '--plot', str(target)]) == 0
    assert target.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
