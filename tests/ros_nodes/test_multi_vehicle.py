"""Two namespaced pipelines on one domain score only their own data, each in its own run folder."""

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip('rclpy')

from bags import read_run_bag
from vmv import load_scenario
from vmv.pipeline import dds_environment, run_nodes

pytestmark = pytest.mark.ros

SCENARIO = """\
/**:
  ros__parameters:
    scenario: fleet
    run: {distance_m: 240.0}
    track: {alignment_wavelength_m: 15.0}
    pipeline: {real_time_factor: 0.0}
"""
AMPLITUDES_M = {'car2': 0.002, 'car3': 0.0005}


def test_two_namespaced_pipelines_on_one_domain_do_not_cross_talk(
    tmp_path: Path, ros_domain: int
) -> None:
    path = tmp_path / 'fleet.yaml'
    path.write_text(SCENARIO)
    scenario = load_scenario(path)
    runs = tmp_path / 'runs'
    launches = []
    for node in ('comparator', 'estimator', 'simulator'):
        for car, amplitude in AMPLITUDES_M.items():
            args = ['--ros-args', '-r', f'__ns:=/{car}', '--params-file', str(path)]
            args += ['-p', f'comparator.output_dir:={runs}']
            args += ['-p', f'track.alignment_amplitude_m:={amplitude!r}']
            launches.append((node, args))
    with (tmp_path / 'log.txt').open('w') as log:
        run_nodes(launches, dds_environment(), 240.0, log)
    n = scenario.run.samples
    for car, amplitude in AMPLITUDES_M.items():
        folder = runs / car / 'fleet'
        report = json.loads((folder / 'report.json').read_text())
        assert report['samples'] == n
        assert (report['dropped'], report['duplicated'], report['out_of_order']) == (0, 0, 0)
        assert '/clock' not in report['topics']  # recorded, but shared by both vehicles
        bag = read_run_bag(folder / 'bag')
        # each vehicle's own track: the truth it scored has its own amplitude
        truth = bag.joints['/track/truth']
        assert np.max(np.abs(truth.position('alignment'))) == pytest.approx(amplitude, rel=0.01)
        assert bag.message_counts['/track/estimate'] == n
        # only its own statuses were recorded: simulator, estimator (no comparator verdicts)
        ids = {s.hardware_id for _, statuses in bag.diagnostics for s in statuses}
        assert ids == {f'vmv/{car}'}
        names = {s.name for _, statuses in bag.diagnostics for s in statuses}
        assert 'vmv/estimator/track/estimate' in names
        assert not (folder / '.recording').exists()  # the lock went with the recorder
