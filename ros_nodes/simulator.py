"""Simulator node: runs the vehicle over the known track and publishes what the axle measures.

Publishes /clock, vehicle/measurement, vehicle/odometry, vehicle/state, track/truth and
/diagnostics (DESIGN.md), one set per sample of the distance grid, paced by
``pipeline.real_time_factor`` (which ``ros2 param set`` changes while it runs; every other
parameter is read-only), after waiting for its subscribers. It answers parameter and other
services while it publishes. On SIGINT/SIGTERM it stops, publishes a final run status
``stopped: interrupted at s = ... m`` with the samples it published, and exits 0.
"""

import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry as OdometryMsg
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from bags import clock_cdr, joints_cdr, odometry_cdr
from ros_nodes.convert import data_qos, declare_scenario, diagnostics_msg, vehicle_id
from ros_nodes.pacing import Pacer, all_acked, run_source, spinning, wait_for
from vmv.messages import health_statuses, run_status, step_records
from vmv.offline import diagnostics_every

__all__ = ['SimulatorNode', 'main']

_RATE = 'pipeline.real_time_factor'


class SimulatorNode(Node):
    """Simulates the scenario once at start-up, then publishes it step by step."""

    def __init__(self, **node_kwargs: object) -> None:
        super().__init__('simulator', **node_kwargs)  # type: ignore[arg-type]
        self.scenario = declare_scenario(self, mutable=frozenset({_RATE}))
        self.vehicle = vehicle_id(self)
        self.record = self.scenario.simulate()
        qos = data_qos()
        self._clock_publisher = self.create_publisher(Clock, '/clock', qos)
        self._measurement = self.create_publisher(JointState, 'vehicle/measurement', qos)
        self._odometry = self.create_publisher(OdometryMsg, 'vehicle/odometry', qos)
        self._state = self.create_publisher(JointState, 'vehicle/state', qos)
        self._truth = self.create_publisher(JointState, 'track/truth', qos)
        self._diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', qos)
        self.published = 0
        self._pacer: Pacer | None = None
        self.add_post_set_parameters_callback(self._on_parameters)

    def _on_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        for parameter in parameters:
            if parameter.name == _RATE and self._pacer is not None:
                self._pacer.set_rate(float(parameter.value))
                self.get_logger().info(f'real-time factor now {parameter.value:g}')
        return SetParametersResult(successful=True)

    @property
    def publishers_(self) -> list[Publisher]:
        """Every publisher of the node."""
        return [
            self._clock_publisher,
            self._measurement,
            self._odometry,
            self._state,
            self._truth,
            self._diagnostics,
        ]

    def missing_subscribers(self) -> list[str]:
        """Topics whose subscribers (or the estimators' publishers) are not there yet."""
        pipeline = self.scenario.pipeline
        need = {p: pipeline.min_subscribers for p in self.publishers_}
        need[self._measurement] += pipeline.estimators
        need[self._odometry] += pipeline.estimators
        missing = [
            f'{p.topic_name} ({p.get_subscription_count()}/{n})'
            for p, n in need.items()
            if p.get_subscription_count() < n
        ]
        estimates = self.count_publishers('track/estimate')
        if estimates < pipeline.estimators:
            missing.append(f'track/estimate publishers ({estimates}/{pipeline.estimators})')
        return missing

    def publish_step(self, k: int) -> None:
        """Publish every topic of sample ``k``; diagnostics once per simulated second."""
        measurement, odometry, state, truth = step_records(self.record, k)
        stamp = measurement.stamp_ns
        # serialised once with bags/fast_cdr.py and published as is: no message objects
        self._clock_publisher.publish(clock_cdr(stamp))
        self._measurement.publish(joints_cdr(measurement))
        self._odometry.publish(odometry_cdr(odometry))
        self._state.publish(joints_cdr(state))
        self._truth.publish(joints_cdr(truth))
        self.published = k + 1
        every = diagnostics_every(self.scenario)
        n = self.record.samples
        if self.published % every == 0 or self.published == n:
            statuses = health_statuses(self.record, max(0, self.published - every), self.published)
            statuses.append(run_status(self.record, self.published))
            self._diagnostics.publish(diagnostics_msg(stamp, statuses, self.vehicle))

    def run(self, stop: threading.Event) -> bool:
        """Wait for subscribers, publish the run paced in wall time, spinning all along.

        True if every message was acknowledged, or if ``stop`` (SIGINT/SIGTERM) ended the run.
        """
        with spinning(self):
            return self._publish_run(stop)

    def _publish_run(self, stop: threading.Event) -> bool:
        log = self.get_logger()
        timeout_s = self.scenario.pipeline.subscriber_timeout_s
        if not wait_for(self.missing_subscribers, timeout_s, log, stop):
            return stop.is_set()
        rtf = float(self.get_parameter(_RATE).value)
        n = self.record.samples
        period_s = self.record.params.period_ns * 1e-9
        log.info(
            f'publishing {n} samples ({self.scenario.run.distance_m:g} m) at real-time '
            f'factor {rtf:g}' + (' (unpaced)' if rtf == 0 else '')
        )
        self._pacer = Pacer(rtf, stop)
        start = time.monotonic()
        for k in range(n):
            if not self._pacer.wait(k * period_s):
                return self._interrupted()
            self.publish_step(k)
            if (k + 1) * 10 // n > k * 10 // n:
                log.info(f'progress {100 * (k + 1) // n:3d}% (s = {self.record.s_m[k]:.0f} m)')
        if self.record.stopped:
            log.error(
                f'the vehicle stopped after {n} of {self.record.params.samples} samples: '
                f'{self.record.stopped}'
            )
        acked = all_acked(self.publishers_)
        wall = time.monotonic() - start
        log.info(
            f'published {n} samples in {wall:.1f} s wall ({n * period_s / wall:.1f}x real '
            f'time); all acknowledged: {acked}'
        )
        return acked

    def _interrupted(self) -> bool:
        """Say where the run was stopped: a final run status the comparator ends the run at."""
        k = self.published
        if k == 0:
            self.get_logger().warning('interrupted before the first sample')
            return True
        s_m = float(self.record.s_m[k - 1])
        status = run_status(self.record, k, interrupted_at_m=s_m)
        stamp = int(self.record.stamps_ns[k - 1])
        self._diagnostics.publish(diagnostics_msg(stamp, [status], self.vehicle))
        acked = all_acked(self.publishers_, timeout_s=3.0)
        self.get_logger().warning(
            f'{status.message} after {k} of {self.record.samples} samples; '
            f'all acknowledged: {acked}'
        )
        return True


def main(argv: list[str] | None = None) -> int:
    """Console entry point (``vmv-simulator``, ``ros2 run virtual_measurement_vehicle simulator``)."""
    return run_source('simulator', __doc__ or '', SimulatorNode, argv, scenario=True)


if __name__ == '__main__':
    raise SystemExit(main())
