"""The nodes as a ROS user drives them: parameter services while busy, replay like `ros2 bag play`.

Real DDS processes; the test's own node uses rclpy's parameter client as `ros2 param` does.
"""

import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

rclpy = pytest.importorskip('rclpy')
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.parameter_client import AsyncParameterClient  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from bags import read_run_bag  # noqa: E402
from ros_nodes.convert import data_qos  # noqa: E402
from vmv import scenario_from_flat  # noqa: E402
from vmv.offline import run_offline  # noqa: E402
from vmv.pipeline import dds_environment  # noqa: E402

pytestmark = pytest.mark.ros

BUSY = """\
/**:
  ros__parameters:
    scenario: busy
    run: {distance_m: 1200.0}
    pipeline: {real_time_factor: 0.5, min_subscribers: 0, estimators: 0}
"""


class Listener:
    """A node of the test's own (own context) that records what arrives, spinning in a thread."""

    def __init__(self) -> None:
        self.context = Context()
        rclpy.init(context=self.context)
        self.node = Node('listener', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.received: dict[str, list[tuple[float, Any]]] = {}
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)

    def listen(self, msgtype: Any, topic: str) -> None:
        self.received[topic] = []
        self.node.create_subscription(
            msgtype,
            topic,
            lambda msg: self.received[topic].append((time.monotonic(), msg)),
            data_qos(),
        )

    def _spin(self) -> None:
        while not self._done.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def start(self) -> 'Listener':
        self._thread.start()
        return self

    def call(self, future: Any, timeout_s: float = 10.0) -> Any:
        deadline = time.monotonic() + timeout_s
        while not future.done():
            assert time.monotonic() < deadline, 'no answer from the node'
            time.sleep(0.02)
        return future.result()

    def wait(self, topic: str, count: int, timeout_s: float = 60.0) -> None:
        deadline = time.monotonic() + timeout_s
        while len(self.received[topic]) < count:
            assert time.monotonic() < deadline, f'{topic}: {len(self.received[topic])} messages'
            time.sleep(0.05)

    def close(self) -> None:
        self._done.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def listener(ros_domain: int) -> Iterator[Listener]:
    node = Listener()
    try:
        yield node
    finally:
        node.close()


def _node(module: str, *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, '-m', module, *args],
        env=dds_environment(),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def _sim_rate(clock: list[tuple[float, Any]]) -> float:
    """Simulated seconds per wall second over the clock messages given."""
    (wall0, first), (wall1, last) = clock[0], clock[-1]
    simulated = (last.clock.sec + last.clock.nanosec * 1e-9) - (
        first.clock.sec + first.clock.nanosec * 1e-9
    )
    return simulated / (wall1 - wall0)


def test_a_busy_simulator_answers_parameter_calls_and_stops_cleanly(
    tmp_path: Path, listener: Listener
) -> None:
    path = tmp_path / 'busy.yaml'
    path.write_text(BUSY)
    listener.listen(Clock, '/clock')
    listener.listen(DiagnosticArray, '/diagnostics')
    listener.start()
    simulator = _node('ros_nodes.simulator', '--ros-args', '--params-file', str(path))
    try:
        listener.wait('/clock', 60)  # publishing: 40 s of simulated run at half real time
        client = AsyncParameterClient(listener.node, 'simulator')
        assert client.wait_for_services(timeout_sec=10.0)
        got = listener.call(client.get_parameters(['run.speed_m_s', 'run.distance_m']))
        assert [v.double_value for v in got.values] == [30.0, 1200.0]
        names = listener.call(client.list_parameters()).result.names
        assert {'run.speed_m_s', 'pipeline.real_time_factor', 'use_sim_time'} <= set(names)
        described = listener.call(client.describe_parameters(['run.speed_m_s']))
        assert described.descriptors[0].read_only
        refused = listener.call(
            client.set_parameters([Parameter('run.speed_m_s', value=10.0)])
        ).results[0]
        assert not refused.successful
        assert 'read-only' in refused.reason
        # the pacing follows a new real-time factor at once
        before = len(listener.received['/clock'])
        time.sleep(1.5)
        slow = _sim_rate(listener.received['/clock'][before:])
        accepted = listener.call(
            client.set_parameters([Parameter('pipeline.real_time_factor', value=4.0)])
        ).results[0]
        assert accepted.successful
        time.sleep(0.3)
        before = len(listener.received['/clock'])
        time.sleep(1.5)
        fast = _sim_rate(listener.received['/clock'][before:])
        assert slow == pytest.approx(0.5, rel=0.3)
        assert fast > 3 * slow
        simulator.send_signal(signal.SIGINT)
        assert simulator.wait(timeout=30) == 0
    finally:
        if simulator.poll() is None:
            simulator.kill()
        output = simulator.communicate()[0]
    # the last status says where the run was stopped, with the samples actually published
    time.sleep(0.5)
    status = next(
        s
        for _, msg in reversed(listener.received['/diagnostics'])
        for s in msg.status
        if s.name == 'vmv/simulator/run'
    )
    assert status.message.startswith('stopped: interrupted at s = '), output
    values = {kv.key: kv.value for kv in status.values}
    published = int(values['samples'])
    assert published == int(values['samples_published']) < int(values['planned_samples'])
    last = listener.received['/clock'][-1][1].clock
    assert (last.sec * 10**9 + last.nanosec) == (published - 1) * int(values['period_ns'])


