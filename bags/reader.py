"""Reading a vmv run back from any rosbag2 MCAP recording into arrays, keyed by stamp.

What can be read: a rosbag2 directory (metadata.yaml of any version rosbags reads, one or several
MCAP files, i.e. a split recording, chunks uncompressed or compressed with zstd or lz4), a
directory of MCAP files without metadata.yaml (each file must be complete: a recording a killed
recorder left needs ``vmv bag repair``), or one ``.mcap`` file. With a :class:`~bags.topic_map.
TopicMap` the run's roles are read from the recorded topics it names (another namespace, other
names); every series is keyed by the vmv topic name of its role.
"""

import math
import warnings
from array import array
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
from bags.scan import READ_ERRORS, check_bag, mcap_problem, read_error
from bags.topic_map import TopicMap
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

    stamps_ns: dict[str, NDArray[np.int64]]
    joints: dict[str, JointSeries]
    odometry_stamps_ns: NDArray[np.int64]
    odometry_s_m: NDArray[np.float64]
    odometry_speed_m_s: NDArray[np.float64]
    diagnostics: list[tuple[int, list[Status]]]
    custom_data: dict[str, str]
    message_counts: dict[str, int]


class _SeriesBuilder:
    """A JointState topic gathered message by message into flat arrays (no message objects
    kept: a few bytes per value, so long recordings fit)."""

    __slots__ = ('names', 'positions', 'stamps', 'velocities')

    def __init__(self) -> None:
        self.names: tuple[str, ...] | None = None
        self.stamps = array('q')
        self.positions = array('d')
        self.velocities = array('d')

    def add(self, stamp: int, joints: Any) -> None:
        if self.names is None:
            self.names = joints.names
        elif joints.names != self.names:
            raise BagError(f'joint names changed at stamp {stamp}: {joints.names} vs {self.names}')
        width = len(self.names)
        self.stamps.append(stamp)
        positions = joints.positions
        self.positions.extend(
            positions if len(positions) == width else np.resize(positions, width).tolist()
        )
        velocities = joints.velocities
        self.velocities.extend(velocities if len(velocities) == width else (math.nan,) * width)

    def series(self) -> JointSeries:
        names = self.names or ()
        width = len(names)
        return JointSeries(
            stamps_ns=np.frombuffer(self.stamps, dtype=np.int64).copy(),
            names=names,
            positions=np.frombuffer(self.positions, dtype=np.float64).reshape(-1, width).copy(),
            velocities=np.frombuffer(self.velocities, dtype=np.float64).reshape(-1, width).copy(),
        )


def _custom_data(path: Path) -> dict[str, str]:
    if not (path / 'metadata.yaml').is_file():
        return {}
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


def _sources(path: Path) -> list[Path]:
    """What rosbags opens for ``path``: the bag directory, or its MCAP files in time order."""
    if path.is_file() and path.suffix == '.mcap':
        files = [path]
    elif path.is_dir() and not (path / 'metadata.yaml').exists():
        files = sorted(p for p in path.glob('*.mcap') if p.is_file())
        if not files:
            check_bag(path)  # raises: no metadata.yaml and no MCAP file
    else:
        check_bag(path)
        return [path]
    for file in files:
        problem = mcap_problem(file)
        if problem is not None:
            hint = f'; run `vmv bag repair {path}` to rebuild it' if problem[1] else ''
            raise BagError(f'{file} {problem[0]}{hint}')
    starts = {}
    for file in files:
        with Reader(file) as reader:
            starts[file] = reader.start_time if reader.message_count else 0
    return sorted(files, key=lambda f: (starts[f], f.name))


def _topic_types(sources: list[Path]) -> dict[str, str]:
    types: dict[str, str] = {}
    for source in sources:
        with Reader(source) as reader:
            types.update({c.topic: c.msgtype for c in reader.connections})
    return types


def read_run_bag(path: Path, topics: TopicMap | None = None) -> RunBag:
    """Read every topic of a vmv run from the recording at ``path`` (see the module docstring).

    Without a topic map, topics that are not topics of a run (name and type as in
    bags/topics.py) are skipped with a warning; with one, the roles it names are read (a
    required role missing or a topic of the wrong type raise a one-line :class:`BagError`) and
    the rest of the recording is left alone. A bag that cannot be read raises a
    :class:`BagError` saying why.
    """
    path = Path(path)
    stamps: dict[str, array[int]] = {}
    series: dict[str, _SeriesBuilder] = {}
    odometry = (array('q'), array('d'), array('d'))
    diagnostics: list[tuple[int, list[Status]]] = []
    run_types = {t.name: t.msgtype for t in TOPICS}
    try:
        sources = _sources(path)
        types = _topic_types(sources)
        if topics is None:
            names = {t: t for t, m in types.items() if run_types.get(t) == m}
            skipped = sorted(f'{t} ({m})' for t, m in types.items() if t not in names)
            if skipped:
                warnings.warn(
                    f'{path}: skipping topics that are not part of a vmv run: '
                    + ', '.join(skipped),
                    stacklevel=2,
                )
        else:
            names = topics.resolve(path, types)
        for source in sources:
            with Reader(source) as reader:
                connections = [
                    c
                    for c in reader.connections
                    if c.topic in names and c.msgtype == run_types[names[c.topic]]
                ]
                if not connections:  # rosbags reads every connection when given none
                    continue
                for connection, log_time, raw in reader.messages(connections=connections):
                    topic = names[connection.topic]
                    stamp = stamp_from_cdr(raw)
                    try:
                        message = _decode(raw, connection.msgtype)
                    except (SerdeError, BagError) as error:  # chunks carry no CRC: this shows it
                        raise BagError(
                            f'{path}: the message on {connection.topic} at log time {log_time} '
                            f'ns is not a valid {connection.msgtype} ({error}); the file is '
                            'damaged'
                        ) from error
                    stamps.setdefault(topic, array('q')).append(stamp)
                    msgtype = run_types[topic]
                    if msgtype == 'sensor_msgs/msg/JointState':
                        series.setdefault(topic, _SeriesBuilder()).add(stamp, message)
                    elif topic == ODOMETRY.name:
                        odometry[0].append(stamp)
                        odometry[1].append(message.s_m)
                        odometry[2].append(message.speed_m_s)
                    elif topic == DIAGNOSTICS.name:
                        diagnostics.append((stamp, statuses_of(message)))
    except READ_ERRORS as error:
        raise read_error(path, error) from error
    custom = _custom_data(path) if path.is_dir() else {}
    return RunBag(
        stamps_ns={topic: np.frombuffer(v, dtype=np.int64).copy() for topic, v in stamps.items()},
        joints={topic: builder.series() for topic, builder in series.items()},
        odometry_stamps_ns=np.frombuffer(odometry[0], dtype=np.int64).copy(),
        odometry_s_m=np.frombuffer(odometry[1], dtype=np.float64).copy(),
        odometry_speed_m_s=np.frombuffer(odometry[2], dtype=np.float64).copy(),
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
