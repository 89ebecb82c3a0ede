"""Shipped cases by name, everything they need inside the repository, and installed under share/."""

import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

from vmv.cli import main
from vmv.errors import ScenarioError
from vmv.shipped import resolve_case, shipped_cases

REPO = Path(__file__).resolve().parents[2]
CONFIG_FILES = sorted(
    p
    for folder in ('config', 'config/cases', 'config/studies')
    for p in (REPO / folder).glob('*.yaml')
)
# keys whose values name another file, relative to the file that holds them
_FILE_KEYS = {'path', 'half_car_contact_table', 'base'}


def _file_references(node: Any) -> list[str]:
    if isinstance(node, dict):
        found = [v for k, v in node.items() if k in _FILE_KEYS and isinstance(v, str) and v]
        return found + [r for v in node.values() for r in _file_references(v)]
    if isinstance(node, list):
        return [r for v in node for r in _file_references(v)]
    return []


def test_every_shipped_file_is_listed_once_by_name_with_its_summary(
    capsys: pytest.CaptureFixture[str],
) -> None:
    cases = shipped_cases()
    assert sorted(c.path.resolve() for c in cases) == [p.resolve() for p in CONFIG_FILES]
    assert len({c.name for c in cases}) == len(cases)  # names are unambiguous
    assert all(c.summary for c in cases)
    assert main(['cases']) == 0
    out = capsys.readouterr().out
    for case in cases:
        assert case.name in out
    assert 'true_christiansen_s1002_60' in out


@pytest.mark.parametrize('path', CONFIG_FILES, ids=lambda p: p.stem)
def test_files_a_shipped_case_names_exist_inside_the_repository(path: Path) -> None:
    references = _file_references(yaml.safe_load(path.read_text()))
    for reference in references:
        target = (path.parent / reference).resolve()
        assert target.is_relative_to(REPO), (
            f'{path.name} points outside the repository: {reference}'
        )
        assert target.is_file(), f'{path.name}: {reference} does not exist'


@pytest.mark.parametrize(
    'path', [p for p in CONFIG_FILES if p.parent.name != 'studies'], ids=lambda p: p.stem
)
def test_every_shipped_scenario_and_case_is_one_valid_format(
    path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`vmv scenario --check` accepts every shipped case (the format of vmv run, stability,
    half-car and kinematic alike) under the name it gives itself."""
    assert main(['scenario', '--check', str(path)]) == 0
    assert f"valid scenario '{path.stem}'" in capsys.readouterr().out


def test_a_shipped_case_made_unrunnable_is_refused_by_the_check(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """What would fail in simulate() is refused by `vmv scenario --check` before anything runs:
    a level under the half car (no vertical track input), a contact table that is not there."""
    text = (REPO / 'config' / 'cases' / 'true_christiansen_30.yaml').read_text()
    text = text.replace('../../data/', f'{REPO}/data/')  # the copies sit elsewhere
    cases = {
        'level': text.replace('level_amplitude_m: 0.0', 'level_amplitude_m: 0.001'),
        'table': text.replace('RSGEO_1o40.dat', 'RSGEO_1o80.dat'),
    }
    for name, body in cases.items():
        (tmp_path / f'{name}.yaml').write_text(body)
        assert main(['scenario', '--check', str(tmp_path / f'{name}.yaml')]) == 2
    err = capsys.readouterr().err
    assert 'no vertical track input' in err
    assert "no contact table file '" in err


def test_a_case_is_found_by_name_or_by_path(tmp_path: Path) -> None:
    shipped = REPO / 'config' / 'cases' / 'true_christiansen_60.yaml'
    assert resolve_case('true_christiansen_60').resolve() == shipped
    assert resolve_case('true_christiansen_60.yaml').resolve() == shipped
    own = tmp_path / 'true_christiansen_60.yaml'
    own.write_text('x')
    assert resolve_case(own) == own  # a file the user names wins over a shipped one
    with pytest.raises(ScenarioError, match=r"'nowhere_42' is neither a file nor a shipped case"):
        resolve_case('nowhere_42')
    with pytest.raises(ScenarioError, match='vmv cases'):
        resolve_case(tmp_path / 'true_christiansen_60_missing.yaml')


def test_commands_take_a_case_name_and_refuse_an_unknown_one(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(['scenario', '--check', 'true_christiansen_pipeline']) == 0
    assert "valid scenario 'true_christiansen_pipeline'" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_info:
        main(['stability', 'no_such_case'])
    assert exit_info.value.code == 2
    assert "'no_such_case' is neither a file nor a shipped case" in capsys.readouterr().err


def _pip(*args: str, cwd: Path) -> None:
    result = subprocess.run(
        [sys.executable, '-m', 'pip', *args, '--quiet', '--no-deps', '--no-index'],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=cwd,
    )
    assert result.returncode == 0, result.stderr


@pytest.mark.slow
def test_a_pip_install_finds_its_cases_and_data_under_share(tmp_path: Path) -> None:
    # a wheel installed into a new environment (pip --prefix would uninstall this checkout's
    # editable install); its dependencies come from this environment's site-packages
    _pip('wheel', '--no-build-isolation', '-w', str(tmp_path / 'wheel'), str(REPO), cwd=tmp_path)
    venv = tmp_path / 'venv'
    subprocess.run([sys.executable, '-m', 'venv', '--without-pip', str(venv)], check=True)
    wheel = next((tmp_path / 'wheel').glob('*.whl'))
    _pip('--python', str(venv / 'bin' / 'python'), 'install', str(wheel), cwd=tmp_path)
    share = venv / 'share' / 'virtual_measurement_vehicle'
    for shipped in ('config/foxglove_layout.json', 'data/dtu-rsgeo/RSGEO_1o40.dat'):
        assert (share / shipped).is_file(), shipped
    assert (share / 'data/dtu-rsgeo/COPYING.LESSER').is_file()  # the LGPL table keeps its notice
    probe = (
        'import vmv, vmv.shipped as s, vmv.scenario as sc; print(vmv.__file__); '
        "print(sc.load_scenario(s.resolve_case('true_christiansen_pipeline')).half_car_contact_table)"
    )
    dependencies = next(Path(sys.prefix).glob('lib/python*/site-packages'))
    result = subprocess.run(
        [str(venv / 'bin' / 'python'), '-c', probe],
        env=dict(os.environ, PYTHONPATH=str(dependencies)),
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    module, table = result.stdout.split()
    assert Path(module).is_relative_to(venv)  # the installed copy, not this checkout
    assert Path(table) == (share / 'data/dtu-rsgeo/RSGEO_1o40.dat').resolve()
