"""Sequential reading of MCAP files past damage, and diagnosing bags that cannot be read.

A writer killed mid-run leaves an MCAP file without summary and footer, possibly ending inside a
record. :class:`McapScan` reads such a file record by record, checking each record's length
against the bytes that are there, so it yields every record of every complete chunk and the
complete messages of a partly written uncompressed chunk (bags/repair.py writes them into a new
bag). :func:`check_bag` says, naming the file, what keeps a bag from being read: layout, a file
that is not MCAP or not ROS 2, an MCAP file that was never finished (then ``vmv bag repair``
helps).
"""

import struct
from collections.abc import Iterator
from dataclasses import dataclass
from io import BytesIO
from pathlib import Path
from typing import Any, BinaryIO

import yaml
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Header, Message, Metadata, Schema
from mcap.stream_reader import get_chunk_data_stream
from rosbags.rosbag2.errors import ReaderError

from bags.errors import BagError

__all__ = [
    'READ_ERRORS',
    'McapContent',
    'McapScan',
    'check_bag',
    'find_mcap',
    'mcap_problem',
    'metadata_files',
    'read_error',
    'read_metadata',
]

MAGIC = b'\x89MCAP0\r\n'
_REPAIR_HINT = 'run `vmv bag repair {bag}` to rebuild it from the complete records'
#: What mcap's record parsers raise on bytes that are not what the record layout says.
_PARSE_ERRORS = (McapError, struct.error, UnicodeDecodeError, ValueError, OverflowError)

McapContent = Schema | Channel | Message | Metadata


@dataclass(frozen=True, slots=True)
class _Frame:
    offset: int
    opcode: int
    length: int
    payload: bytes

    @property
    def complete(self) -> bool:
        return len(self.payload) == self.length


def _frames(stream: BinaryIO, start: int, end: int) -> Iterator[_Frame]:
    """Records (opcode, length, payload) from ``start`` to ``end``; the last may be incomplete."""
    offset = start
    stream.seek(start)
    while offset < end:
        head = stream.read(min(9, end - offset))
        if len(head) < 9:
            yield _Frame(offset, head[0], -1, b'')
            return
        opcode, length = struct.unpack('<BQ', head)
        available = end - offset - 9
        payload = stream.read(min(length, available))
        yield _Frame(offset, opcode, length, payload)
        if length > available:
            return
        offset += 9 + length


def _parse(opcode: int, payload: bytes) -> McapContent | Header | Chunk | None:
    stream = ReadDataStream(BytesIO(payload))
    parsed: McapContent | Header | Chunk | None
    if opcode == Opcode.SCHEMA:
        parsed = Schema.read(stream)
    elif opcode == Opcode.CHANNEL:
        parsed = Channel.read(stream)
    elif opcode == Opcode.MESSAGE:
        parsed = Message.read(stream, len(payload))
    elif opcode == Opcode.METADATA:
        parsed = Metadata.read(stream)
    elif opcode == Opcode.HEADER:
        parsed = Header.read(stream)
    elif opcode == Opcode.CHUNK:
        parsed = Chunk.read(stream)
    else:
        return None
    if stream.count != len(payload) and opcode != Opcode.CHUNK:
        raise ValueError(f'record holds {len(payload)} bytes, its fields {stream.count}')
    return parsed


