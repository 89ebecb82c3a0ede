"""The offline pipeline writes the run folder of DESIGN.md with physically sensible metrics."""

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader

from bags import TOPICS, read_run_bag
from vmv import load_scenario, scenario_from_flat
from vmv.cli import main
from vmv.errors import PipelineError
from vmv.offline import run_offline

REPO = Path(__file__).resolve().parents[2]
BAND_KEYS = {'rms_error_m', 'nrmse', 'correlation', 'gain', 'phase_rad', 'coherence', 'verdict'}


@pytest.fixture(scope='module')
def offline_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    scenario = scenario_from_flat(
        {
            'scenario': 'offline',
            'run.distance_m': 600.0,
            'track.alignment_wavelength_m': 20.0,
            'track.gauge_amplitude_m': 0.002,
            'track.gauge_wavelength_m': 6.0,
            'sensor.lateral_noise_std_m': 5e-5,
            'sensor.yaw_noise_std_rad': 5e-6,
        }
    )
    return run_offline(scenario, tmp_path_factory.mktemp('runs'))


def test_run_folder_layout_and_report_keys(offline_run: tuple[Path, dict[str, Any]]) -> None:
    folder, report = offline_run
    assert {p.name for p in folder.iterdir()} >= {
        'bag',
        'scenario.yaml',
        'report.json',
        'report.md',
    }
    assert json.loads((folder / 'report.json').read_text()) == json.loads(json.dumps(report))
    for key in (
        'scenario',
        'speed_m_s',
        'distance_m',
        'samples',
        'dropped',
        'duplicated',
        'out_of_order',
    ):
        assert key in report
    assert set(report['response']) >= {'period_ratio', 'gain', 'phase_rad', 'chaotic'}
    for method in ('kinematic', 'raw'):
        entry = report['estimators'][method]
        assert set(entry['alignment']['bands']) == {'D1', 'D2', '3-8', '8-15', '15-25'}
        for band in entry['alignment']['bands'].values():
            assert set(band) >= BAND_KEYS
        assert entry['gauge']['observable'] is False
    assert (report['dropped'], report['duplicated'], report['out_of_order']) == (0, 0, 0)


def test_bag_holds_every_topic_once_per_sample(offline_run: tuple[Path, dict[str, Any]]) -> None:
    folder, report = offline_run
    bag = read_run_bag(folder / 'bag')
    for topic in TOPICS:
        if topic.on_grid:
            assert bag.message_counts[topic.name] == report['samples'], topic.name
    assert bag.message_counts['/diagnostics'] >= report['samples'] // 120
    with (folder / 'bag' / 'offline.mcap').open('rb') as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    assert {c.topic for c in summary.channels.values()} == {t.name for t in TOPICS}
    assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}


def test_physics_of_the_report(offline_run: tuple[Path, dict[str, Any]]) -> None:
    _, report = offline_run
    kinematic = report['estimators']['kinematic']['alignment']
    raw = report['estimators']['raw']['alignment']
    # 20 m is twice the kinematic wavelength: the wheelset overshoots (gain > 1) and lags, so
    # the raw measurement is biased while the inversion is closer to the track
    assert report['response']['period_ratio'] == '1:1'
    assert report['response']['gain'] > 1.05
    assert kinematic['bands']['D1']['nrmse'] < raw['bands']['D1']['nrmse']
    assert (
        abs(kinematic['forcing']['amplitude_ratio'] - 1)
        < abs(raw['forcing']['amplitude_ratio'] - 1) + 0.1
    )
    # bands without track content say so instead of scoring noise
    assert kinematic['bands']['D2']['verdict'] == 'no-signal'
    # gauge varies at 6 m (3-8 m band) but is not observable: that band fails, others are silent
    gauge = report['estimators']['kinematic']['gauge']['bands']
    assert gauge['3-8']['verdict'] == 'fail'
    assert gauge['15-25']['verdict'] == 'no-signal'


