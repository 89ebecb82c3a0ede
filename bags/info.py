"""What a rosbag2 MCAP bag holds: topics, types, counts, duration, sample grid and losses.

Works on any rosbag2 directory. Topics whose messages start with a stamp (a std_msgs/Header or a
builtin_interfaces/Time first, as every vmv topic) have their stamps read; the grid topics of a
vmv run (bags/topics.py) share one sample grid, t_k = t_0 + k T with T the most common stamp
step, and are counted against it with :class:`bags.loss.LossCounter`. Other stamped topics get
their own grid if their stamps lie on one; topics without a stamp are only counted.
"""

from collections import Counter
from dataclasses import dataclass
from itertools import pairwise
from pathlib import Path
from typing import Any

import yaml
from rosbags.interfaces import Connection, ConnectionExtRosbag2
from rosbags.rosbag2 import Reader
from rosbags.typesys import (
    Stores,
    TypesysError,
    get_types_from_idl,
    get_types_from_msg,
    get_typestore,
)

from bags.cdr import typestore
from bags.errors import BagError
from bags.loss import LossCounter, LossReport, stamp_from_cdr
from bags.scan import READ_ERRORS, check_bag, find_mcap, read_error
from bags.topics import GRID_TOPICS, TOPICS

__all__ = ['BagInfo', 'Grid', 'TopicInfo', 'bag_info', 'format_info']

_STAMP_TYPES = {'std_msgs/msg/Header', 'builtin_interfaces/msg/Time'}
#: A topic's stamps count as on a grid if at most this share of them is off it.
_OFF_GRID_SHARE = 0.1


@dataclass(frozen=True, slots=True, kw_only=True)
class Grid:
    """A sample grid t_k = first_ns + k period_ns, k < samples."""

    first_ns: int
    period_ns: int
    samples: int

    @property
    def last_ns(self) -> int:
        """Stamp of the last sample [ns]."""
        return self.first_ns + (self.samples - 1) * self.period_ns


@dataclass(frozen=True, slots=True, kw_only=True)
class TopicInfo:
    """One topic: type, count and, for stamped topics, stamp range, grid and losses."""

    name: str
    msgtype: str
    count: int
    stamped: bool
    first_stamp_ns: int | None = None
    last_stamp_ns: int | None = None
    grid: Grid | None = None
    losses: LossReport | None = None


@dataclass(frozen=True, slots=True, kw_only=True)
class BagInfo:
    """A bag's summary (see the module docstring)."""

    path: Path
    mcap: Path
    size_bytes: int
    storage: str
    version: int
    message_count: int
    start_ns: int | None
    end_ns: int | None
    custom_data: dict[str, str]
    topics: tuple[TopicInfo, ...]
    grid: Grid | None

    @property
    def vmv_run(self) -> bool:
        """True if the bag was recorded by vmv (it carries the run's scenario)."""
        return 'vmv/scenario' in self.custom_data

    @property
    def duration_s(self) -> float:
        """Log time from the first to the last message [s]."""
        if self.start_ns is None or self.end_ns is None:
            return 0.0
        return (self.end_ns - self.start_ns) * 1e-9

    @property
    def clean(self) -> bool:
        """True if no topic on a grid has a loss."""
        return all(t.losses.clean for t in self.topics if t.losses is not None)

    def to_json(self) -> dict[str, Any]:
        """Plain-data form for ``vmv bag info --json``."""

        def grid(g: Grid | None) -> dict[str, int] | None:
            return (
                None
                if g is None
                else {
                    'first_ns': g.first_ns,
                    'period_ns': g.period_ns,
                    'samples': g.samples,
                }
            )

        def losses(r: LossReport | None) -> dict[str, int] | None:
            return None if r is None else r.as_dict()

        return {
            'path': str(self.path),
            'file': self.mcap.name,
            'size_bytes': self.size_bytes,
            'storage': self.storage,
            'version': self.version,
            'message_count': self.message_count,
            'start_ns': self.start_ns,
            'end_ns': self.end_ns,
            'duration_s': self.duration_s,
            'vmv_run': self.vmv_run,
            'custom_data_keys': sorted(self.custom_data),
            'grid': grid(self.grid),
            'clean': self.clean,
            'topics': [
                {
                    'name': t.name,
                    'type': t.msgtype,
                    'count': t.count,
                    'stamped': t.stamped,
                    'first_stamp_ns': t.first_stamp_ns,
                    'last_stamp_ns': t.last_stamp_ns,
                    'grid': grid(t.grid),
                    'losses': losses(t.losses),
                }
                for t in self.topics
            ],
        }