class McapScan:
    """Reads an MCAP file sequentially and keeps going past damage (truncation, bad chunks).

    Iterate :meth:`records` once; afterwards ``complete`` says whether the data section ended
    properly, ``valid_bytes`` where the last complete record ended, ``problems`` what was wrong
    and ``lost_spans_ns`` the log-time spans of chunks that were there but could not be read.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.size = self.path.stat().st_size
        self.profile = ''
        self.complete = False
        self.valid_bytes = 0
        self.problems: list[str] = []
        self.lost_spans_ns: list[tuple[int, int]] = []

    def _chunk(self, frame: _Frame) -> Iterator[McapContent]:
        """Records of a chunk; of a truncated one, those in its complete uncompressed prefix."""
        where = f'chunk at byte {frame.offset}'
        if len(frame.payload) < 16:
            self.problems.append(f'{where} is cut off in its header')
            return
        # Chunk layout: start, end time (u64), uncompressed size (u64), crc (u32),
        # compression (u32 length + bytes), records (u64 length + bytes).
        start_ns, end_ns = struct.unpack_from('<QQ', frame.payload)
        span = (int(start_ns), int(end_ns))
        if frame.complete:
            try:
                chunk = _parse(frame.opcode, frame.payload)
                if not isinstance(chunk, Chunk):
                    raise ValueError('not a chunk')
                stream, size = get_chunk_data_stream(chunk, validate_crc=True)
                data = stream.read(size)
            except (*_PARSE_ERRORS, ImportError) as error:
                self.problems.append(f'{where} cannot be read ({error or type(error).__name__})')
                self.lost_spans_ns.append(span)
                return
        else:
            name_length = (
                struct.unpack_from('<I', frame.payload, 28)[0]
                if (len(frame.payload) >= 32)
                else None
            )
            data_start = 32 + (name_length or 0) + 8
            if name_length != 0 or len(frame.payload) < data_start:
                # compressed (a cut-off compressed stream cannot be read) or cut in its header
                self.problems.append(f'{where} is cut off ({len(frame.payload)} bytes there)')
                self.lost_spans_ns.append(span)
                return
            data = frame.payload[data_start:]
            self.problems.append(
                f'{where} is cut off after {len(frame.payload)} of {frame.length} bytes; '
                'its complete messages are kept'
            )
        last_ns: int | None = None
        inner = BytesIO(data)
        for record in _frames(inner, 0, len(data)):
            try:
                if not record.complete:
                    raise ValueError('record cut off')
                parsed = _parse(record.opcode, record.payload)
            except _PARSE_ERRORS as error:
                if frame.complete:
                    self.problems.append(f'{where}: bad record at byte {record.offset} ({error})')
                self.lost_spans_ns.append((span[0] if last_ns is None else last_ns, span[1]))
                return
            if isinstance(parsed, Message):
                last_ns = parsed.log_time
            if isinstance(parsed, Schema | Channel | Message | Metadata):
                yield parsed
        if not frame.complete:
            self.lost_spans_ns.append((span[0] if last_ns is None else last_ns, span[1]))

    def records(self) -> Iterator[McapContent]:
        """Schemas, channels, messages and metadata of the data section, in file order."""
        with self.path.open('rb') as stream:
            if stream.read(8) != MAGIC:
                raise BagError(
                    f'{self.path} is not an MCAP file (no MCAP magic bytes at the start)'
                )
            for frame in _frames(stream, 8, self.size):
                if not frame.complete:
                    self.problems.append(
                        f'the file ends inside a record at byte {frame.offset} '
                        f'(opcode 0x{frame.opcode:02x}, {len(frame.payload)} of '
                        f'{max(frame.length, 0)} bytes there): the writer did not finish'
                    )
                    if frame.opcode == Opcode.CHUNK:
                        yield from self._chunk(frame)
                    return
                self.valid_bytes = frame.offset + 9 + frame.length
                if frame.opcode in (Opcode.DATA_END, Opcode.FOOTER):
                    self.complete = True
                    return
                if frame.opcode == Opcode.CHUNK:
                    yield from self._chunk(frame)
                    continue
                try:
                    parsed = _parse(frame.opcode, frame.payload)
                except _PARSE_ERRORS as error:
                    self.problems.append(f'bad record at byte {frame.offset} ({error})')
                    continue
                if isinstance(parsed, Header):
                    self.profile = parsed.profile
                elif isinstance(parsed, Schema | Channel | Message | Metadata):
                    yield parsed
        self.problems.append(
            f'the file ends after {self.size} bytes without summary and footer: '
            'the writer did not finish'
        )


def find_mcap(bag: Path) -> Path:
    """The MCAP file of the bag directory ``bag``: from metadata.yaml, else the only ``*.mcap``."""
    bag = Path(bag)
    if not bag.is_dir():
        what = 'does not exist' if not bag.exists() else 'is a file, not a bag directory'
        raise BagError(f'bag {bag} {what}; a bag is a rosbag2 directory')
    named = metadata_files(bag)
    if named:
        return bag / named[0]
    candidates = sorted(p for p in bag.glob('*.mcap') if p.is_file())
    if len(candidates) != 1:
        found = 'no .mcap file' if not candidates else f'{len(candidates)} .mcap files'
        raise BagError(f'bag {bag} has no usable metadata.yaml and {found}; cannot tell its file')
    return candidates[0]


def metadata_files(bag: Path) -> list[str]:
    info = read_metadata(bag)
    files = info.get('relative_file_paths') if info else None
    if isinstance(files, list) and files and all(isinstance(f, str) for f in files):
        return [f for f in files if (bag / f).is_file()]
    return []


def read_metadata(bag: Path) -> dict[str, Any]:
    """rosbag2_bagfile_information of metadata.yaml, or {} if it is missing or unreadable."""
    try:
        loaded = yaml.safe_load((bag / 'metadata.yaml').read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return {}
    info = loaded.get('rosbag2_bagfile_information') if isinstance(loaded, dict) else None
    return info if isinstance(info, dict) else {}


def mcap_problem(mcap: Path) -> tuple[str, bool] | None:
    """What is wrong with the MCAP file at a glance (head and tail) and whether a repair can help.

    None if nothing shows.
    """
    size = mcap.stat().st_size
    if size == 0:
        return 'is empty', False
    with mcap.open('rb') as stream:
        head = stream.read(64)
        stream.seek(max(0, size - 8))
        tail = stream.read(8)
    if not head.startswith(MAGIC):
        return f'is not an MCAP file (starts with {head[:8]!r})', False
    try:
        header = _parse(head[8], head[17 : 17 + struct.unpack_from('<Q', head, 9)[0]])
    except (*_PARSE_ERRORS, IndexError):
        header = None
    if isinstance(header, Header) and header.profile != 'ros2':
        return (
            f'is an MCAP file of profile {header.profile!r}, not a ROS 2 bag (profile ros2)',
            False,
        )
    if tail != MAGIC:
        return (
            'has no summary and footer (the recording was interrupted or the file truncated)',
            True,
        )
    return None


def check_bag(bag: Path) -> None:
    """Raise a :class:`BagError` naming the file and the problem if ``bag`` is not a readable bag.

    Checks layout (directory, metadata.yaml, MCAP file) and the head and tail of the MCAP file;
    a damaged chunk in the middle shows only when reading (see bags/reader.py).
    """
    bag = Path(bag)
    hint = _REPAIR_HINT.format(bag=bag)
    mcap = find_mcap(bag)
    # another storage plugin (sqlite3) has no MCAP to check: rosbags reads it
    found = mcap_problem(mcap) if mcap.suffix == '.mcap' else None
    for other in metadata_files(bag)[1:]:  # the further files of a split recording
        if found is None and other.endswith('.mcap'):
            found = mcap_problem(bag / other)
            mcap = bag / other
    if found is not None and not found[1]:
        raise BagError(f'{mcap} {found[0]}')  # not ours to repair: say only what it is
    if not (bag / 'metadata.yaml').is_file():
        raise BagError(f'bag {bag} has no metadata.yaml; {hint}')
    if not read_metadata(bag):
        raise BagError(f'{bag / "metadata.yaml"} is not rosbag2 metadata; {hint}')
    if not metadata_files(bag):
        raise BagError(f'{bag / "metadata.yaml"} names no file that exists in {bag}; {hint}')
    if found is not None:
        raise BagError(f'{mcap} {found[0]}; {hint}')


#: What rosbags raises, besides ReaderError, on a file that is not what its index says (a
#: corrupt length in an index makes it try to read absurd sizes: MemoryError, at once).
READ_ERRORS = (
    ReaderError,
    OSError,
    struct.error,
    KeyError,
    IndexError,
    ValueError,
    OverflowError,  # a flipped high bit in a record length inside a chunk
    MemoryError,
    TypeError,  # rosbags' MCAP reader takes ord() of a record cut short by the damage
)


def read_error(bag: Path, error: Exception) -> BagError:
    """The error for a bag rosbags failed on: the specific problem if it shows, else rosbags'."""
    if isinstance(error, BagError):
        return error
    if bag.is_dir() and (bag / 'metadata.yaml').exists():
        check_bag(
            bag
        )  # raises the specific problem (layout, not MCAP, not closed) if there is one
    return BagError(
        f'cannot read bag {bag}: {error or type(error).__name__}; if the file is damaged, '
        f'`vmv bag repair {bag}` keeps its readable part'
    )
