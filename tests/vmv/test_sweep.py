"""Parameter studies: the CI study runs on two local Dask workers, maps are written, it resumes."""

import csv
from pathlib import Path
from typing import Any

import pytest

from vmv import ScenarioError
from vmv.estimators import scored_names
from vmv.failure_maps import study_markdown, write_maps
from vmv.paper_cases import paper_table
from vmv.study import load_study
from vmv.sweep import run_study, run_task, write_table

pytest.importorskip('distributed')

STUDY = Path(__file__).resolve().parents[2] / 'config' / 'studies' / 'ci_small.yaml'


def test_ci_study_runs_records_failures_writes_maps_and_resumes(tmp_path: Path) -> None:
    study = load_study(STUDY)
    assert len(study.tasks) == 12
    rows = run_study(study, tmp_path, workers=2)
    assert [r['task'] for r in rows] == list(range(12))
    failed = [r for r in rows if r['status'] != 'ok']
    # the 80 mm amplitude is refused as a task, with its reason, and the study goes on
    assert {r['amplitude_m'] for r in failed} == {0.08}
    assert all('amplitudes must be <= 0.05 m' in r['error'] for r in failed)
    ok = {(r['kind'], r['wavelength_m'], r['amplitude_m']): r for r in rows if r['status'] == 'ok'}
    # physics in the table: the wheelset resonates at the kinematic wavelength (9.16 m) ...
    assert ok['centreline', 9.0, 0.002]['response.gain'] > 2.0
    assert ok['centreline', 9.0, 0.002]['kinematic.alignment.D1.verdict'] == 'fail'
    assert ok['centreline', 20.0, 0.002]['kinematic.alignment.D1.verdict'] == 'pass'
    # ... and a linear model is amplitude-independent: same gain at 2 and 4 mm
    assert ok['centreline', 9.0, 0.004]['response.gain'] == pytest.approx(
        ok['centreline', 9.0, 0.002]['response.gain'], rel=1e-6
    )
    # a pure gauge variation does not move a linear conical wheelset at all
    assert ok['gauge', 20.0, 0.004]['response.gain'] == pytest.approx(0.0, abs=1e-9)
    write_table(rows, tmp_path / 'results.csv')
    with (tmp_path / 'results.csv').open() as stream:
        table = list(csv.DictReader(stream))
    assert len(table) == 12
    assert 'raw.alignment.D1.nrmse' in table[0]
    assert study.maps is not None
    maps = write_maps(rows, study.maps, tmp_path / 'maps')
    assert sorted(p.name for p in maps) == sorted(
        [
            f'{method}_kind-{kind}.png'
            for method in scored_names(study.tasks[0].flat['estimator.method'])
            for kind in ('centreline', 'gauge')
        ]
        + ['motion_kind-centreline.png', 'motion_kind-gauge.png']
    )
    # the linear wheelset's motion: 1:1 on every centreline case, none at all on pure gauge
    assert [r['response.period_ratio'] for r in ok.values() if r['kind'] == 'centreline'] == [
        '1:1'
    ] * 4
    assert {r['response.kind'] for r in ok.values() if r['kind'] == 'gauge'} == {'none'}
    assert 'amplitudes must be <= 0.05 m' in study_markdown(study, rows, maps, 1.0)

    ran: list[dict[str, Any]] = []
    again = run_study(study, tmp_path, workers=2, on_row=ran.append)
    assert ran == []  # every task came from the cache
    assert [r['status'] for r in again] == [r['status'] for r in rows]


