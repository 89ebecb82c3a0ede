"""Rebuilding a readable bag (summary, index, metadata.yaml) from what a killed writer left.

:func:`repair_bag` reads the MCAP file with :class:`bags.scan.McapScan`, which keeps every
complete chunk and every complete message of a partly written uncompressed chunk, and writes those
messages into a new MCAP file with rosbags' writer, taking type hashes, QoS profiles and custom
data from the old metadata.yaml where there is one and from the MCAP records otherwise. The
original file is kept beside it as ``<name>.mcap.orig`` (and an existing metadata.yaml as
``metadata.yaml.orig``); a bag that is already complete is left as it is.
"""

import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.records import Channel, Message, Metadata, Schema
from rosbags.interfaces import Connection, Qos
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.errors import ReaderError, WriterError
from rosbags.rosbag2.metadata import parse_qos
from rosbags.typesys import (
    Stores,
    TypesysError,
    get_types_from_idl,
    get_types_from_msg,
    get_typestore,
)

from bags.errors import BagError
from bags.recorder import McapStorage, mark_jazzy
from bags.scan import McapScan, find_mcap, mcap_problem, metadata_files, read_metadata

__all__ = ['RepairReport', 'repair_bag']

_REPAIR_DIR = '.vmv-repair'


@dataclass(frozen=True, slots=True, kw_only=True)
class RepairReport:
    """What :func:`repair_bag` found and kept."""

    bag: Path
    mcap: Path
    backup: Path | None
    repaired: bool
    recovered: dict[str, int]
    start_ns: int | None
    end_ns: int | None
    discarded_bytes: int
    lost_spans_ns: tuple[tuple[int, int], ...] = ()
    problems: tuple[str, ...] = field(default=())

    @property
    def messages(self) -> int:
        """Messages in the repaired bag."""
        return sum(self.recovered.values())

    @property
    def lost_s(self) -> float | None:
        """Log time [s] of chunks known to be lost (partly written or unreadable), if any."""
        if not self.lost_spans_ns:
            return None
        return sum(max(0, b - a) for a, b in self.lost_spans_ns) * 1e-9


def _schema_text(schema: Schema, mcap: Path) -> str:
    try:
        return schema.data.decode()
    except UnicodeDecodeError as error:
        raise BagError(f'{mcap}: the schema of {schema.name} is not text ({error})') from error


def _type_hash(
    schema: Schema, channel: Channel, known: dict[tuple[str, str], str], text: str
) -> str:
    digest = known.get((channel.topic, schema.name)) or channel.metadata.get('topic_type_hash')
    if digest:
        return digest
    store = get_typestore(Stores.EMPTY)
    try:
        if schema.encoding == 'ros2idl':
            store.register(get_types_from_idl(text))
        else:
            store.register(get_types_from_msg(text, schema.name))
        return store.hash_rihs01(schema.name)
    except (TypesysError, KeyError) as error:
        raise BagError(
            f'cannot compute the type hash of {channel.topic} ({schema.name}) from its schema: '
            f'{error}'
        ) from error


def _qos(channel: Channel, known: dict[str, Any]) -> list[Qos]:
    profiles = known.get(channel.topic) or channel.metadata.get('offered_qos_profiles', '')
    try:
        return parse_qos(profiles)
    except (ReaderError, KeyError, TypeError, ValueError, AttributeError):
        return []  # damaged QoS text: the topic is kept without its offered profiles


def _known_topics(info: dict[str, Any]) -> tuple[dict[tuple[str, str], str], dict[str, Any]]:
    hashes: dict[tuple[str, str], str] = {}
    qos: dict[str, Any] = {}
    for entry in info.get('topics_with_message_count') or []:
        meta = entry.get('topic_metadata', {}) if isinstance(entry, dict) else {}
        if isinstance(meta.get('name'), str) and isinstance(meta.get('type'), str):
            if meta.get('type_description_hash'):
                hashes[(meta['name'], meta['type'])] = str(meta['type_description_hash'])
            if meta.get('offered_qos_profiles'):
                qos[meta['name']] = meta['offered_qos_profiles']
    return hashes, qos


def _custom_data(info: dict[str, Any], metadata: list[Metadata]) -> dict[str, str]:
    custom = info.get('custom_data')
    if not isinstance(custom, dict):
        custom = {}
        for record in metadata:
            if record.name == 'rosbag2' and 'serialized_metadata' in record.metadata:
                try:
                    stored = yaml.safe_load(record.metadata['serialized_metadata'])
                except yaml.YAMLError:
                    continue
                if isinstance(stored, dict) and isinstance(stored.get('custom_data'), dict):
                    custom = stored['custom_data']
    return {str(k): str(v) for k, v in custom.items()}


