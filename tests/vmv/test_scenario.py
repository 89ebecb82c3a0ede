"""Scenario files: round trip, and bad input rejected with the key, expectation and value."""

import shutil
from pathlib import Path

import pytest

from vmv import Scenario, ScenarioError, load_scenario, scenario_from_flat, scenario_to_yaml
from vmv.scenario import parse_scenario

REPO = Path(__file__).resolve().parents[2]


def test_written_scenario_reads_back_identically(tmp_path: Path) -> None:
    scenario = scenario_from_flat(
        {'scenario': 'x1', 'track.alignment_amplitude_m': 0.004, 'run.speed_m_s': 45}
    )
    path = tmp_path / 's.yaml'
    path.write_text(scenario_to_yaml(scenario))
    assert load_scenario(path) == scenario
    assert scenario.run.speed_m_s == 45.0


def test_shipped_scenarios_are_valid() -> None:
    files = sorted((REPO / 'config').glob('*.yaml'))
    assert files, 'config/ holds no scenario'
    for path in files:
        assert isinstance(load_scenario(path), Scenario)


def test_node_sections_override_the_wildcard(tmp_path: Path) -> None:
    path = tmp_path / 's.yaml'
    path.write_text(
        '/**:\n  ros__parameters:\n    run: {speed_m_s: 20.0}\n'
        'estimator:\n  ros__parameters:\n    estimator: {method: raw}\n    use_sim_time: true\n'
    )
    scenario = load_scenario(path)
    assert (scenario.run.speed_m_s, scenario.estimator.method) == (20.0, 'raw')


@pytest.mark.parametrize(
    ('values', 'match'),
    [
        ({'track.wavelength_m': 3.0}, 'unknown scenario key\\(s\\) track.wavelength_m'),
        ({'run.speed_m_s': 'fast'}, "run.speed_m_s must be of type float, got 'fast' \\(str\\)"),
        ({'run.speed_m_s': True}, 'run.speed_m_s must be of type float, got True'),
        ({'run.speed_m_s': 0.0}, 'run.speed_m_s must be > 0, got 0.0'),
        ({'run.speed_m_s': -3.0}, 'run.speed_m_s must be > 0, got -3.0'),
        ({'track.alignment_wavelength_m': 0.0}, 'track.alignment_wavelength_m must be > 0'),
        ({'vehicle.mass_kg': -1022.0}, 'vehicle.mass_kg must be > 0, got -1022.0'),
        ({'vehicle.mass_kg': float('nan')}, 'vehicle.mass_kg must be finite, got nan'),
        ({'sensor.seed': 1.5}, 'sensor.seed must be of type int, got 1.5'),
        (
            {'estimator.method': 'magic'},
            "estimator.method must be one of \\['raw', 'kinematic', 'kalman', 'unscented'\\], got 'magic'",
        ),
        ({'track_model': 'bumpy'}, "track_model must be one of \\['sinusoidal', 'random'\\]"),
        ({'scenario': '../escape'}, 'scenario must be a folder name'),
        ({'pipeline.real_time_factor': -1.0}, 'pipeline.real_time_factor must be >= 0'),
    ],
)
def test_bad_values_are_rejected(values: dict[str, object], match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        scenario_from_flat(values)


@pytest.mark.parametrize(
    ('text', 'match'),
    [
        ('run: {speed_m_s: 3}\n', "unknown top-level key 'run'"),
        ('/**: {speed: 3}\n', 'must hold exactly one key, ros__parameters'),
        ('/**: [1, 2\n', 'not valid YAML'),
        ('- 1\n', 'expected a ROS 2 params file'),
    ],
)
def test_malformed_files_are_rejected_with_the_file_name(
    tmp_path: Path, text: str, match: str
) -> None:
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ScenarioError, match=match) as info:
        load_scenario(path)
    assert str(path) in str(info.value)


def test_a_relative_contact_table_is_relative_to_the_scenario_file(tmp_path: Path) -> None:
    folder = tmp_path / 'cases'
    folder.mkdir()
    (folder / 'car.yaml').write_text(
        '/**:\n  ros__parameters:\n    vehicle_model: half_car\n'
        '    half_car_contact_table: ../tables/rsgeo.dat\n'
    )
    with pytest.raises(
        ScenarioError, match=r"half_car_contact_table: no contact table file '.*/tables/rsgeo.dat'"
    ):
        load_scenario(folder / 'car.yaml')  # refused before anything runs
    (tmp_path / 'tables').mkdir()
    (tmp_path / 'tables' / 'rsgeo.dat').write_text('')
    with pytest.raises(ScenarioError, match='expected a header and at least two rows'):
        load_scenario(folder / 'car.yaml')  # not a table: refused before anything runs
    shutil.copy(
        Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat',
        tmp_path / 'tables' / 'rsgeo.dat',
    )
    scenario = load_scenario(folder / 'car.yaml')
    assert scenario.half_car_contact_table == str((tmp_path / 'tables' / 'rsgeo.dat').resolve())


def test_a_file_without_a_name_is_named_after_the_file(tmp_path: Path) -> None:
    """Never silently 'demo' (whose run folder it would overwrite)."""
    path = tmp_path / 'curve_survey.yaml'
    path.write_text('/**:\n  ros__parameters:\n    run: {speed_m_s: 20.0}\n')
    assert load_scenario(path).name == 'curve_survey'
    (tmp_path / 'bad name.yaml').write_text(path.read_text())
    with pytest.raises(ScenarioError, match='scenario must be a folder name'):
        load_scenario(tmp_path / 'bad name.yaml')
    with pytest.raises(ScenarioError, match='no scenario key'):
        parse_scenario(path.read_text(), 'bag')