def _first_field_is_stamp(connection: Connection) -> bool:
    """True if the message type's first field is a Header or a Time (so the CDR starts with it)."""
    ext = connection.ext
    if not isinstance(ext, ConnectionExtRosbag2) or ext.serialization_format != 'cdr':
        return False
    fielddefs: Any
    if connection.msgtype in typestore().fielddefs:
        fielddefs = typestore().fielddefs
    else:
        store = get_typestore(Stores.EMPTY)
        try:
            text = connection.msgdef.data
            if text.startswith('=' * 80 + '\nIDL: '):
                store.register(get_types_from_idl(text))
            else:
                store.register(get_types_from_msg(text, connection.msgtype))
        except (TypesysError, KeyError, ValueError):
            return False
        fielddefs = store.fielddefs
    fields = fielddefs.get(connection.msgtype, ((), ()))[1]
    if not fields:
        return False
    kind = fields[0][1]
    return isinstance(kind, tuple) and len(kind) == 2 and kind[1] in _STAMP_TYPES


def _count(stamps: list[int], grid: Grid) -> LossReport:
    counter = LossCounter(first_ns=grid.first_ns, period_ns=grid.period_ns, expected=grid.samples)
    for stamp in stamps:
        counter.add(stamp)
    return counter.report()


def _grid(stamp_lists: list[list[int]]) -> Grid | None:
    """The grid shared by the stamp lists: most common step, first to last stamp of all."""
    pooled: Counter[int] = Counter()
    for stamps in stamp_lists:
        distinct = sorted(set(stamps))
        pooled.update(b - a for a, b in pairwise(distinct))
    if not pooled:
        return None
    period = pooled.most_common(1)[0][0]
    first = min(min(s) for s in stamp_lists if s)
    last = max(max(s) for s in stamp_lists if s)
    return Grid(first_ns=first, period_ns=period, samples=(last - first) // period + 1)


def bag_info(path: Path) -> BagInfo:
    """Summarise the bag directory ``path``; a :class:`BagError` says what is wrong with it."""
    path = Path(path)
    grid_topics = {(t.name, t.msgtype) for t in GRID_TOPICS}
    off_grid_topics = {(t.name, t.msgtype) for t in TOPICS if not t.on_grid}
    try:
        check_bag(path)
        mcap = find_mcap(path)
        with Reader(path) as reader:
            connections = list(reader.connections)
            stamped = {c.id: _first_field_is_stamp(c) for c in connections}
            stamps: dict[int, list[int]] = {c.id: [] for c in connections}
            counts: dict[int, int] = dict.fromkeys(stamps, 0)
            start_ns: int | None = None
            end_ns: int | None = None
            for connection, log_time, raw in reader.messages():
                counts[connection.id] += 1
                start_ns = log_time if start_ns is None else min(start_ns, log_time)
                end_ns = log_time if end_ns is None else max(end_ns, log_time)
                if stamped[connection.id]:
                    try:
                        stamps[connection.id].append(stamp_from_cdr(raw))
                    except BagError:  # too short for a stamp: not what its type says
                        stamped[connection.id] = False
        metadata = yaml.safe_load((path / 'metadata.yaml').read_text())
        info = metadata['rosbag2_bagfile_information']
        storage, version = info['storage_identifier'], info['version']
        custom = {str(k): str(v) for k, v in (info.get('custom_data') or {}).items()}
    except READ_ERRORS as error:
        raise read_error(path, error) from error
    on_vmv_grid = [c for c in connections if (c.topic, c.msgtype) in grid_topics and stamps[c.id]]
    shared = _grid([stamps[c.id] for c in on_vmv_grid])
    topics = []
    for c in connections:
        own = stamps[c.id] if stamped[c.id] else []
        grid: Grid | None = None
        losses: LossReport | None = None
        if own and (c.topic, c.msgtype) in grid_topics:
            grid = shared
        elif own and (c.topic, c.msgtype) not in off_grid_topics:
            grid = _grid([own])
        if grid is not None:
            losses = _count(own, grid)
            if losses.off_grid > _OFF_GRID_SHARE * len(own):
                # irregular stamps (a real vehicle's recording, an estimate on the distance
                # grid): there is no time grid to count losses against
                grid, losses = None, None
        topics.append(
            TopicInfo(
                name=c.topic,
                msgtype=c.msgtype,
                count=counts[c.id],
                stamped=bool(own),
                first_stamp_ns=min(own) if own else None,
                last_stamp_ns=max(own) if own else None,
                grid=grid,
                losses=losses,
            )
        )
    if shared is not None and all(t.grid is None for t in topics):
        shared = None
    return BagInfo(
        path=path,
        mcap=mcap,
        size_bytes=mcap.stat().st_size,
        storage=str(storage),
        version=int(version),
        message_count=sum(counts.values()),
        start_ns=start_ns,
        end_ns=end_ns,
        custom_data=custom,
        topics=tuple(topics),
        grid=shared,
    )


def _seconds(ns: int | None) -> str:
    return '-' if ns is None else f'{ns * 1e-9:.3f} s'


def _period(grid: Grid | None) -> str:
    return '-' if grid is None else f'{grid.period_ns * 1e-6:.3f} ms'


def format_info(info: BagInfo) -> str:
    """The plain-text report of ``vmv bag info``."""
    size_mib = info.size_bytes / 2**20
    lines = [
        f'bag        {info.path}',
        f'file       {info.mcap.name} ({size_mib:.2f} MiB, storage {info.storage}, '
        f'rosbag2 version {info.version})',
        f'messages   {info.message_count} on {len(info.topics)} topics, log time '
        f'{_seconds(info.start_ns)} to {_seconds(info.end_ns)} '
        f'(duration {info.duration_s:.3f} s)',
        f'vmv run    {"yes (scenario in custom data vmv/scenario)" if info.vmv_run else "no"}',
    ]
    if info.grid is not None:
        g = info.grid
        lines.append(
            f'grid       period {_period(g)} ({1e9 / g.period_ns:.3f} Hz), {g.samples} samples '
            f'from {_seconds(g.first_ns)} to {_seconds(g.last_ns)}'
        )
    width = max([len(t.name) for t in info.topics] + [5])
    type_width = max([len(t.msgtype) for t in info.topics] + [4])
    lines += [
        '',
        f'{"topic":{width}}  {"type":{type_width}}  {"count":>7}  {"period":>10}  '
        f'{"dropped":>7}  {"duplicated":>10}  {"out of order":>12}  {"off grid":>8}',
    ]
    for t in info.topics:
        row = f'{t.name:{width}}  {t.msgtype:{type_width}}  {t.count:>7}  {_period(t.grid):>10}'
        if t.losses is not None:
            r = t.losses
            row += f'  {r.dropped:>7}  {r.duplicated:>10}  {r.out_of_order:>12}  {r.off_grid:>8}'
        elif t.stamped:
            row += '  (stamped, not on a grid)'
        else:
            row += '  (no stamp: counted only)' if t.count else ''
        lines.append(row.rstrip())
    counted = [(t.name, t.losses) for t in info.topics if t.losses is not None]
    lossy = [(name, r) for name, r in counted if not r.clean]
    lines.append('')
    if not counted:
        lines.append('losses     no topic on a sample grid')
    elif not lossy:
        lines.append('losses     none: every sample of every grid topic once, in order')
    else:
        for name, r in lossy:
            lines.append(
                f'losses     {name}: {r.dropped} dropped, {r.duplicated} duplicated, '
                f'{r.out_of_order} out of order, {r.off_grid} off the grid'
            )
    return '\n'.join(lines)