def repair_bag(bag: Path) -> RepairReport:
    """Rebuild the bag directory ``bag`` (summary, index, metadata.yaml) from its MCAP records.

    The original MCAP file is kept as ``<name>.mcap.orig`` and an existing metadata.yaml as
    ``metadata.yaml.orig``; a bag that is already complete is left as it is.
    """
    bag = Path(bag)
    mcap = find_mcap(bag)
    backup = mcap.with_name(mcap.name + '.orig')
    info = read_metadata(bag)
    hashes, qos = _known_topics(info)
    found = mcap_problem(mcap)
    if found is not None and not found[1]:
        raise BagError(f'{mcap} {found[0]}; there is nothing to repair from')
    scan = McapScan(mcap)
    work = bag / _REPAIR_DIR
    if work.exists():
        shutil.rmtree(work)  # left by an interrupted repair; it only ever holds our output
    writer = Writer(work, version=9, storage_plugin=StoragePlugin.MCAP)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Connection | None] = {}
    recovered: dict[str, int] = {}
    metadata: list[Metadata] = []
    start_ns: int | None = None
    end_ns: int | None = None
    try:
        writer.open()
        storage = McapStorage(writer)
        storage.move(work / mcap.name)
        for record in scan.records():
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel) and record.id not in channels:
                schema = schemas.get(record.schema_id)
                if schema is None:
                    scan.problems.append(f'channel {record.topic} has no schema; skipped')
                    channels[record.id] = None
                    continue
                if record.message_encoding != 'cdr':  # rosbag2's only one: a damaged record
                    scan.problems.append(
                        f'channel {record.topic} has message encoding '
                        f'{record.message_encoding!r}, not cdr; skipped'
                    )
                    channels[record.id] = None
                    continue
                text = _schema_text(schema, mcap)
                channels[record.id] = writer.add_connection(
                    record.topic,
                    schema.name,
                    msgdef=text,
                    rihs01=_type_hash(schema, record, hashes, text),
                    serialization_format='cdr',
                    offered_qos_profiles=_qos(record, qos),
                )
                recovered.setdefault(record.topic, 0)
            elif isinstance(record, Message):
                connection = channels.get(record.channel_id)
                if connection is None:
                    continue
                writer.write(connection, record.log_time, record.data)
                recovered[connection.topic] += 1
                start_ns = record.log_time if start_ns is None else min(start_ns, record.log_time)
                end_ns = record.log_time if end_ns is None else max(end_ns, record.log_time)
            elif isinstance(record, Metadata):
                metadata.append(record)
        if scan.complete and found is not None:
            scan.problems.append('the data section is complete but the summary is cut off')
        already = (
            found is None
            and scan.complete
            and not scan.problems
            and info.get('message_count') == sum(recovered.values())
            and bool(metadata_files(bag))
        )
        if already:
            writer.abort()
        else:
            for key, value in _custom_data(info, metadata).items():
                writer.set_custom_data(key, value)
            storage.drop_empty_channel_counts()
            writer.close()
            mark_jazzy(work)
            if backup.exists() or (bag / 'metadata.yaml.orig').exists():
                raise BagError(
                    f'{backup} or metadata.yaml.orig already exists in {bag} (kept by an '
                    'earlier repair); move them away to repair again'
                )
            os.replace(mcap, backup)
            if (bag / 'metadata.yaml').exists():
                os.replace(bag / 'metadata.yaml', bag / 'metadata.yaml.orig')
            os.replace(work / mcap.name, mcap)
            os.replace(work / 'metadata.yaml', bag / 'metadata.yaml')
    except (WriterError, OSError) as error:
        raise BagError(f'cannot repair bag {bag}: {error}') from error
    finally:
        if work.exists():
            if writer.storage is not None:
                writer.abort()
            shutil.rmtree(work)
    return RepairReport(
        bag=bag,
        mcap=mcap,
        backup=None if already else backup,
        repaired=not already,
        recovered=recovered,
        start_ns=start_ns,
        end_ns=end_ns,
        discarded_bytes=scan.size - scan.valid_bytes if not scan.complete else 0,
        lost_spans_ns=tuple(scan.lost_spans_ns),
        problems=tuple(scan.problems),
    )