def test_bad_scenario_leaves_nothing_behind(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = tmp_path / 'bad.yaml'
    scenario.write_text('/**:\n  ros__parameters:\n    run: {speed_m_s: 0.0}\n')
    out = tmp_path / 'runs'
    assert main(['run', '--offline', str(scenario), '-o', str(out)]) == 2
    assert 'run.speed_m_s must be > 0, got 0.0' in capsys.readouterr().err
    assert not out.exists()


def test_help_lists_the_subcommands(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(['--help'])
    assert info.value.code == 0
    text = capsys.readouterr().out
    for command in ('demo', 'run', 'scenario'):
        assert command in text


def test_vertical_channel_works_where_the_lateral_one_fails(tmp_path: Path) -> None:
    # seed 002's opening observation: at the kinematic wavelength the wheelset resonates
    # laterally, while vertically the axle follows the rail
    scenario = load_scenario(REPO / 'config' / 'vertical_vs_lateral.yaml')
    _, report = run_offline(scenario, tmp_path)
    assert report['response']['gain'] > 1.5
    for method in ('kinematic', 'raw'):
        entry = report['estimators'][method]
        assert entry['alignment']['bands']['D1']['verdict'] == 'fail'
        assert entry['level']['bands']['D1']['verdict'] == 'pass'
        assert entry['level']['forcing']['amplitude_ratio'] == pytest.approx(1.0, abs=0.01)
        assert entry['level']['bands']['D1']['nrmse'] < 0.05


def test_compare_and_estimate_recompute_a_recorded_run(
    offline_run: tuple[Path, dict[str, Any]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder, report = offline_run
    assert main(['compare', str(folder / 'bag'), '-o', str(tmp_path)]) == 0
    again = json.loads((tmp_path / 'report.json').read_text())
    assert (
        again['estimators']['kinematic']['alignment']
        == report['estimators']['kinematic']['alignment']
    )
    capsys.readouterr()
    command = ['estimate', str(folder / 'bag'), '--method', 'wiener', '--json']
    assert main([*command, '-o', str(tmp_path / 'estimates')]) == 0
    entry = json.loads(capsys.readouterr().out)
    assert entry['alignment']['bands'] == report['estimators']['wiener']['alignment']['bands']


def test_a_run_without_a_bag_reports_the_same(
    offline_run: tuple[Path, dict[str, Any]], tmp_path: Path
) -> None:
    folder, report = offline_run
    scenario = load_scenario(folder / 'scenario.yaml')
    memory_folder, memory_report = run_offline(scenario, tmp_path, plots=False, bag=False)
    assert not (memory_folder / 'bag').exists()
    assert memory_report == json.loads((memory_folder / 'report.json').read_text())
    # the simulator's own arrays are what the bag recorded, so the same report to the last digit
    recorded = read_run_bag(folder / 'bag')
    record = scenario.simulate()
    truth = recorded.joints['/track/truth']
    np.testing.assert_array_equal(truth.stamps_ns, record.stamps_ns)
    np.testing.assert_array_equal(truth.position('alignment'), record.rails.alignment_m)
    measurement = recorded.joints['/vehicle/measurement']
    np.testing.assert_array_equal(
        measurement.position('wheelset_1/lateral'), record.measured[:, 0]
    )
    np.testing.assert_array_equal(measurement.position('wheelset_1/yaw'), record.measured[:, 1])
    np.testing.assert_array_equal(
        recorded.joints['/vehicle/state'].position('wheelset_1/lateral'), record.states[:, 0]
    )
    assert memory_report == report


def test_the_transient_is_left_out_of_the_evaluation(
    offline_run: tuple[Path, dict[str, Any]], tmp_path: Path
) -> None:
    folder, report = offline_run
    flat = {'scenario': 'transient', 'run.distance_m': 600.0, 'comparator.transient_s': 10.0}
    for name in ('track.alignment_wavelength_m', 'track.gauge_amplitude_m'):
        flat[name] = load_scenario(folder / 'scenario.yaml').flat()[name]
    _, late = run_offline(scenario_from_flat(flat), tmp_path, plots=False, bag=False)
    assert late['evaluated_from_m'] == pytest.approx(300.0, abs=0.25)  # the next sample
    assert report['evaluated_from_m'] == pytest.approx(40.0, abs=0.25)  # the run-in
    # the linear wheelset is in its steady state after the run-in: the same gain either way
    assert late['response']['gain'] == pytest.approx(report['response']['gain'], rel=1e-3)
    flat['comparator.transient_s'] = 19.0  # leaves 30 m, too short to evaluate
    with pytest.raises(PipelineError, match='after the run-in and the transient'):
        run_offline(scenario_from_flat(flat), tmp_path, plots=False, bag=False)


def test_without_the_live_estimator_every_method_is_recomputed(
    offline_run: tuple[Path, dict[str, Any]], tmp_path: Path
) -> None:
    folder, report = offline_run
    scenario = load_scenario(folder / 'scenario.yaml')
    _, quick = run_offline(scenario, tmp_path, plots=False, bag=False, live=False)
    live = scenario.estimator.method
    assert quick['estimators'][live]['source'].startswith('recomputed')
    assert quick['dropped'] == 0
    assert '/track/estimate' not in quick['topics']
    # the streaming kinematic estimator equals its batch form: the same metrics
    for band, metrics in report['estimators'][live]['alignment']['bands'].items():
        recomputed = quick['estimators'][live]['alignment']['bands'][band]
        assert recomputed['verdict'] == metrics['verdict']
        if metrics['nrmse'] is not None:
            assert recomputed['nrmse'] == pytest.approx(metrics['nrmse'], rel=1e-6, abs=1e-12)