@pytest.mark.parametrize(
    ('text', 'match'),
    [
        ('study: {axes: {run.speed: [1.0]}}', 'axis run.speed is not a scenario key'),
        ('study: {axes: {x: [1.0]}, colour: red}', "unknown study key\\(s\\) \\['colour'\\]"),
        ('study: {axes: {}}', 'axes must map names to non-empty lists'),
        ('study: {axes: {k: [{track.alignment_wavelength_m: $nope}]}}', r'\$nope names no axis'),
        ('study: {mode: list, axes: {a: [1, 2], b: [1]}}', 'axes of equal length'),
        ('study: {axes: {a: [1]}, maps: {x: a, y: b}}', "maps names 'b', which is not an axis"),
        (
            'study: {axes: {a: [1.0], k: [{track.gauge_amplitude_m: two*$a}]}}',
            r"'two\*\$a' is neither \$axis nor <number>\*\$axis",
        ),
    ],
)
def test_bad_study_files_are_refused(tmp_path: Path, text: str, match: str) -> None:
    path = tmp_path / 'study.yaml'
    path.write_text(text)
    with pytest.raises(ScenarioError, match=match):
        load_study(path)


def test_case_values_reference_and_scale_axes(tmp_path: Path) -> None:
    path = tmp_path / 'study.yaml'
    path.write_text(
        'study:\n'
        '  axes:\n'
        '    amplitude_m: [0.001, 0.003]\n'
        '    kind:\n'
        '      - {label: gauge, track.gauge_amplitude_m: 2*$amplitude_m,\n'
        '         track.alignment_amplitude_m: 0.0}\n'
    )
    tasks = load_study(path).tasks
    # the left rail moves by the amplitude: the gauge varies by twice it
    assert [t.flat['track.gauge_amplitude_m'] for t in tasks] == [0.002, 0.006]
    assert [t.labels for t in tasks] == [
        {'amplitude_m': 0.001, 'kind': 'gauge'},
        {'amplitude_m': 0.003, 'kind': 'gauge'},
    ]


def test_paper_cases_are_matched_to_tasks_and_judged(tmp_path: Path) -> None:
    path = tmp_path / 'study.yaml'
    path.write_text(
        'study:\n'
        '  axes: {wavelength_m: [5.0, 10.0], kind: [{label: gauge}]}\n'
        '  paper:\n'
        '    - {figure: 6, where: {wavelength_m: 5.0}, paper: twice the wavelength, expect: "2:1"}\n'
        '    - {figure: 7c, where: {wavelength_m: 10.0}, paper: vanishes, expect: none}\n'
    )
    study = load_study(path)
    rows = [
        {'task': 0, 'wavelength_m': 5.0, 'kind': 'gauge', 'status': 'ok', 'error': '',
         'response.period_ratio': '2:1', 'response.kind': 'periodic', 'response.gain': 0.0,
         'response.phase_rad': 0.0, 'response.amplitude_m': 0.003, 'response.offset_m': 0.0},
        {'task': 1, 'wavelength_m': 10.0, 'kind': 'gauge', 'status': 'failed',
         'error': 'SimulationError: half car: flange climb at s = 488 m'},
    ]  # fmt: skip
    lines = paper_table(study.paper, rows)
    assert any(
        '| 6 |' in line and '**2:1**' in line and line.endswith('| yes |') for line in lines
    )
    assert any('| 7c |' in line and 'failed: SimulationError' in line for line in lines)
    assert lines[-1] == 'Same type of motion as the paper in 1 of 2 judged rows.'
    path.write_text('study:\n  axes: {a: [1]}\n  paper: [{figure: 1, where: {b: 2}, paper: x}]\n')
    with pytest.raises(ScenarioError, match=r"paper\[0\].where names no axis: \['b'\]"):
        load_study(path)


def test_a_task_whose_vehicle_derails_is_a_stopped_run_not_a_failure() -> None:
    from vmv.study import Task

    table = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
    flat = {
        'scenario': 'derails',
        'vehicle_model': 'half_car',
        'half_car_contact_table': str(table),
        'run.distance_m': 600.0,
        'run.initial_lateral_m': 1e-4,
        'track.alignment_amplitude_m': 0.0,
        'track.gauge_wavelength_m': 5.0,
        'track.gauge_amplitude_m': 0.01,
        'track.level_amplitude_m': 0.0,
    }
    row = run_task(Task(index=0, labels={}, flat=flat))
    assert row['status'] == 'stopped'
    assert 'the vehicle stopped before the evaluation could start' in row['error']
    assert 'flange-climb limit' in row['error']
