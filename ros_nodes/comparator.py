"""Comparator node: records every topic of the run to MCAP, then writes the report and verdicts.

Subscribes (serialised, no decoding on the hot path) to /clock, vehicle/*, track/* and
/diagnostics; counts dropped, duplicated and out-of-order samples per topic against the known
sample grid (a live estimate that ended early, by its estimator's ERROR status, is not waited
for); when every sample has arrived (or nothing arrived for ``comparator.idle_timeout_s``,
or on SIGINT/SIGTERM) closes the bag and writes report.json, report.md and the plots into
``<comparator.output_dir>/<scenario>/`` (``<output_dir>/car2/<scenario>/`` under
``__ns:=/car2``), and publishes the verdicts on /diagnostics.

Several namespaced pipelines can share a domain: /clock is global, so it is recorded but not
counted; statuses on /diagnostics of another vehicle (``hardware_id``) are neither recorded nor
used. The run folder is locked while the comparator records into it. A run stopped by a signal
ends where the simulator says it stopped, or, if only the comparator was stopped, at the last
sample that arrived; it is reported as ``stopped: interrupted at s = ... m``, exit status 0.
"""

import json
import sys
import time
from pathlib import Path
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry as OdometryMsg
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from bags import (
    CLOCK,
    COUNTED_TOPICS,
    DIAGNOSTICS,
    ESTIMATE,
    TOPICS,
    BagRecorder,
    LossCounter,
    Status,
    StatusLevel,
    diagnostics_cdr,
    parse_diagnostics,
    read_run_bag,
    stamp_from_cdr,
)
from inverse import MetricsError
from ros_nodes.convert import (
    data_qos,
    declare_scenario,
    diagnostics_msg,
    estimate_qos,
    node_help,
    vehicle_id,
)
from ros_nodes.pacing import init_node, spin_until
from vmv.errors import PipelineError
from vmv.messages import RECORDER_STATUS, estimator_stopped, stopped_samples
from vmv.report import loss_summary, run_samples, stop_of, write_report
from vmv.run_folder import bag_path, claim_run_folder
from vmv.scenario import scenario_to_yaml

__all__ = ['ComparatorNode', 'main', 'verdict_statuses']

_TYPES: dict[str, Any] = {
    'rosgraph_msgs/msg/Clock': Clock,
    'sensor_msgs/msg/JointState': JointState,
    'nav_msgs/msg/Odometry': OdometryMsg,
    'diagnostic_msgs/msg/DiagnosticArray': DiagnosticArray,
}
# relative names, so a namespace or remap moves them (DESIGN.md); /clock and /diagnostics are global
_SUBSCRIBE_AS = {'/clock': '/clock', '/diagnostics': '/diagnostics'}
_ESTIMATOR_STATUS = 'vmv/estimator/'


def verdict_statuses(report: dict[str, Any]) -> list[Status]:
    """One status per estimator, channel and band, with its metrics as key-values."""
    statuses = [
        Status(
            name='vmv/comparator/losses',
            level=StatusLevel.ERROR
            if report['dropped'] or report['duplicated'] or report['out_of_order']
            else StatusLevel.OK,
            message=f'dropped {report["dropped"]}, duplicated {report["duplicated"]}, out of order {report["out_of_order"]}',
            values={
                k: str(report[k]) for k in ('samples', 'dropped', 'duplicated', 'out_of_order')
            },
        )
    ]
    statuses += [
        Status(
            name=f'vmv/comparator/losses{topic}',
            level=StatusLevel.ERROR
            if counts['received'] != counts['expected']
            or any(counts[k] for k in ('dropped', 'duplicated', 'out_of_order', 'off_grid'))
            else StatusLevel.OK,
            message=f'{counts["received"]} of {counts["expected"]} received',
            values={k: str(v) for k, v in counts.items()},
        )
        for topic, counts in report['topics'].items()
    ]
    for method, entry in report['estimators'].items():
        for channel in ('alignment', 'gauge', 'level'):
            for band, metrics in entry[channel]['bands'].items():
                verdict = metrics['verdict']
                statuses.append(
                    Status(
                        name=f'vmv/comparator/{method}/{channel}/{band}',
                        level=StatusLevel.ERROR if verdict == 'fail' else StatusLevel.OK,
                        message=verdict,
                        values={
                            k: f'{v:.6g}' if isinstance(v, float) else str(v)
                            for k, v in metrics.items()
                        },
                    )
                )
    return statuses


