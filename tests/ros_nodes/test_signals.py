"""SIGINT/SIGTERM mid-run: every node exits 0, the report says where the run was stopped and counts
losses only for what was published, with the throughput of the recorded span."""

import json
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

pytest.importorskip('rclpy')

from bags import read_run_bag
from vmv.pipeline import dds_environment

pytestmark = pytest.mark.ros

SCENARIO = """\
/**:
  ros__parameters:
    scenario: interrupted
    run: {distance_m: 1200.0}
    pipeline: {real_time_factor: 2.0}
"""
NODES = ('comparator', 'estimator', 'simulator')


def _start(tmp_path: Path) -> dict[str, subprocess.Popen[str]]:
    path = tmp_path / 's.yaml'
    path.write_text(SCENARIO)
    args = [
        '--ros-args',
        '--params-file',
        str(path),
        '-p',
        f'comparator.output_dir:={tmp_path / "runs"}',
    ]
    env = dds_environment()
    return {
        name: subprocess.Popen(
            [sys.executable, '-m', f'ros_nodes.{name}', *args],
            env=env,
            stdout=subprocess.PIPE if name == 'simulator' else subprocess.DEVNULL,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for name in NODES
    }


def _wait_half_way(nodes: dict[str, subprocess.Popen[str]]) -> None:
    """Until the simulator says it published half the run (20 s of wall time at factor 2)."""
    stream = nodes['simulator'].stdout
    assert stream is not None
    half = threading.Event()

    def read() -> None:
        with stream:  # drained to the end, then closed here
            for line in stream:
                if 'progress  50%' in line:
                    half.set()

    threading.Thread(target=read, daemon=True).start()
    assert half.wait(timeout=180), 'the simulator never got half way'


def _kill_all(nodes: dict[str, subprocess.Popen[str]]) -> None:
    for process in nodes.values():
        if process.poll() is None:
            os.kill(process.pid, signal.SIGKILL)
            process.wait()


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGINT])
def test_comparator_alone_stopped_ends_the_run_at_the_last_sample_it_got(
    tmp_path: Path, ros_domain: int, sig: signal.Signals
) -> None:
    nodes = _start(tmp_path)
    try:
        folder = tmp_path / 'runs' / 'interrupted'
        _wait_half_way(nodes)
        nodes['comparator'].send_signal(sig)
        assert nodes['comparator'].wait(timeout=60) == 0
        report = json.loads((folder / 'report.json').read_text())
        bag = read_run_bag(folder / 'bag')
        received = bag.message_counts['/vehicle/measurement']
        # the samples of the run are those published while it recorded, not the planned ones
        assert 0 < received == report['samples'] < report['planned_samples']
        assert report['stopped'].startswith('interrupted at s = ')
        s_m = float(report['stopped'].split('=')[1].removesuffix(' m'))
        assert s_m == pytest.approx((received - 1) * report['spacing_m'], abs=0.06)
        assert (report['dropped'], report['duplicated'], report['out_of_order']) == (0, 0, 0)
        markdown = (folder / 'report.md').read_text()
        assert 'the run has losses' not in markdown
        assert 'The run was interrupted before the end of the run' in markdown
        assert 'The vehicle stopped' not in markdown
    finally:
        _kill_all(nodes)


def test_ctrl_c_of_the_whole_pipeline_is_a_clean_stop(tmp_path: Path, ros_domain: int) -> None:
    nodes = _start(tmp_path)
    try:
        folder = tmp_path / 'runs' / 'interrupted'
        _wait_half_way(nodes)
        for process in nodes.values():  # what ros2 launch (and a terminal's Ctrl-C) does
            process.send_signal(signal.SIGINT)
        codes = {name: process.wait(timeout=60) for name, process in nodes.items()}
        assert codes == dict.fromkeys(NODES, 0)
        report = json.loads((folder / 'report.json').read_text())
        bag = read_run_bag(folder / 'bag')
        # the simulator said how many samples it published; all of them were recorded
        assert report['stopped'].startswith('interrupted at s = ')
        assert 0 < report['samples'] < report['planned_samples']
        for topic in ('/vehicle/measurement', '/track/truth', '/track/estimate'):
            assert bag.message_counts[topic] == report['samples'], topic
            assert report['topics'][topic]['expected'] == report['samples']
        assert (report['dropped'], report['duplicated'], report['out_of_order']) == (0, 0, 0)
        # throughput of the recorded span: paced at 2, it cannot have run faster
        throughput = report['throughput']
        assert throughput['requested_real_time_factor'] == 2.0
        assert 0.2 < throughput['real_time_factor'] < 2.2
    finally:
        _kill_all(nodes)
