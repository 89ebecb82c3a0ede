"""Replay: a recorded run re-estimated from its bag gives the metrics of the original run."""

import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip('rclpy')

from vmv import scenario_from_flat, scenario_to_yaml
from vmv.offline import run_offline
from vmv.pipeline import replay_dds

pytestmark = pytest.mark.ros


def _flat(tree: dict[str, Any], prefix: str = '') -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            out.update(_flat(value, f'{prefix}{key}/'))
        else:
            out[f'{prefix}{key}'] = value
    return out


def test_replayed_run_re_estimated_gives_the_same_metrics(tmp_path: Path, ros_domain: int) -> None:
    scenario = scenario_from_flat(
        {
            'scenario': 'replayed',
            'run.distance_m': 240.0,
            'track.alignment_wavelength_m': 12.0,
            'track.level_amplitude_m': 0.001,
            'sensor.lateral_noise_std_m': 5e-5,
            'sensor.seed': 9,
        }
    )
    original_folder, original = run_offline(scenario, tmp_path / 'original')
    scenario_file = tmp_path / 'scenario.yaml'
    scenario_file.write_text(scenario_to_yaml(scenario))
    _, replayed = replay_dds(
        original_folder / 'bag',
        scenario_file,
        scenario,
        tmp_path / 'replayed',
        rate=0.0,
        timeout_s=120.0,
    )
    assert (replayed['dropped'], replayed['duplicated'], replayed['out_of_order']) == (0, 0, 0)
    flat_replayed, flat_original = _flat(replayed['estimators']), _flat(original['estimators'])
    assert flat_replayed.keys() == flat_original.keys()
    for key, value in flat_original.items():
        if isinstance(value, float):
            assert flat_replayed[key] == pytest.approx(value, rel=1e-9, abs=1e-15), key
        elif key != 'kinematic/source':
            assert flat_replayed[key] == value, key
    assert replayed['estimators']['kinematic']['source'] == '/track/estimate'


def test_replay_refuses_a_missing_bag(ros_domain: int, tmp_path: Path) -> None:
    result = subprocess.run(
        [
            sys.executable,
            '-m',
            'ros_nodes.replay',
            '--ros-args',
            '-p',
            f'bag:={tmp_path / "nope"}',
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 2
    assert 'bag must be a rosbag2 directory' in result.stderr
