"""Estimator node: reconstructs the track alignment from vehicle/measurement and vehicle/odometry.

Publishes track/estimate (``header.stamp`` = the time the leading wheelset was at that s, so the
delayed estimate lines up with track/truth) and its health on /diagnostics. The method is
``estimator.method`` (any with a streaming form: raw, kinematic, kalman, unscented); gauge is
published as NaN: not observable by these methods. An estimator that diverges (``unscented``:
its posterior left the contact table) ends its estimate there: nothing more is published, and
its status on /diagnostics is ERROR with the reason and the distance.
It ends when the last sample of the run arrived, or the simulator said the run stopped early
(statuses of its own vehicle only: ``hardware_id``); on SIGINT/SIGTERM it flushes the filter,
publishes what it has and exits 0.
"""

import sys
import time
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry as OdometryMsg
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState

from bags import joints_cdr, parse_diagnostics, parse_joints, parse_odometry
from inverse import EstimatorError
from ros_nodes.convert import (
    data_qos,
    declare_scenario,
    diagnostics_msg,
    estimate_qos,
    node_help,
    vehicle_id,
)
from ros_nodes.pacing import init_node, spin_until
from vmv.estimators import streaming_estimator
from vmv.messages import estimate_record, estimator_status, stopped_samples

__all__ = ['EstimatorNode', 'main']


class EstimatorNode(Node):
    """Pairs measurement and odometry by stamp and feeds the streaming estimator."""

    def __init__(self, **node_kwargs: object) -> None:
        super().__init__('estimator', **node_kwargs)  # type: ignore[arg-type]
        self.scenario = declare_scenario(self)
        self.vehicle = vehicle_id(self)
        self.estimator = streaming_estimator(self.scenario)
        run = self.scenario.run
        self._last_stamp_ns = (run.samples - 1) * run.period_ns
        self._measurements: dict[int, tuple[float, float, float]] = {}
        self._distances: dict[int, float] = {}
        self.published = 0
        self.gaps = 0
        self.stopped = ''  # why the estimate ended early, with the distance
        self.done = False
        self._previous_ns: int | None = None
        self._estimates = self.create_publisher(JointState, 'track/estimate', estimate_qos())
        self._diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', data_qos())
        self.create_subscription(
            JointState, 'vehicle/measurement', self._on_measurement, data_qos(), raw=True
        )
        self.create_subscription(
            OdometryMsg, 'vehicle/odometry', self._on_odometry, data_qos(), raw=True
        )
        # a run whose vehicle stopped early (derailment...) ends at the simulator's last sample
        self.create_subscription(
            DiagnosticArray, '/diagnostics', self._on_diagnostics, data_qos(), raw=True
        )
        self.get_logger().info(
            f'{self.scenario.estimator.method} estimator, delay {self.estimator.delay_m:.2f} m'
        )

    def _on_measurement(self, data: bytes) -> None:
        joints = parse_joints(data)
        positions = dict(zip(joints.names, joints.positions, strict=True))
        self._measurements[joints.stamp_ns] = (
            positions['wheelset_1/lateral'],
            positions['wheelset_1/yaw'],
            positions['wheelset_1/vertical'],
        )
        self._pair(joints.stamp_ns)

    def _on_odometry(self, data: bytes) -> None:
        odometry = parse_odometry(data)
        self._distances[odometry.stamp_ns] = odometry.s_m
        self._pair(odometry.stamp_ns)

    def _on_diagnostics(self, data: bytes) -> None:
        statuses = [s for s in parse_diagnostics(data) if s.hardware_id == self.vehicle]
        samples = stopped_samples(statuses)
        if samples is None:
            return
        self._last_stamp_ns = (samples - 1) * self.scenario.run.period_ns
        if self._previous_ns is not None and self._previous_ns >= self._last_stamp_ns:
            self.finish()

    def _pair(self, stamp: int) -> None:
        if stamp not in self._measurements or stamp not in self._distances:
            return
        lateral, yaw, vertical = self._measurements.pop(stamp)
        s_m = self._distances.pop(stamp)
        period = self.scenario.run.period_ns
        if self._previous_ns is not None and stamp != self._previous_ns + period:
            self.gaps += 1
            self.get_logger().warning(f'input gap before stamp {stamp} ns')
        self._previous_ns = stamp
        if not self.stopped:
            try:
                self._publish(self.estimator.push(stamp, s_m, lateral, yaw, vertical))
            except EstimatorError as error:  # a divergence: the estimate ends here
                self.stopped = str(error)
                self.get_logger().error(self.stopped)
                self._diagnostics.publish(diagnostics_msg(stamp, [self._status()], self.vehicle))
        if stamp >= self._last_stamp_ns:
            self.finish()

    def _publish(self, estimates: list[Any]) -> None:
        for estimate in estimates:
            self._estimates.publish(joints_cdr(estimate_record(estimate)))
        self.published += len(estimates)

    def _status(self) -> Any:
        return estimator_status(
            self.scenario.estimator.method,
            self.estimator.delay_m,
            self.published,
            self.gaps,
            self.stopped,
        )

    def finish(self, wait_s: float | None = None) -> None:
        """Flush the filter, publish the last estimates and the estimator's status.

        Waits up to ``wait_s`` (default ``pipeline.subscriber_timeout_s``) for the recorder.
        """
        if self.done:
            return
        if not self.stopped:
            self._publish(self.estimator.flush())
        stamp = self._previous_ns or 0
        self._diagnostics.publish(diagnostics_msg(stamp, [self._status()], self.vehicle))
        wait_s = self.scenario.pipeline.subscriber_timeout_s if wait_s is None else wait_s
        deadline = time.monotonic() + wait_s
        while (
            self._estimates.get_subscription_count() < self.scenario.pipeline.min_subscribers
            and time.monotonic() < deadline
        ):
            time.sleep(0.05)
        for publisher in (self._estimates, self._diagnostics):
            publisher.wait_for_all_acked(rclpy.duration.Duration(seconds=min(wait_s, 30.0)))
        self.get_logger().info(f'published {self.published} estimates')
        self.done = True


def main(argv: list[str] | None = None) -> int:
    """Console entry point (``vmv-estimator``, ``ros2 run virtual_measurement_vehicle estimator``)."""
    if node_help('estimator', __doc__ or '', argv):
        return 0
    stop = init_node(argv)
    try:
        node = EstimatorNode()
        executor = EventsExecutor(context=node.context)
        executor.add_node(node)
        spin_until(executor, node, lambda: stop.is_set() or node.done)
        if not node.done:  # stopped by a signal: the simulator's last status may be in flight
            spin_until(executor, node, lambda: node.done, timeout_s=0.5)
            node.finish(wait_s=2.0)
        return 0
    except ValueError as error:
        print(f'estimator: {error}', file=sys.stderr)
        return 2
    finally:
        rclpy.try_shutdown()


if __name__ == '__main__':
    raise SystemExit(main())
