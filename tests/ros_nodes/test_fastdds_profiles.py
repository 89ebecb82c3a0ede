"""The nodes' Fast DDS defaults (ros_nodes/fastdds_profiles.xml): Fast DDS loads them, a user's
own profiles file wins, and they shorten the reliable writer's heartbeat from Fast DDS's 3 s."""

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

pytest.importorskip('rclpy')

from ros_nodes.pacing import FASTDDS_PROFILES

pytestmark = pytest.mark.ros

_NS = {'p': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
# init_node as a node calls it, then a reliable keep-all publisher (the profile's data_writer)
_NODE = """\
import os
from ros_nodes.convert import data_qos
from ros_nodes.pacing import init_node
from std_msgs.msg import String
import rclpy
init_node([])
node = rclpy.create_node('profiles_probe')
node.create_publisher(String, 'probe', data_qos())
print(os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'])
node.destroy_node()
rclpy.try_shutdown()
"""


def _probe(env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    """The probe's run; Fast DDS logs its XML errors to stdout, before the path printed last."""
    return subprocess.run(
        [sys.executable, '-c', _NODE], env=env, capture_output=True, text=True, timeout=60
    )


def _seconds(element: ET.Element | None) -> float:
    assert element is not None
    sec = element.find('p:sec', _NS)
    nanosec = element.find('p:nanosec', _NS)
    return float(sec.text if sec is not None and sec.text else 0) + 1e-9 * float(
        nanosec.text if nanosec is not None and nanosec.text else 0
    )


def test_the_shipped_profiles_cut_the_heartbeat_period_below_fast_dds_default() -> None:
    root = ET.parse(FASTDDS_PROFILES).getroot()
    writer = root.find('p:data_writer[@is_default_profile="true"]', _NS)
    assert writer is not None
    period = _seconds(writer.find('p:times/p:heartbeatPeriod', _NS))
    assert 0.0 < period <= 0.05  # Fast DDS's default is 3 s: a lost sample waited that long


def test_a_node_loads_the_shipped_profiles_without_a_parser_error(ros_domain: int) -> None:
    env = {k: v for k, v in os.environ.items() if k != 'FASTRTPS_DEFAULT_PROFILES_FILE'}
    result = _probe(env)
    assert result.returncode == 0, result.stderr
    assert Path(result.stdout.splitlines()[-1]) == FASTDDS_PROFILES
    assert 'XMLPARSER' not in result.stdout + result.stderr, result.stdout


def test_a_users_own_profiles_file_wins_and_is_the_one_fast_dds_reads(
    tmp_path: Path, ros_domain: int
) -> None:
    broken = tmp_path / 'mine.xml'
    broken.write_text('<profiles')  # Fast DDS says so when it reads it: proof of which file
    result = _probe(dict(os.environ, FASTRTPS_DEFAULT_PROFILES_FILE=str(broken)))
    assert result.returncode == 0, result.stderr
    assert Path(result.stdout.splitlines()[-1]) == broken
    assert f"Error opening '{broken}'" in result.stdout + result.stderr
