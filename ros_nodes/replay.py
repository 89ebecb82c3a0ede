"""Replay node: republishes a recorded rosbag2 MCAP with its /clock, like ``ros2 bag play``.

Publishes at once by default, whoever listens. Parameters: ``bag`` (rosbag2 directory), ``rate``
(1.0 = as recorded, 0 = as fast as possible; ``ros2 param set`` changes it while it plays),
``topics`` (only these; empty = all), ``exclude_topics``, ``start_offset_s`` (skip the first
seconds of the bag), ``loop`` (play again until stopped), ``min_subscribers`` (subscribers each
replayed topic needs before the replay starts; 0 = none), ``estimators`` (estimator nodes to wait
for: they add to the subscribers of vehicle/measurement and vehicle/odometry and must publish
track/estimate) and ``subscriber_timeout_s``. Messages are republished serialised, exactly as
recorded; a vmv run's own topics other than /clock and /diagnostics are published under relative
names, so ``__ns:=/car2`` moves them as it moves the nodes. Topics of message packages that are
not installed are skipped with a warning. SIGINT/SIGTERM ends the replay with status 0.
"""

import importlib
import threading
import time
from pathlib import Path
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher

from bags import ESTIMATE, MEASUREMENT, ODOMETRY, TOPICS, bag_topics, raw_messages
from ros_nodes.convert import data_qos, estimate_qos
from ros_nodes.pacing import Pacer, all_acked, run_source, spinning, wait_for

__all__ = ['ReplayNode', 'main', 'message_class']

#: vmv's topics that a namespace moves (DESIGN.md): all but the global /clock and /diagnostics.
_RELATIVE = {t.name for t in TOPICS} - {'/clock', '/diagnostics'}


def message_class(msgtype: str) -> Any:
    """The rclpy message class of 'pkg/msg/Type', or None if the package is not installed."""
    package, _, name = msgtype.partition('/msg/')
    try:
        return getattr(importlib.import_module(f'{package}.msg'), name)
    except (ImportError, AttributeError):
        return None


