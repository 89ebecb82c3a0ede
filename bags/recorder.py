"""Recording a run into a rosbag2 directory (metadata.yaml version 9 + one MCAP file), crash-safe.

The rosbags ``Writer`` is opened and closed explicitly, never used as a context manager: its
``__exit__`` discards the bag on any exception, and a recording must survive the exceptions and
signals that end a run early.

A process killed outright (SIGKILL, power-off of the container) cannot finalise anything, so the
file is kept repairable as it grows: every MCAP chunk is closed and the file flushed to the OS
once the log time has advanced by ``chunk_duration_ns`` since the chunk opened, or once
``flush_interval_s`` of wall time has passed since the last flush (a slow, real-time-factor < 1
recording holds no more either). What a killed writer loses is therefore the pending chunk, less
than one chunk duration of log time; ``vmv bag repair`` (bags/repair.py) rebuilds summary, index
and metadata.yaml from the chunks on disk. A metadata.yaml is written at open, so a killed
recording keeps its QoS profiles, type hashes and custom data (the scenario) for the repair.
"""

import time
from io import BytesIO
from pathlib import Path
from types import TracebackType

import yaml
from rosbags.interfaces import (
    Connection,
    ConnectionExtRosbag2,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.errors import WriterError
from rosbags.rosbag2.metadata import dump_qos_v9
from rosbags.rosbag2.storage_mcap import Channel, McapWriter, write_channel, write_string

from bags.cdr import typestore
from bags.errors import BagError
from bags.loss import stamp_from_cdr
from bags.topics import ESTIMATE, TOPICS, Topic

__all__ = ['BagRecorder', 'mark_jazzy', 'recorded_qos']

#: An infinite QoS duration as rosbag2 on Jazzy writes it (RMW_DURATION_INFINITE).
_FOREVER = QosTime(sec=9223372036, nsec=854775807)
#: The distribution written as ``ros_distro`` (rosbags would write 'rosbags').
ROS_DISTRO = 'jazzy'
#: Default bound on the log time one MCAP chunk spans (and so on what a SIGKILL loses) [ns].
CHUNK_DURATION_NS = 1_000_000_000
#: Default bound on the wall time between two flushes to the OS [s].
FLUSH_INTERVAL_S = 1.0


def recorded_qos(topic: Topic) -> Qos:
    """The QoS the topic is published with: reliable, keep-all; transient-local for estimates."""
    durability = QosDurability.TRANSIENT_LOCAL if topic == ESTIMATE else QosDurability.VOLATILE
    return Qos(
        history=QosHistory.KEEP_ALL,
        depth=0,
        reliability=QosReliability.RELIABLE,
        durability=durability,
        deadline=_FOREVER,
        lifespan=_FOREVER,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_FOREVER,
        avoid_ros_namespace_conventions=False,
    )


class McapStorage:
    """The things vmv needs from rosbags' MCAP writer that rosbags does not expose.

    This is the only place that touches rosbags internals (``Writer.storage``, an instance of
    ``rosbags.rosbag2.storage_mcap.McapWriter`` as of rosbags 0.11): closing the pending chunk
    before rosbags' own 1 MiB limit (``close_chunk()``, ``chunk``, ``bio``), naming the MCAP
    file (``path``), leaving channels without messages out of the Statistics record
    (``channel_stats``), and writing what rosbag2 on Jazzy writes where rosbags differs: the
    channels' ``topic_type_hash`` metadata (``add_connection``, ``channels``, ``schemas``) and
    ``ros_distro`` in the MCAP's rosbag2 metadata record (``close``).
    tests/bags/test_crash_safety.py and tests/bags/test_jazzy_layout.py check each, so a rosbags
    upgrade that changes them fails there and not in a recording.
    """

    __slots__ = ('_storage',)

    def __init__(self, writer: Writer) -> None:
        storage = writer.storage
        needed = ('close_chunk', 'chunk', 'bio', 'channel_stats', 'channels', 'schemas', 'close')
        if not isinstance(storage, McapWriter) or not all(
            hasattr(storage, name) for name in needed
        ):
            raise BagError(
                f'rosbags writer for {writer.path} has no MCAP storage with '
                f'{", ".join(needed)} (got {type(storage).__name__}); '
                'crash-safe recording needs rosbags 0.11'
            )
        self._storage = storage
        close = storage.close

        def add_connection(connection: Connection, offered_qos_profiles: str) -> None:
            # rosbags' own add_connection, plus the type hash rosbag2 stores on every channel
            metadata = BytesIO()
            for key, value in (
                ('offered_qos_profiles', offered_qos_profiles),
                ('topic_type_hash', connection.digest),
            ):
                write_string(metadata, key)
                write_string(metadata, value)
            assert isinstance(connection.ext, ConnectionExtRosbag2)
            channel = Channel(
                connection.id,
                connection.msgtype,
                connection.topic,
                connection.ext.serialization_format,
                metadata.getvalue(),
            )
            storage.channels.append(channel)
            storage.channel_stats[connection.id] = 0
            write_channel(storage.chunk.bio, channel, storage.schemas)

        def close_as_jazzy(version: int, metadata: str) -> None:
            rosbags_distro = 'ros_distro: rosbags'
            if rosbags_distro not in metadata:
                raise BagError(f'rosbags wrote no {rosbags_distro!r} into {storage.path}')
            close(version, metadata.replace(rosbags_distro, f'ros_distro: {ROS_DISTRO}'))

        storage.add_connection = add_connection  # type: ignore[method-assign]
        storage.close = close_as_jazzy  # type: ignore[method-assign]

    @property
    def path(self) -> Path:
        """The MCAP file being written."""
        return self._storage.path

    def move(self, path: Path) -> None:
        """Rename the open MCAP file; the writer keeps its handle and records the new name."""
        self._storage.path.rename(path)
        self._storage.path = path

    @property
    def chunk_has_messages(self) -> bool:
        """True if the pending (in-memory) chunk holds at least one message."""
        return bool(self._storage.chunk.msgs)

    def flush(self) -> None:
        """Write the pending chunk (if it holds messages) with its index, then flush to the OS."""
        if self._storage.chunk.msgs:
            self._storage.close_chunk()
        self._storage.bio.flush()

    def drop_empty_channel_counts(self) -> None:
        """Leave channels that got no message out of the Statistics record.

        The mcap writers do the same, and validators (pymcap-cli doctor) report a count for a
        channel without messages as a reference to an unknown channel.
        """
        stats = self._storage.channel_stats
        for channel_id in [cid for cid, count in stats.items() if count == 0]:
            del stats[channel_id]


def bag_metadata(
    *,
    mcap_name: str,
    connections: list[Connection],
    counts: dict[int, int],
    start_ns: int,
    end_ns: int,
    custom_data: dict[str, str],
) -> dict[str, object]:
    """metadata.yaml content (rosbag2 version 9) in the layout rosbags' writer produces."""
    total = sum(counts.values())
    duration = max(0, end_ns - start_ns) if total else 0
    start = start_ns if total else 0
    return {
        'rosbag2_bagfile_information': {
            'version': 9,
            'storage_identifier': 'mcap',
            'relative_file_paths': [mcap_name],
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': total,
            'topics_with_message_count': [
                {
                    'topic_metadata': {
                        'name': c.topic,
                        'type': c.msgtype,
                        'serialization_format': c.ext.serialization_format,
                        'offered_qos_profiles': dump_qos_v9(c.ext.offered_qos_profiles),
                        'type_description_hash': c.digest,
                    },
                    'message_count': counts.get(c.id, 0),
                }
                for c in connections
                if isinstance(c.ext, ConnectionExtRosbag2)
            ],
            'compression_format': '',
            'compression_mode': '',
            'files': [
                {
                    'path': mcap_name,
                    'starting_time': {'nanoseconds_since_epoch': start},
                    'duration': {'nanoseconds': duration},
                    'message_count': total,
                }
            ],
            'custom_data': dict(custom_data) or None,
            'ros_distro': ROS_DISTRO,
        }
    }


def write_metadata(path: Path, metadata: dict[str, object]) -> None:
    """Write metadata.yaml into the bag directory ``path`` atomically (temporary file + rename)."""
    tmp = path / 'metadata.yaml.tmp'
    tmp.write_text(yaml.safe_dump(metadata, sort_keys=False))
    tmp.replace(path / 'metadata.yaml')


def mark_jazzy(path: Path) -> None:
    """Name the distribution in the metadata.yaml a rosbags writer closed in bag ``path``."""
    metadata = yaml.safe_load((path / 'metadata.yaml').read_text())
    metadata['rosbag2_bagfile_information']['ros_distro'] = ROS_DISTRO
    write_metadata(path, metadata)


class BagRecorder:
    """Writes serialised messages of the run's topics into ``path`` (which must not exist).

    Use ``open()``/``close()`` explicitly or as a context manager; unlike rosbags' own writer,
    leaving the context through an exception closes the bag and keeps what was written. Chunks
    span less than ``chunk_duration_ns`` of log time and are flushed at least every
    ``flush_interval_s`` of wall time while messages arrive, so a killed recording loses less
    than that (see the module docstring).
    """

    def __init__(
        self,
        path: Path,
        *,
        mcap_stem: str | None = None,
        custom_data: dict[str, str] | None = None,
        chunk_duration_ns: int = CHUNK_DURATION_NS,
        flush_interval_s: float = FLUSH_INTERVAL_S,
    ) -> None:
        self.path = Path(path)
        self.mcap_stem = mcap_stem or self.path.name
        if self.path.exists():
            raise BagError(f'bag path {self.path} already exists; choose a new run folder')
        if chunk_duration_ns <= 0:
            raise BagError(f'chunk_duration_ns must be > 0, got {chunk_duration_ns!r}')
        if not flush_interval_s > 0:
            raise BagError(f'flush_interval_s must be > 0, got {flush_interval_s!r}')
        self.chunk_duration_ns = chunk_duration_ns
        self.flush_interval_s = flush_interval_s
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._custom_data = dict(custom_data or {})
        self._connections: dict[str, Connection] = {}
        self._storage: McapStorage | None = None
        self._log_time_ns = 0
        self._chunk_start_ns: int | None = None
        self._flushed_s = 0.0

    @property
    def mcap_path(self) -> Path:
        """The MCAP file of the bag."""
        return self.path / f'{self.mcap_stem}.mcap'

    def open(self) -> None:
        """Create the bag directory, register every topic of a run, write a first metadata.yaml."""
        try:
            self._writer.open()
        except WriterError as error:
            raise BagError(f'cannot create bag {self.path}: {error}') from error
        self._storage = McapStorage(self._writer)
        if self._storage.path != self.mcap_path:
            self._storage.move(self.mcap_path)
        for key, value in self._custom_data.items():
            self._writer.set_custom_data(key, value)
        for topic in TOPICS:
            self._connections[topic.name] = self._writer.add_connection(
                topic.name,
                topic.msgtype,
                typestore=typestore(),
                offered_qos_profiles=[recorded_qos(topic)],
            )
        write_metadata(
            self.path,
            bag_metadata(
                mcap_name=self.mcap_path.name,
                connections=list(self._connections.values()),
                counts={},
                start_ns=0,
                end_ns=0,
                custom_data=self._custom_data,
            ),
        )
        self._storage.flush()
        self._flushed_s = time.monotonic()

    def write(self, topic: str, data: bytes | memoryview) -> int:
        """Append one serialised message; return its log time [ns].

        The log time is the receive time in simulation time: the latest stamp recorded so far,
        never earlier than the message's own stamp. Log times therefore never decrease, and a
        delayed (smoothed) estimate is logged when it arrived while its header keeps the time
        the wheelset was at that distance.
        """
        if self._storage is None:
            raise BagError(f'bag {self.path} is not open for writing')
        connection = self._connections.get(topic)
        if connection is None:
            raise BagError(f'topic {topic!r} is not a topic of a vmv run')
        self._log_time_ns = max(self._log_time_ns, stamp_from_cdr(data))
        if self._chunk_start_ns is None:
            self._chunk_start_ns = self._log_time_ns
        else:
            now_s = time.monotonic()
            if (
                self._log_time_ns - self._chunk_start_ns >= self.chunk_duration_ns
                or now_s - self._flushed_s >= self.flush_interval_s
            ):
                self._storage.flush()
                self._flushed_s = now_s
                self._chunk_start_ns = self._log_time_ns
        self._writer.write(connection, self._log_time_ns, data)
        if not self._storage.chunk_has_messages:  # rosbags closed the chunk at its size limit
            self._chunk_start_ns = None
        return self._log_time_ns

    def close(self) -> None:
        """Finish the MCAP file (summary, index) and write the final metadata.yaml; idempotent."""
        if self._storage is not None:
            self._storage.drop_empty_channel_counts()
            self._storage = None
            self._writer.close()
            mark_jazzy(self.path)

    def __enter__(self) -> 'BagRecorder':
        self.open()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()
