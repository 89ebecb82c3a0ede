"""Loss accounting on a known sample grid: missing, duplicated and out-of-order stamps."""

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from bags.errors import BagError

__all__ = ['LossCounter', 'LossReport', 'stamp_from_cdr']


def stamp_from_cdr(data: bytes | memoryview) -> int:
    """Stamp [ns] of a CDR message whose first field is a builtin_interfaces/Time.

    That holds for every message with a std_msgs/Header and for rosgraph_msgs/Clock: after the
    4-byte encapsulation header come int32 sec and uint32 nanosec (little-endian for CDR_LE).
    """
    if len(data) < 12:
        raise BagError(f'CDR message of {len(data)} bytes is too short to hold a stamp')
    order: Literal['little', 'big'] = 'little' if data[1] == 1 else 'big'
    sec = int.from_bytes(data[4:8], order, signed=True)
    nanosec = int.from_bytes(data[8:12], order, signed=False)
    return sec * 1_000_000_000 + nanosec


@dataclass(frozen=True, slots=True, kw_only=True)
class LossReport:
    """Counts for one topic against the expected grid."""

    expected: int
    received: int
    dropped: int
    duplicated: int
    out_of_order: int
    off_grid: int

    def as_dict(self) -> dict[str, int]:
        """The counts by name, as report.json and `vmv bag info --json` give them."""
        return {
            'expected': self.expected,
            'received': self.received,
            'dropped': self.dropped,
            'duplicated': self.duplicated,
            'out_of_order': self.out_of_order,
            'off_grid': self.off_grid,
        }

    @property
    def clean(self) -> bool:
        """True if every expected sample arrived once, in order, on the grid."""
        return self.dropped == self.duplicated == self.out_of_order == self.off_grid == 0


class LossCounter:
    """Counts stamps of one topic in arrival order against the grid t_k = t0 + k T, k < n."""

    __slots__ = (
        '_expected',
        '_first_ns',
        '_last_ns',
        '_off_grid',
        '_out_of_order',
        '_period_ns',
        '_received',
        '_seen',
        '_seen_count',
    )

    def __init__(self, *, first_ns: int, period_ns: int, expected: int) -> None:
        if period_ns <= 0 or expected <= 0:
            raise BagError(f'period_ns and expected must be > 0, got {period_ns} and {expected}')
        self._first_ns, self._period_ns, self._expected = first_ns, period_ns, expected
        # one flag per grid sample seen so far (a byte a sample, not a Python int per stamp),
        # grown as stamps arrive: a damaged stamp may claim a grid of any length
        self._seen = np.zeros(min(expected, 1024), dtype=bool)
        self._seen_count = 0
        self._received = 0
        self._out_of_order = 0
        self._off_grid = 0
        self._last_ns: int | None = None

    @property
    def complete(self) -> bool:
        """True once every expected sample has arrived."""
        return self._seen_count >= self._expected

    def end_at(self, samples: int) -> None:
        """The run ends after ``samples`` samples (its vehicle stopped): expect no more."""
        if not 0 < samples <= self._expected:
            raise BagError(f'samples must be in [1, {self._expected}], got {samples}')
        self._expected = samples
        self._seen = self._seen[:samples].copy()
        self._seen_count = int(np.count_nonzero(self._seen))

    def add(self, stamp_ns: int) -> None:
        """Account for one arrived message with stamp ``stamp_ns``."""
        self._received += 1
        if self._last_ns is not None and stamp_ns < self._last_ns:
            self._out_of_order += 1
        self._last_ns = stamp_ns if self._last_ns is None else max(self._last_ns, stamp_ns)
        k, remainder = divmod(stamp_ns - self._first_ns, self._period_ns)
        if remainder or not 0 <= k < self._expected:
            self._off_grid += 1
            return
        self._reserve(k + 1)
        if not self._seen[k]:
            self._seen[k] = True
            self._seen_count += 1

    def _reserve(self, size: int) -> None:
        """Flags for the first ``size`` samples (doubling, at most the expected samples)."""
        if size > self._seen.size:
            grown = np.zeros(min(self._expected, max(size, 2 * self._seen.size)), dtype=bool)
            grown[: self._seen.size] = self._seen
            self._seen = grown

    def add_many(self, stamps_ns: ArrayLike) -> None:
        """Account for messages with stamps ``stamps_ns`` (n,) arrived in that order; the same
        counts as :meth:`add` of each in turn."""
        stamps = np.asarray(stamps_ns, dtype=np.int64).reshape(-1)
        if stamps.size == 0:
            return
        self._received += stamps.size
        latest = np.maximum.accumulate(stamps)  # the latest stamp up to each message
        if self._last_ns is not None:
            latest = np.maximum(latest, self._last_ns)
        first = stamps[0] if self._last_ns is None else self._last_ns
        self._out_of_order += int(
            np.count_nonzero(stamps < np.concatenate([[first], latest[:-1]]))
        )
        self._last_ns = int(latest[-1])
        k, remainder = np.divmod(stamps - self._first_ns, self._period_ns)
        on_grid = (remainder == 0) & (k >= 0) & (k < self._expected)
        self._off_grid += int(stamps.size - np.count_nonzero(on_grid))
        fresh = np.unique(k[on_grid])
        if fresh.size:
            self._reserve(int(fresh[-1]) + 1)
        fresh = fresh[~self._seen[fresh]]
        self._seen[fresh] = True
        self._seen_count += int(fresh.size)

    def report(self) -> LossReport:
        """Counts so far; samples not yet arrived count as dropped."""
        on_grid = self._received - self._off_grid
        return LossReport(
            expected=self._expected,
            received=self._received,
            dropped=self._expected - self._seen_count,
            duplicated=on_grid - self._seen_count,
            out_of_order=self._out_of_order,
            off_grid=self._off_grid,
        )