class ReplayNode(Node):
    """Publishes the bag's messages paced by their log times."""

    def __init__(self, **node_kwargs: object) -> None:
        super().__init__('replay', **node_kwargs)  # type: ignore[arg-type]
        self.bag = Path(self._declare('bag', '', 'rosbag2 directory to replay'))
        self.rate = float(
            self._declare(
                'rate',
                1.0,
                'speed-up over recorded time (0: unpaced); may change while playing',
                floating=(0.0, 1000.0),
                read_only=False,
            )
        )
        only = set(self._declare('topics', [''], 'topics to replay (empty: all)')) - {''}
        excluded = set(self._declare('exclude_topics', [''], 'topics not to replay')) - {''}
        self.start_offset_s = float(
            self._declare(
                'start_offset_s',
                0.0,
                'start this far into the bag [s]',
                floating=(0.0, 1e9),
            )
        )
        self.loop = bool(self._declare('loop', False, 'play the bag again until stopped'))
        self.min_subscribers = int(
            self._declare(
                'min_subscribers',
                0,
                'subscribers each replayed topic needs before the replay starts (0: none)',
                integer=(0, 100),
            )
        )
        self.estimators = int(
            self._declare('estimators', 0, 'estimator nodes to wait for', integer=(0, 100))
        )
        self.timeout_s = float(
            self._declare(
                'subscriber_timeout_s',
                30.0,
                'how long to wait for subscribers [s]',
                floating=(0.0, 3600.0),
            )
        )
        if not self.bag.is_dir():
            raise ValueError(f'bag must be a rosbag2 directory, got {str(self.bag)!r}')
        self.publishers_: dict[str, Publisher] = {}
        for topic, msgtype in sorted(bag_topics(self.bag).items()):
            if (only and topic not in only) or topic in excluded:
                continue
            cls = message_class(msgtype)
            if cls is None:
                self.get_logger().warning(
                    f'skipping {topic}: message type {msgtype} not installed'
                )
                continue
            qos = estimate_qos() if topic == ESTIMATE.name else data_qos()
            name = topic.lstrip('/') if topic in _RELATIVE else topic
            self.publishers_[topic] = self.create_publisher(cls, name, qos)
        missing = only - set(self.publishers_)
        if missing:
            self.get_logger().warning(f'topics not in the bag: {", ".join(sorted(missing))}')
        self._pacer: Pacer | None = None
        self.add_post_set_parameters_callback(self._on_parameters)

    def _on_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        for parameter in parameters:
            if parameter.name == 'rate' and self._pacer is not None:
                self._pacer.set_rate(float(parameter.value))
        return SetParametersResult(successful=True)

    def _declare(
        self,
        name: str,
        default: Any,
        description: str,
        floating: tuple[float, float] | None = None,
        integer: tuple[int, int] | None = None,
        read_only: bool = True,
    ) -> Any:
        descriptor = ParameterDescriptor(
            name=name,
            description=description + ('' if not read_only else ' (read-only)'),
            read_only=read_only,
        )
        if floating:
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=floating[0], to_value=floating[1])
            ]
        if integer:
            descriptor.integer_range = [
                IntegerRange(from_value=integer[0], to_value=integer[1], step=1)
            ]
        return self.declare_parameter(name, default, descriptor).value

    def missing_subscribers(self) -> list[str]:
        """Topics without their subscribers yet (empty when the replay can start)."""
        missing = []
        for topic, publisher in self.publishers_.items():
            need = self.min_subscribers
            if topic in (MEASUREMENT.name, ODOMETRY.name):
                need += self.estimators
            if publisher.get_subscription_count() < need:
                missing.append(f'{topic} ({publisher.get_subscription_count()}/{need})')
        if self.count_publishers(ESTIMATE.name) < self.estimators:
            missing.append(f'{ESTIMATE.name} publishers')
        return missing

    def run(self, stop: threading.Event) -> bool:
        """Wait for the subscribers asked for, replay (spinning all along), wait for acks.

        True if every message was acknowledged, or if ``stop`` (SIGINT/SIGTERM) ended it.
        """
        with spinning(self):
            log = self.get_logger()
            if not wait_for(self.missing_subscribers, self.timeout_s, log, stop):
                return stop.is_set()
            start = time.monotonic()
            self._pacer = Pacer(self.rate, stop)
            count = passes = 0
            while True:
                played = self._play(self._pacer)
                count, passes = count + played, passes + 1
                if stop.is_set() or not self.loop or played == 0:
                    break
            acked = all_acked(self.publishers_.values(), 3.0 if stop.is_set() else 30.0)
            log.info(
                f'replayed {count} messages on {len(self.publishers_)} topics '
                f'({passes} pass{"es" if passes > 1 else ""}) in '
                f'{time.monotonic() - start:.1f} s; all acknowledged: {acked}'
                + ('; stopped by a signal' if stop.is_set() else '')
            )
            return acked or stop.is_set()

    def _play(self, pacer: Pacer) -> int:
        """One pass over the bag from ``start_offset_s``; the number of messages published."""
        pacer.restart()
        first, count = None, 0
        for topic, log_time, data in raw_messages(self.bag, set(self.publishers_)):
            first = log_time if first is None else first
            offset_s = (log_time - first) * 1e-9 - self.start_offset_s
            if offset_s < 0:
                continue
            if not pacer.wait(offset_s):
                break
            self.publishers_[topic].publish(data)
            count += 1
        return count


def main(argv: list[str] | None = None) -> int:
    """Console entry point (``vmv-replay``, ``ros2 run virtual_measurement_vehicle replay``)."""
    return run_source('replay', __doc__ or '', ReplayNode, argv, scenario=False)


if __name__ == '__main__':
    raise SystemExit(main())
