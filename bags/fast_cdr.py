"""Hand-written CDR for the three messages of every simulation step, and parsers for two of them.

JointState, Odometry and Clock are serialised with ``struct`` instead of through message objects:
about ten times faster than the type store (bags/cdr.py keeps the type-store versions as the
reference, and the tests require byte-identical output). Layout: XCDR1 little endian, a 4-byte
encapsulation header (00 01 00 00), then the fields with natural alignment counted from the end of
that header; strings are uint32 length (with the terminating NUL) + bytes + NUL; sequences are a
uint32 count + elements (OMG DDS-XTypes 1.3, §7.4.3.5 "XCDR version 1").
"""

import struct
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from bags.errors import BagError
from bags.records import Joints, Odometry

__all__ = [
    'clock_cdr',
    'clock_cdr_many',
    'joints_cdr',
    'joints_cdr_many',
    'odometry_cdr',
    'odometry_cdr_many',
    'parse_joints',
    'parse_odometry',
]

_ENCAPSULATION = b'\x00\x01\x00\x00'
_ZERO_COVARIANCE = b'\x00' * (36 * 8)


class _Writer:
    """Appends CDR fields to a buffer, aligning relative to the end of the encapsulation."""

    __slots__ = ('parts', 'size')

    def __init__(self) -> None:
        self.parts: list[bytes] = [_ENCAPSULATION]
        self.size = 0  # bytes after the encapsulation header

    def _align(self, n: int) -> None:
        pad = -self.size % n
        if pad:
            self.parts.append(b'\x00' * pad)
            self.size += pad

    def raw(self, data: bytes, alignment: int) -> None:
        self._align(alignment)
        self.parts.append(data)
        self.size += len(data)

    def string(self, text: str) -> None:
        encoded = text.encode() + b'\x00'
        self.raw(struct.pack('<I', len(encoded)) + encoded, 4)

    def stamp(self, stamp_ns: int) -> None:
        sec, nanosec = divmod(stamp_ns, 1_000_000_000)
        self.raw(struct.pack('<iI', sec, nanosec), 4)

    def doubles(self, values: Sequence[float]) -> None:
        self.raw(struct.pack('<I', len(values)), 4)
        if values:
            self.raw(struct.pack(f'<{len(values)}d', *values), 8)

    def result(self) -> bytes:
        return b''.join(self.parts)


def joints_cdr(record: Joints) -> bytes:
    """sensor_msgs/JointState (effort empty)."""
    w = _Writer()
    w.stamp(record.stamp_ns)
    w.string(record.frame_id)
    w.raw(struct.pack('<I', len(record.names)), 4)
    for name in record.names:
        w.string(name)
    w.doubles(record.positions)
    w.doubles(record.velocities)
    w.doubles(())
    return w.result()


def odometry_cdr(record: Odometry) -> bytes:
    """nav_msgs/Odometry: x = s, identity orientation, linear.x = speed, zero covariances."""
    w = _Writer()
    w.stamp(record.stamp_ns)
    w.string(record.frame_id)
    w.string(record.child_frame_id)
    w.raw(struct.pack('<7d', record.s_m, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0), 8)
    w.raw(_ZERO_COVARIANCE, 8)
    w.raw(struct.pack('<6d', record.speed_m_s, 0.0, 0.0, 0.0, 0.0, 0.0), 8)
    w.raw(_ZERO_COVARIANCE, 8)
    return w.result()


def clock_cdr(stamp_ns: int) -> bytes:
    """rosgraph_msgs/Clock."""
    w = _Writer()
    w.stamp(stamp_ns)
    return w.result()


def _filled(
    template: bytes,
    stamps_ns: NDArray[np.int64],
    blocks: list[tuple[int, NDArray[np.float64]]],
) -> list[bytes]:
    """Copies of ``template`` (whose stamp is at bytes 4-11) with each row's stamp and, at each
    byte offset of ``blocks``, that row's doubles (n, k): the messages of a batch at once."""
    stamps = np.asarray(stamps_ns, dtype=np.int64)
    rows = np.tile(np.frombuffer(template, dtype=np.uint8), (stamps.size, 1))
    sec, nanosec = np.divmod(stamps, 1_000_000_000)
    rows[:, 4:8] = sec.astype('<i4').view(np.uint8).reshape(-1, 4)
    rows[:, 8:12] = nanosec.astype('<u4').view(np.uint8).reshape(-1, 4)
    for offset, values in blocks:
        block = np.ascontiguousarray(values, dtype='<f8').reshape(stamps.size, -1)
        rows[:, offset : offset + 8 * block.shape[1]] = block.view(np.uint8)
    return [row.tobytes() for row in rows]