class ComparatorNode(Node):
    """Records the run; :meth:`finalize` turns the recording into the run folder's report."""

    def __init__(self, **node_kwargs: object) -> None:
        super().__init__('comparator', **node_kwargs)  # type: ignore[arg-type]
        self.scenario = declare_scenario(self)
        s = self.scenario
        self.vehicle = vehicle_id(self)
        self.folder, self._lock = claim_run_folder(
            Path(s.comparator.output_dir), s, self.get_namespace()
        )
        self.recorder = BagRecorder(
            bag_path(self.folder),
            mcap_stem=s.name,
            custom_data={'vmv/scenario': scenario_to_yaml(s)},
        )
        self.recorder.open()
        self.counters = {
            t.name: LossCounter(first_ns=0, period_ns=s.run.period_ns, expected=s.run.samples)
            for t in COUNTED_TOPICS
        }
        self.run_samples = s.run.samples
        self.estimator_reported = s.pipeline.estimators == 0
        self.estimate_ended = False
        self._clock_ns = -1  # the latest /clock (this vehicle's or another's)
        self._last_stamp_ns = {t.name: -1 for t in COUNTED_TOPICS}
        self.last_message_s = time.monotonic()
        self.first_message_s: float | None = None
        self.complete_s: float | None = None
        self.report: dict[str, Any] | None = None
        self._verdicts = self.create_publisher(DiagnosticArray, '/diagnostics', data_qos())
        for topic in TOPICS:
            name = _SUBSCRIBE_AS.get(topic.name, topic.name.lstrip('/'))
            qos = estimate_qos() if topic == ESTIMATE else data_qos()
            self.create_subscription(
                _TYPES[topic.msgtype], name, self._recorder_for(topic.name), qos, raw=True
            )
        self.get_logger().info(f'recording to {bag_path(self.folder)}')

    def _recorder_for(self, topic: str) -> Any:
        counter = self.counters.get(topic)

        def record(data: bytes) -> None:
            statuses = parse_diagnostics(data) if topic == DIAGNOSTICS.name else []
            if topic == DIAGNOSTICS.name and all(s.hardware_id != self.vehicle for s in statuses):
                return  # another vehicle's (or another tool's) statuses
            self.recorder.write(topic, data)
            stamp = -1
            if counter is not None:
                stamp = stamp_from_cdr(data)
                counter.add(stamp)
                self._last_stamp_ns[topic] = max(self._last_stamp_ns[topic], stamp)
            elif topic == CLOCK.name:
                stamp = stamp_from_cdr(data)
                self._clock_ns = max(self._clock_ns, stamp)
            elif statuses:
                self._end_if_stopped(statuses)
                # a live estimate that ended early (a divergence) is not waited for
                self.estimate_ended |= bool(estimator_stopped([(stamp, statuses)]))
                self.estimator_reported |= any(
                    s.name.startswith(_ESTIMATOR_STATUS) for s in statuses
                )
            self.last_message_s = time.monotonic()
            if self.first_message_s is None:
                self.first_message_s = self.last_message_s
            if stamp >= (self.run_samples - 1) * self.scenario.run.period_ns:
                _ = self.complete  # a last sample: if it completes the run, this is when

        return record

    def _end_if_stopped(self, statuses: list[Status]) -> None:
        """A run that stopped early (vehicle, or signal) ends at the simulator's last sample."""
        samples = stopped_samples(statuses)
        if samples is not None:
            self._end_at(samples)
            self.get_logger().warning(f'the run stopped after {samples} samples')

    def _end_at(self, samples: int) -> None:
        for counter in self.counters.values():
            counter.end_at(samples)
        self.run_samples = samples

    def interrupted(self) -> None:
        """Stopped by a signal: end the run at the simulator's last sample if it said so.

        Else (only the recorder was stopped) each topic ends at its last sample that arrived,
        which is what was published of it (the estimates lag by the filter's delay); the bag
        records where as the recorder's own status.
        """
        if self.run_samples < self.scenario.run.samples or self.complete:
            return  # the simulator's final status arrived, or nothing is missing
        period = self.scenario.run.period_ns
        ends = {t: stamp // period + 1 for t, stamp in self._last_stamp_ns.items()}
        samples = max(ends.values())
        if samples <= 0:
            return
        stamp = (samples - 1) * period
        s_m = self.scenario.run.speed_m_s * stamp * 1e-9
        status = Status(
            name=RECORDER_STATUS,
            level=StatusLevel.WARN,
            message=f'stopped: interrupted at s = {s_m:.1f} m',
            values={'samples': str(samples), 'planned_samples': str(self.scenario.run.samples)},
            hardware_id=self.vehicle,
        )
        self.recorder.write(DIAGNOSTICS.name, diagnostics_cdr(stamp, [status]))
        for topic, counter in self.counters.items():
            counter.end_at(max(ends[topic], 1))
        self.run_samples = samples
        self.get_logger().warning(f'{status.message}: the run ends after {samples} samples')

    @property
    def complete(self) -> bool:
        """True once every counted topic has all its samples and /clock reached the last one
        (the time of that is kept)."""
        last_ns = (self.run_samples - 1) * self.scenario.run.period_ns
        if (
            self.complete_s is None
            and all(
                c.complete
                for name, c in self.counters.items()
                if not (name == ESTIMATE.name and self.estimate_ended)
            )
            and self._clock_ns >= last_ns
        ):
            self.complete_s = time.monotonic()
        return self.complete_s is not None

    def throughput(self) -> dict[str, Any]:
        """Wall time from the first message to the last sample, and the real-time factor of
        the recorded span (the run's samples, fewer than planned if it stopped early)."""
        if self.first_message_s is None:
            return {'throughput': None}
        end = self.complete_s or self.last_message_s
        wall = max(end - self.first_message_s, 1e-9)
        duration = self.run_samples * self.scenario.run.period_ns * 1e-9
        return {
            'throughput': {
                'wall_s': wall,
                'real_time_factor': duration / wall,
                'requested_real_time_factor': self.scenario.pipeline.real_time_factor,
            }
        }

    def idle_s(self) -> float:
        """Wall time since the last message [s]."""
        return time.monotonic() - self.last_message_s

    def release(self) -> None:
        """Unlock the run folder (another run may replace it from now on)."""
        self._lock.release()

    def finalize(self, publish: bool = True) -> dict[str, Any]:
        """Close the bag, write the report, publish the verdicts; idempotent."""
        if self.report is None:
            self.recorder.close()
            losses = {topic: c.report() for topic, c in self.counters.items()}
            bag = read_run_bag(bag_path(self.folder))
            log = self.get_logger()
            try:
                self.report = write_report(
                    self.folder, bag, self.scenario, losses, self.throughput()
                )
            except (PipelineError, MetricsError) as error:
                # too little was recorded to score: keep the bag and say so, with the losses
                log.error(f'no metrics for {self.folder}: {error}')
                self.report = {
                    'scenario': self.scenario.name,
                    'samples': run_samples(bag, self.scenario),
                    'planned_samples': self.scenario.run.samples,
                    'stopped': stop_of(bag),
                    'error': str(error),
                    **loss_summary(losses),
                }
                (self.folder / 'report.json').write_text(json.dumps(self.report, indent=2) + '\n')
                return self.report
            log.info(
                f'run folder {self.folder}: dropped {self.report["dropped"]}, '
                f'duplicated {self.report["duplicated"]}, out of order {self.report["out_of_order"]}'
            )
            if publish and rclpy.ok():
                stamp = (self.run_samples - 1) * self.scenario.run.period_ns
                self._verdicts.publish(
                    diagnostics_msg(stamp, verdict_statuses(self.report), self.vehicle)
                )
                self._verdicts.wait_for_all_acked(rclpy.duration.Duration(seconds=5.0))
        return self.report


def main(argv: list[str] | None = None) -> int:
    """Console entry point (``vmv-comparator``, ``ros2 run virtual_measurement_vehicle comparator``).

    0 when the report is written, SIGINT/SIGTERM included; 2 on bad input.
    """
    if node_help('comparator', __doc__ or '', argv):
        return 0
    stop = init_node(argv)
    node: ComparatorNode | None = None
    try:
        node = ComparatorNode()
        executor = EventsExecutor(context=node.context)
        executor.add_node(node)
        timeout = node.scenario.comparator.idle_timeout_s
        started = node  # (not None from here on, for the closures)
        spin_until(
            executor,
            node,
            lambda: stop.is_set() or started.complete or started.idle_s() >= timeout,
        )
        # the estimator's flush and final status, the simulator's last diagnostics may be in
        # flight: wait for the estimator's status (at most 5 s), then a little more
        spin_until(executor, node, lambda: started.estimator_reported, timeout_s=5.0)
        spin_until(executor, node, lambda: False, timeout_s=1.0 if stop.is_set() else 0.3)
        if stop.is_set():
            node.interrupted()
        node.finalize()
    except (ValueError, PipelineError) as error:
        print(f'comparator: {error}', file=sys.stderr)
        return 2
    finally:
        if node is not None:
            if node.report is None:
                node.finalize(publish=False)  # whatever ended the loop, the bag is closed
            node.release()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
