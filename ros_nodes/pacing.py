"""What the vmv node processes share: signals, spinning while they work, pacing, acknowledgement.

Every node answers ``ros2 param``, ``ros2 node info`` and its services while it works: the
publishing nodes (simulator, replay) spin an executor in a background thread during their publish
loops. SIGINT and SIGTERM (Ctrl-C, ``ros2 launch`` shutting down) do not kill a node mid-write:
they set a stop event, the node ends its run cleanly (last status, bag, report) and exits 0.
"""

import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType
from typing import Any, Protocol

import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from ros_nodes.convert import node_help

__all__ = [
    'FASTDDS_PROFILES',
    'Pacer',
    'Source',
    'all_acked',
    'init_node',
    'run_source',
    'spin_until',
    'spinning',
    'wait_for',
]

#: Fast DDS XML defaults of the nodes: short reliable-protocol timers (the file says why).
FASTDDS_PROFILES = Path(__file__).with_name('fastdds_profiles.xml')


class Source(Protocol):
    """A node that publishes a whole run in :meth:`run` and says whether it was all delivered."""

    def run(self, stop: threading.Event) -> bool: ...

    def destroy_node(self) -> Any: ...


def init_node(argv: list[str] | None) -> threading.Event:
    """``rclpy.init`` with vmv's own SIGINT/SIGTERM handling; the returned event is set on either.

    rclpy's handlers would shut the context down at once, so a node could no longer publish its
    last status nor log; vmv's let the node finish its run and exit with status 0. Fast DDS
    reads :data:`FASTDDS_PROFILES` unless ``FASTRTPS_DEFAULT_PROFILES_FILE`` names another file.
    """
    os.environ.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE', str(FASTDDS_PROFILES))
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()

    def on_signal(signum: int, frame: FrameType | None) -> None:
        stop.set()

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_signal)
    return stop


@contextmanager
def spinning(node: Node) -> Iterator[None]:
    """Spin ``node`` in a background thread (parameter and other services) while the body runs."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    done = threading.Event()

    def spin() -> None:
        while not done.is_set() and node.context.ok():
            executor.spin_once(timeout_sec=0.1)

    thread = threading.Thread(target=spin, name=f'{node.get_name()}-spin', daemon=True)
    thread.start()
    try:
        yield
    finally:
        done.set()
        thread.join(timeout=5.0)
        executor.shutdown(timeout_sec=1.0)


def spin_until(
    executor: Any,
    node: Node,
    done: Callable[[], bool],
    timeout_s: float | None = None,
    poll_s: float = 0.02,
) -> bool:
    """Run ``node``'s callbacks on ``executor`` until ``done()`` (checked every ``poll_s`` by a
    timer) or ``timeout_s``; True if done.

    The callbacks run inside the executor's own loop (``spin_until_future_complete``), not one
    ``spin_once`` call per message: on a loaded machine every ``spin_once`` of the
    EventsExecutor waited for a scheduler wake-up, so the estimator drained a backlog of 4000
    samples in 2.6-6 s instead of 0.15 s (the same CPU time per message, 7-14 us).
    """
    if done():
        return True
    finished = Future()

    def check() -> None:
        if done() and not finished.done():
            finished.set_result(True)

    timer = node.create_timer(poll_s, check)
    deadline = None if timeout_s is None else time.monotonic() + timeout_s
    try:
        # in slices: the EventsExecutor handles nothing with timeout_sec=None (rclpy 7.1.6)
        while not finished.done() and (deadline is None or time.monotonic() < deadline):
            left = 1.0 if deadline is None else min(1.0, max(deadline - time.monotonic(), 0.0))
            executor.spin_until_future_complete(finished, timeout_sec=left)
    finally:
        node.destroy_timer(timer)
    return finished.done() or done()


def wait_for(
    missing: Callable[[], list[str]], timeout_s: float, logger: Any, stop: threading.Event
) -> bool:
    """Poll ``missing()`` until it is empty; say who is missing every 5 s and at the timeout.

    False on the timeout or when ``stop`` is set.
    """
    deadline = time.monotonic() + timeout_s
    said = time.monotonic()
    while names := missing():
        now = time.monotonic()
        if now > deadline:
            logger.error(
                f'nobody subscribes to: {", ".join(names)}; giving up after {timeout_s:g} s'
            )
            return False
        if now - said > 5.0:
            logger.info(f'waiting for subscribers: {", ".join(names)}')
            said = now
        if stop.wait(0.05):
            return False
    return True


class Pacer:
    """Releases simulated times ``offset_s`` at ``rate`` times wall time; the rate may change.

    ``rate`` 0 means unpaced. A new rate (``ros2 param set``) applies from the sample last
    released, so the run neither jumps nor stalls.
    """

    def __init__(self, rate: float, stop: threading.Event) -> None:
        self._lock = threading.Lock()
        self._rate = rate
        self._stop = stop
        self._anchor: tuple[float, float] | None = None  # (wall [s], simulated offset [s])
        self._last_s = 0.0

    def restart(self) -> None:
        """The next released time starts a new pass (a replay loop)."""
        with self._lock:
            self._anchor = None

    def set_rate(self, rate: float) -> None:
        """Pace at ``rate`` from now on."""
        with self._lock:
            if self._anchor is not None:
                self._anchor = (time.monotonic(), self._last_s)
            self._rate = rate

    def wait(self, offset_s: float) -> bool:
        """Sleep until ``offset_s`` is due; False (at once) if the run is to stop."""
        while not self._stop.is_set():
            with self._lock:
                if self._anchor is None:
                    self._anchor = (time.monotonic(), offset_s)
                wall_s, start_s = self._anchor
                delay = (
                    wall_s + (offset_s - start_s) / self._rate - time.monotonic()
                    if self._rate > 0
                    else 0.0
                )
                if delay <= 0:
                    self._last_s = offset_s
                    return True
            self._stop.wait(min(delay, 0.1))  # a rate change is seen within 0.1 s
        return False


def all_acked(publishers: Iterable[Publisher], timeout_s: float = 30.0) -> bool:
    """Wait until every subscriber acknowledged every message of every publisher."""
    return all(p.wait_for_all_acked(Duration(seconds=timeout_s)) for p in publishers)


def run_source(
    name: str, doc: str, factory: Callable[[], Source], argv: list[str] | None, scenario: bool
) -> int:
    """``main()`` of a publishing node: 0 if everything was delivered or the run was stopped by
    SIGINT/SIGTERM, 1 if not delivered, 2 on bad input."""
    if node_help(name, doc, argv, scenario=scenario):
        return 0
    stop = init_node(argv)
    try:
        node = factory()
        try:
            return 0 if node.run(stop) else 1
        finally:
            node.destroy_node()
    except ValueError as error:
        print(f'{name}: {error}', file=sys.stderr)
        return 2
    finally:
        rclpy.try_shutdown()
