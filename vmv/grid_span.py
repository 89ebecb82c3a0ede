"""A run's arrays on a span of its sample grid, and the sections a report is computed over.

The report of a run is computed section by section (``comparator.section_m`` of distance each),
so a run of any length needs the arrays of one section and its estimator margins at a time: a
:class:`GridSpan` holds truth, measurement, vehicle state and the live estimate on samples
``start … start + n - 1``; a :class:`SpanBuffer` collects consecutive spans as a simulation or a
recording delivers them and hands out the window of each section; :func:`section_windows` says
which samples a section evaluates and which its estimators see (a margin either side).
"""

from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vmv.estimators import BatchEstimate

__all__ = ['ESTIMATOR_MARGIN_M', 'GridSpan', 'Section', 'SpanBuffer', 'section_windows']

#: Record the recomputed estimators see before (and, between sections, after) the evaluated
#: part: their start-up (filter convergence, FIR and padding edges) is over within it.
ESTIMATOR_MARGIN_M = 150.0

_ARRAYS = (
    'alignment_m',
    'gauge_m',
    'left_m',
    'level_m',
    'lateral_m',
    'yaw_rad',
    'vertical_m',
    'state_lateral_m',
)


@dataclass(frozen=True, slots=True, kw_only=True)
class GridSpan:
    """Samples ``start`` … ``start + size - 1`` of a run, each array (size,).

    Truth (alignment, gauge, left rail, level), measurement (lateral, yaw, vertical), the
    leading wheelset's true lateral state, and the live estimator's estimate (None for a run
    recorded without one; its ``alignment_std_m`` None when the method publishes none);
    ``extra`` (size, 2) the measured extra sensors (columns of sim_core.sensor.EXTRA_SENSORS,
    NaN where not measured; None for a run without any).
    """

    start: int
    alignment_m: NDArray[np.float64]
    gauge_m: NDArray[np.float64]
    left_m: NDArray[np.float64]
    level_m: NDArray[np.float64]
    lateral_m: NDArray[np.float64]
    yaw_rad: NDArray[np.float64]
    vertical_m: NDArray[np.float64]
    state_lateral_m: NDArray[np.float64]
    published: BatchEstimate | None = None
    extra: NDArray[np.float64] | None = None

    @property
    def size(self) -> int:
        return int(self.alignment_m.size)

    @property
    def stop(self) -> int:
        """One past the last sample."""
        return self.start + self.size

    def take(self, first: int, stop: int) -> 'GridSpan':
        """Samples ``first`` … ``stop - 1`` (global indices, within this span)."""
        if not self.start <= first <= stop <= self.stop:
            raise ValueError(f'samples {first}-{stop} are not within {self.start}-{self.stop}')
        cut = slice(first - self.start, stop - self.start)
        published = self.published
        if published is not None:
            published = _map(published, lambda values: values[cut])
        return replace(
            self,
            start=first,
            published=published,
            extra=None if self.extra is None else self.extra[cut],
            **{name: getattr(self, name)[cut] for name in _ARRAYS},
        )


def _map(estimate: BatchEstimate, function: Any) -> BatchEstimate:
    return replace(
        estimate,
        **{
            f.name: function(getattr(estimate, f.name))
            for f in fields(estimate)
            if getattr(estimate, f.name) is not None
        },
    )


def _joined(spans: list[GridSpan]) -> GridSpan:
    if len(spans) == 1:
        return spans[0]
    first = spans[0].published
    published = None
    if first is not None and all(span.published is not None for span in spans):
        parts = [span.published for span in spans]
        published = replace(
            first,
            **{
                f.name: np.concatenate([getattr(part, f.name) for part in parts])
                for f in fields(first)
                if getattr(first, f.name) is not None
            },
        )
    extras = [span.extra for span in spans if span.extra is not None]
    return GridSpan(
        start=spans[0].start,
        published=published,
        extra=np.concatenate(extras) if len(extras) == len(spans) else None,
        **{name: np.concatenate([getattr(s, name) for s in spans]) for name in _ARRAYS},
    )


class SpanBuffer:
    """Consecutive spans of a run, as they are delivered; keeps only what is not yet trimmed."""

    def __init__(self) -> None:
        self._spans: list[GridSpan] = []

    @property
    def stop(self) -> int:
        """One past the last sample delivered (0 before the first)."""
        return self._spans[-1].stop if self._spans else 0

    def append(self, span: GridSpan) -> None:
        if span.start != self.stop and self._spans:
            raise ValueError(f'span starts at {span.start}, expected {self.stop}')
        self._spans.append(span)

    def take(self, first: int, stop: int) -> GridSpan:
        """Samples ``first`` … ``stop - 1`` as one span."""
        keep = [s for s in self._spans if s.stop > first and s.start < stop]
        return _joined(keep).take(first, stop)

    def trim(self, first: int) -> None:
        """Forget every sample before ``first``."""
        self._spans = [
            s if s.start >= first else s.take(first, s.stop) for s in self._spans if s.stop > first
        ]


@dataclass(frozen=True, slots=True)
class Section:
    """Section ``index`` evaluates samples [``first``, ``stop``) (after the run-in and the
    transient); its estimators see [``window_first``, ``window_stop``)."""

    index: int
    first: int
    stop: int
    window_first: int
    window_stop: int


def section_windows(
    samples: int, steady_first: int, spacing_m: float, section_m: float
) -> list[Section]:
    """The sections of a run of ``samples`` samples evaluated from sample ``steady_first``.

    Sections are ``section_m`` long from s = 0, the last one taking the remainder (between a
    half and one and a half sections), so a run shorter than 1.5 sections is one section, as
    a report has always been computed. The estimators of a section see a margin of
    :data:`ESTIMATOR_MARGIN_M` before its evaluated part and after its end (none after the last).
    """
    per = max(1, round(section_m / spacing_m))
    margin = round(ESTIMATOR_MARGIN_M / spacing_m)
    count = max(1, round(samples / per))
    out: list[Section] = []
    for index in range(count):
        first = max(index * per, steady_first)
        stop = samples if index == count - 1 else (index + 1) * per
        if first >= stop:
            continue  # within the transient
        out.append(
            Section(
                index=len(out),
                first=first,
                stop=stop,
                window_first=max(0, first - margin),
                window_stop=min(samples, stop + margin) if stop < samples else samples,
            )
        )
    return out
