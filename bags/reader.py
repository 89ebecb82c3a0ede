"""Reading a vmv run back from any rosbag2 MCAP directory into arrays, keyed by stamp."""

import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray
from rosbags.rosbag2 import Reader
from rosbags.serde import SerdeError

from bags.cdr import deserialize, statuses_of
from bags.errors import BagError
from bags.fast_cdr import parse_joints, parse_odometry
from bags.loss import stamp_from_cdr
from bags.records import Status
from bags.scan import READ_ERRORS, check_bag, read_error
from bags.topics import CLOCK, DIAGNOSTICS, ODOMETRY, TOPICS

__all__ = ['JointSeries', 'RunBag', 'bag_topics', 'raw_messages', 'read_run_bag']


@dataclass(frozen=True, slots=True, kw_only=True)
class JointSeries:
    """A JointState topic as arrays: stamps (n,), positions and velocities (n, m)."""

    stamps_ns: NDArray[np.int64]
    names: tuple[str, ...]
    positions: NDArray[np.float64]
    velocities: NDArray[np.float64]

    def position(self, name: str) -> NDArray[np.float64]:
        """Positions of the joint ``name``, shape (n,)."""
        if name not in self.names:
            raise BagError(f'joint {name!r} not in {self.names}')
        return np.asarray(self.positions[:, self.names.index(name)], dtype=np.float64)


@dataclass(frozen=True, slots=True, kw_only=True)
class RunBag:
    """What a run's bag holds: raw stamps per topic in log order, decoded series, metadata."""

    stamps_ns: dict[str, list[int]]
    joints: dict[str, JointSeries]
    odometry_stamps_ns: NDArray[np.int64]
    odometry_s_m: NDArray[np.float64]
    odometry_speed_m_s: NDArray[np.float64]
    diagnostics: list[tuple[int, list[Status]]]
    custom_data: dict[str, str]
    message_counts: dict[str, int]


def _joint_series(rows: list[tuple[int, Any]]) -> JointSeries:
    names = rows[0][1].names if rows else ()
    for stamp, joints in rows:
        if joints.names != names:
            raise BagError(f'joint names changed at stamp {stamp}: {joints.names} vs {names}')
    width = len(names)
    positions = np.array([np.resize(j.positions, width) for _, j in rows]).reshape(-1, width)
    velocities = np.array(
        [j.velocities if len(j.velocities) == width else np.full(width, np.nan) for _, j in rows]
    ).reshape(-1, width)
    return JointSeries(
        stamps_ns=np.array([stamp for stamp, _ in rows], dtype=np.int64),
        names=names,
        positions=positions,
        velocities=velocities,
    )


def _custom_data(path: Path) -> dict[str, str]:
    metadata = yaml.safe_load((path / 'metadata.yaml').read_text())
    custom = metadata['rosbag2_bagfile_information'].get('custom_data') or {}
    return {str(k): str(v) for k, v in custom.items()}


def _decode(raw: bytes | memoryview, msgtype: str) -> Any:
    """The per-step messages with the hand-written parsers, the rest through the type store."""
    if msgtype == 'sensor_msgs/msg/JointState':
        return parse_joints(raw)
    if msgtype == ODOMETRY.msgtype:
        return parse_odometry(raw)
    if msgtype == CLOCK.msgtype:
        return None  # the stamp is all there is
    return deserialize(raw, msgtype)


def read_run_bag(path: Path) -> RunBag:
    """Read every topic of a vmv run from the bag at ``path`` (a rosbag2 directory).

    Topics that are not topics of a run (name and type as in bags/topics.py) are skipped with a
    warning; a bag that cannot be read raises a :class:`BagError` saying why.
    """
    path = Path(path)
    run_topics = {(t.name, t.msgtype) for t in TOPICS}
    stamps: dict[str, list[int]] = {}
    decoded: dict[str, list[tuple[int, Any]]] = {}
    try:
        check_bag(path)
        with Reader(path) as reader:
            types = {c.topic: c.msgtype for c in reader.connections}
            connections = [c for c in reader.connections if (c.topic, c.msgtype) in run_topics]
            skipped = sorted(
                {f'{c.topic} ({c.msgtype})' for c in reader.connections}
                - {f'{c.topic} ({c.msgtype})' for c in connections}
            )
            if skipped:
                warnings.warn(
                    f'{path}: skipping topics that are not part of a vmv run: '
                    + ', '.join(skipped),
                    stacklevel=2,
                )
            # rosbags reads every connection when given none: give it none only if there are none
            messages = reader.messages(connections=connections) if connections else iter(())
            for connection, log_time, raw in messages:
                stamp = stamp_from_cdr(raw)
                try:
                    message = _decode(raw, connection.msgtype)
                except (SerdeError, BagError) as error:  # chunks carry no CRC: only this shows it
                    raise BagError(
                        f'{path}: the message on {connection.topic} at log time {log_time} ns '
                        f'is not a valid {connection.msgtype} ({error}); the file is damaged'
                    ) from error
                stamps.setdefault(connection.topic, []).append(stamp)
                decoded.setdefault(connection.topic, []).append((stamp, message))
    except READ_ERRORS as error:
        raise read_error(path, error) from error
    custom = _custom_data(path)
    joints = {
        topic: _joint_series(rows)
        for topic, rows in decoded.items()
        if types[topic] == 'sensor_msgs/msg/JointState'
    }
    odometry = decoded.get(ODOMETRY.name, [])
    diagnostics = [(stamp, statuses_of(msg)) for stamp, msg in decoded.get(DIAGNOSTICS.name, [])]
    return RunBag(
        stamps_ns=stamps,
        joints=joints,
        odometry_stamps_ns=np.array([stamp for stamp, _ in odometry], dtype=np.int64),
        odometry_s_m=np.array([o.s_m for _, o in odometry], dtype=np.float64),
        odometry_speed_m_s=np.array([o.speed_m_s for _, o in odometry], dtype=np.float64),
        diagnostics=diagnostics,
        custom_data=custom,
        message_counts={topic: len(v) for topic, v in stamps.items()},
    )


def bag_topics(path: Path) -> dict[str, str]:
    """Topic name -> message type of every connection in the bag."""
    path = Path(path)
    try:
        check_bag(path)
        with Reader(path) as reader:
            return {c.topic: c.msgtype for c in reader.connections}
    except READ_ERRORS as error:
        raise read_error(path, error) from error


def raw_messages(path: Path, topics: set[str] | None = None) -> Iterator[tuple[str, int, bytes]]:
    """(topic, log time [ns], CDR bytes) of the bag's messages in log-time order."""
    path = Path(path)
    try:
        check_bag(path)
        with Reader(path) as reader:
            connections = [c for c in reader.connections if topics is None or c.topic in topics]
            if not connections:  # rosbags would read every connection when given none
                return
            for connection, log_time, raw in reader.messages(connections=connections):
                yield connection.topic, log_time, bytes(raw)
    except READ_ERRORS as error:
        raise read_error(path, error) from error