def _recorded(tmp_path: Path) -> tuple[Path, int]:
    scenario = scenario_from_flat(
        {'scenario': 'recorded', 'run.distance_m': 120.0, 'track.run_in_m': 5.0}
    )
    folder, _ = run_offline(scenario, tmp_path, plots=False)
    return folder / 'bag', scenario.run.samples


def _replay(bag: Path, *options: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, '-m', 'vmv.cli', 'replay', str(bag), *options],
        env=dds_environment(),
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_replay_publishes_at_once_into_one_subscriber(tmp_path: Path, listener: Listener) -> None:
    bag, samples = _recorded(tmp_path)
    listener.listen(JointState, '/track/truth')
    listener.start()
    # as `ros2 bag play`: nobody listens to /clock or the other topics, it plays anyway
    start = time.monotonic()
    result = _replay(bag, '--rate', '1')
    assert result.returncode == 0, result.stdout + result.stderr
    # 4 s of recording at rate 1: no wait for absent subscribers (it used to give up after 30 s)
    assert time.monotonic() - start < 20.0
    stamps = [
        m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
        for _, m in listener.received['/track/truth']
    ]
    period = int(read_run_bag(bag).stamps_ns['/track/truth'][1])
    # a subscriber that matched during the first messages gets the rest, in order, to the end
    assert 0 < len(stamps) <= samples
    assert stamps == sorted(stamps)
    assert stamps[-1] == (samples - 1) * period


def test_replay_waits_for_the_subscribers_asked_for_and_plays_the_topics_asked_for(
    tmp_path: Path, listener: Listener
) -> None:
    bag, samples = _recorded(tmp_path)
    listener.listen(JointState, '/track/truth')
    listener.listen(JointState, '/vehicle/measurement')
    listener.start()
    result = _replay(bag, '--rate', '0', '--topics', '/track/truth', '--wait-for-subscribers', '1')
    assert result.returncode == 0, result.stdout + result.stderr
    listener.wait('/track/truth', samples, timeout_s=10.0)
    assert len(listener.received['/track/truth']) == samples
    assert listener.received['/vehicle/measurement'] == []
    # start offset and loop: two passes over the last second of the recording
    listener.received['/track/truth'].clear()
    offset_s = (samples - 1) * int(read_run_bag(bag).stamps_ns['/track/truth'][1]) * 1e-9 - 1.0
    looping = _node(
        'vmv.cli',
        'replay',
        str(bag),
        '--rate',
        '1',
        '--topics',
        '/track/truth',
        '--wait-for-subscribers',
        '1',
        '--loop',
        '--start-offset-s',
        f'{offset_s!r}',
    )
    try:
        per_pass = sum(
            1 for t in read_run_bag(bag).stamps_ns['/track/truth'] if t * 1e-9 >= offset_s
        )
        listener.wait('/track/truth', 2 * per_pass, timeout_s=30.0)
        looping.send_signal(signal.SIGINT)
        assert looping.wait(timeout=30) == 0
    finally:
        if looping.poll() is None:
            looping.kill()
        looping.communicate()
    first = listener.received['/track/truth'][0][1].header.stamp
    assert first.sec + first.nanosec * 1e-9 == pytest.approx(offset_s, abs=0.01)


def test_replay_into_an_empty_graph_waits_only_when_asked_and_says_who_is_missing(
    tmp_path: Path, ros_domain: int
) -> None:
    bag, _ = _recorded(tmp_path)
    result = subprocess.run(
        [
            sys.executable,
            '-m',
            'ros_nodes.replay',
            '--ros-args',
            '-p',
            f'bag:={bag}',
            '-p',
            'min_subscribers:=1',
            '-p',
            'subscriber_timeout_s:=1.0',
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 1
    assert 'nobody subscribes to: /clock (0/1)' in result.stderr + result.stdout
