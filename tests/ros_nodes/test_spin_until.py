"""ros_nodes.pacing.spin_until: the nodes' callbacks run until a condition holds or a timeout."""

import time

import pytest

pytest.importorskip('rclpy')

import rclpy
from rclpy.experimental import EventsExecutor
from std_msgs.msg import String

from ros_nodes.convert import data_qos
from ros_nodes.pacing import spin_until

pytestmark = pytest.mark.ros


def test_every_message_is_handled_before_the_condition_ends_the_spin(ros_domain: int) -> None:
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('spin_until_probe', context=context)
        got: list[str] = []
        node.create_subscription(String, 'probe', lambda m: got.append(m.data), data_qos())
        publisher = node.create_publisher(String, 'probe', data_qos())
        executor = EventsExecutor(context=context)
        executor.add_node(node)
        deadline = time.monotonic() + 10.0
        while publisher.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.01)
        for k in range(200):
            publisher.publish(String(data=str(k)))
        assert spin_until(executor, node, lambda: len(got) >= 200, timeout_s=20.0)
        assert got == [str(k) for k in range(200)]  # reliable keep-all: all, in order
        start = time.monotonic()
        assert not spin_until(executor, node, lambda: False, timeout_s=0.3)
        assert time.monotonic() - start >= 0.3
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