def _offset_of(template: bytes, marker: float) -> int:
    """Byte offset of the double ``marker`` in ``template`` (a value no other field holds)."""
    offset = template.find(struct.pack('<d', marker))
    if offset < 0:
        raise BagError('marker not found in the CDR template')
    return offset


_MARKERS = (-1.2345678901234567e300, -2.3456789012345678e300)


def joints_cdr_many(
    stamps_ns: NDArray[np.int64],
    names: tuple[str, ...],
    positions: NDArray[np.float64],
    velocities: NDArray[np.float64] | None = None,
    frame_id: str = 'track',
) -> list[bytes]:
    """:func:`joints_cdr` of n messages with the same names, byte for byte: positions and
    velocities (n, len(names)) (velocities None: empty)."""
    width = len(names)
    template = joints_cdr(
        Joints(
            stamp_ns=0,
            names=names,
            positions=(_MARKERS[0],) * width,
            velocities=(_MARKERS[1],) * width if velocities is not None else (),
            frame_id=frame_id,
        )
    )
    blocks = [(_offset_of(template, _MARKERS[0]), positions)]
    if velocities is not None:
        blocks.append((_offset_of(template, _MARKERS[1]), velocities))
    return _filled(template, stamps_ns, blocks)


def odometry_cdr_many(
    stamps_ns: NDArray[np.int64], s_m: NDArray[np.float64], speed_m_s: NDArray[np.float64]
) -> list[bytes]:
    """:func:`odometry_cdr` of n messages, byte for byte."""
    template = odometry_cdr(Odometry(stamp_ns=0, s_m=_MARKERS[0], speed_m_s=_MARKERS[1]))
    return _filled(
        template,
        stamps_ns,
        [
            (_offset_of(template, _MARKERS[0]), s_m[:, None]),
            (_offset_of(template, _MARKERS[1]), speed_m_s[:, None]),
        ],
    )


def clock_cdr_many(stamps_ns: NDArray[np.int64]) -> list[bytes]:
    """:func:`clock_cdr` of n stamps."""
    return _filled(clock_cdr(0), stamps_ns, [])


class _Reader:
    __slots__ = ('data', 'offset')

    def __init__(self, data: bytes | memoryview) -> None:
        if len(data) < 12 or bytes(data[:2]) != b'\x00\x01':
            raise BagError('not a little-endian CDR message (XCDR1)')
        self.data = bytes(data)
        self.offset = 4

    def _align(self, n: int) -> None:
        self.offset += -(self.offset - 4) % n

    def unpack(self, fmt: str, alignment: int) -> tuple[float | int, ...]:
        self._align(alignment)
        values = struct.unpack_from(fmt, self.data, self.offset)
        self.offset += struct.calcsize(fmt)
        return values

    def string(self) -> str:
        (length,) = self.unpack('<I', 4)
        start = self.offset
        self.offset += int(length)
        return self.data[start : self.offset - 1].decode()

    def stamp(self) -> int:
        sec, nanosec = self.unpack('<iI', 4)
        return int(sec) * 1_000_000_000 + int(nanosec)

    def doubles(self) -> tuple[float, ...]:
        (count,) = self.unpack('<I', 4)
        return tuple(float(v) for v in self.unpack(f'<{count}d', 8)) if count else ()


def parse_joints(data: bytes | memoryview) -> Joints:
    """The record of a sensor_msgs/JointState in CDR."""
    try:
        r = _Reader(data)
        stamp = r.stamp()
        frame_id = r.string()
        (count,) = r.unpack('<I', 4)
        names = tuple(r.string() for _ in range(int(count)))
        positions, velocities = r.doubles(), r.doubles()
    except (struct.error, UnicodeDecodeError) as error:
        raise BagError(f'truncated or corrupt JointState: {error}') from error
    return Joints(
        stamp_ns=stamp, names=names, positions=positions, velocities=velocities, frame_id=frame_id
    )


def parse_odometry(data: bytes | memoryview) -> Odometry:
    """Stamp, s (pose x) and speed (twist linear x) of a nav_msgs/Odometry in CDR."""
    try:
        r = _Reader(data)
        stamp = r.stamp()
        frame_id = r.string()
        child = r.string()
        (s_m,) = r.unpack('<d', 8)
        r.unpack('<6d', 8)
        r.unpack('<36d', 8)
        (speed,) = r.unpack('<d', 8)
    except (struct.error, UnicodeDecodeError) as error:
        raise BagError(f'truncated or corrupt Odometry: {error}') from error
    return Odometry(
        stamp_ns=stamp,
        s_m=float(s_m),
        speed_m_s=float(speed),
        frame_id=frame_id,
        child_frame_id=child,
    )
