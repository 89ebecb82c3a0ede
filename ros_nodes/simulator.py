"""Simulator node: runs the vehicle over the known track and publishes what the axle measures.

Publishes /clock, vehicle/measurement, vehicle/odometry, vehicle/state, track/truth and
/diagnostics (DESIGN.md), one set per sample of the distance grid, paced by
``pipeline.real_time_factor``, after waiting for its subscribers.
"""

import time

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry as OdometryMsg
from rclpy.node import Node
from rclpy.publisher import Publisher
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from bags import clock_cdr, joints_cdr, odometry_cdr
from ros_nodes.convert import data_qos, declare_scenario, diagnostics_msg
from ros_nodes.pacing import all_acked, pace, run_source, wait_for
from vmv.messages import health_statuses, run_status, step_records
from vmv.offline import diagnostics_every

__all__ = ['SimulatorNode', 'main']


class SimulatorNode(Node):
    """Simulates the scenario once at start-up, then publishes it step by step."""

    def __init__(self, **node_kwargs: object) -> None:
        super().__init__('simulator', **node_kwargs)  # type: ignore[arg-type]
        self.scenario = declare_scenario(self)
        self.record = self.scenario.simulate()
        qos = data_qos()
        self._clock_publisher = self.create_publisher(Clock, '/clock', qos)
        self._measurement = self.create_publisher(JointState, 'vehicle/measurement', qos)
        self._odometry = self.create_publisher(OdometryMsg, 'vehicle/odometry', qos)
        self._state = self.create_publisher(JointState, 'vehicle/state', qos)
        self._truth = self.create_publisher(JointState, 'track/truth', qos)
        self._diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', qos)
        self.published = 0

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
            self._diagnostics.publish(diagnostics_msg(stamp, statuses))

    def run(self) -> bool:
        """Wait for subscribers, publish the whole run paced in wall time; True if all acked."""
        log = self.get_logger()
        if not wait_for(
            self.missing_subscribers, self.scenario.pipeline.subscriber_timeout_s, log
        ):
            return False
        rtf = self.scenario.pipeline.real_time_factor
        n = self.record.samples
        period_s = self.record.params.period_ns * 1e-9
        log.info(
            f'publishing {n} samples ({self.scenario.run.distance_m:g} m) at real-time '
            f'factor {rtf:g}' + (' (unpaced)' if rtf == 0 else '')
        )
        start = time.monotonic()
        for k in range(n):
            pace(start, k * period_s, rtf)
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


def main(argv: list[str] | None = None) -> int:
    """Console entry point (``vmv-simulator``, ``ros2 run virtual_measurement_vehicle simulator``)."""
    return run_source('simulator', __doc__ or '', SimulatorNode, argv, scenario=True)


if __name__ == '__main__':
    raise SystemExit(main())
