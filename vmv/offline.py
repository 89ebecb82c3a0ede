"""The pipeline in-process, without DDS: simulate, estimate, record and report one run.

It calls the same core functions in the same order as the three nodes do, and writes the same
run folder, so every tool reads both kinds of run. The run goes chunk by chunk
(:data:`CHUNK_M` each): the simulator's arrays of a chunk go to the live estimator, into the bag
(only there are messages built, a chunk's at once) and, as a :class:`~vmv.grid_span.GridSpan`,
to the report, which is computed section by section; so a run of any length needs the memory of
a section and a few chunks. Without a bag (``bag=False``, what a study's tasks use: their bags
would be deleted unread) the same arrays go to the report, which is therefore the same, minus
the disk. Without the live estimator as well (``live=False``) the report computes every method,
the live one included, from the recorded measurement, as it does for the others.
"""

import math
from collections.abc import Callable, Generator, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bags import (
    COUNTED_TOPICS,
    DIAGNOSTICS,
    ESTIMATE,
    MEASUREMENT,
    ODOMETRY,
    STATE,
    TRUTH,
    BagRecorder,
    LossCounter,
    LossReport,
    diagnostics_cdr,
    joints_cdr,
)
from inverse import EstimatorError
from sim_core import RunParams, RunRecord
from vmv.estimators import BatchEstimate, StreamingEstimator, streaming_estimator
from vmv.grid_span import GridSpan
from vmv.messages import (
    STEP_TOPICS,
    estimate_record,
    estimator_status,
    health_statuses,
    run_status,
    step_messages,
)
from vmv.report import write_span_report
from vmv.run_folder import bag_path, prepare_run_folder
from vmv.scenario import Scenario, scenario_to_yaml

__all__ = ['CHUNK_M', 'chunk_samples', 'diagnostics_every', 'run_offline']


def diagnostics_every(scenario: Scenario) -> int:
    """Samples between two diagnostics messages: one per simulated second."""
    return max(1, round(1e9 / scenario.run.period_ns))


#: Distance simulated, published and recorded at a time [m]: a quarter of the default report
#: section, so the chunks in flight weigh less than the section being scored.
CHUNK_M = 2500.0


def chunk_samples(scenario: Scenario) -> int:
    """Samples simulated at a time: about :data:`CHUNK_M`, a whole number of diagnostics
    periods (each diagnostics message covers the samples of one chunk)."""
    every = diagnostics_every(scenario)
    spacing = scenario.run.speed_m_s * scenario.run.period_ns * 1e-9
    return every * max(1, math.ceil(CHUNK_M / spacing / every))


@dataclass(frozen=True, slots=True)
class _Progress:
    """What :func:`vmv.messages.run_status` reads of a record, for the whole chunked run."""

    params: RunParams
    samples: int
    stopped: str


class _Estimates:
    """The live estimator's output of one chunk, on its samples (NaN until estimated)."""

    def __init__(self, first: int, count: int) -> None:
        self.first = first
        self.alignment = np.full(count, math.nan)
        self.level = np.full(count, math.nan)
        self.std = np.full(count, math.nan)
        self.has_std = False

    def batch(self) -> BatchEstimate:
        return BatchEstimate(
            alignment_m=_filled(self.alignment),
            level_m=_filled(self.level),
            alignment_std_m=_filled(self.std) if self.has_std else None,
        )


def _filled(values: NDArray[np.float64]) -> NDArray[np.float64]:
    """Samples without an estimate interpolated linearly, as a report reads a bag."""
    finite = np.isfinite(values)
    if finite.all() or not finite.any():
        return values
    index = np.arange(values.size)
    return np.asarray(np.interp(index, index[finite], values[finite]), dtype=np.float64)


class _ChunkedRun:
    """One offline run fed chunk by chunk: live estimator, bag, loss counts, report spans."""

    def __init__(
        self, scenario: Scenario, samples: int, stopped: str, folder: Path | None, live: bool
    ) -> None:
        self.scenario, self.samples = scenario, samples
        self.progress = _Progress(scenario.run, samples, stopped)
        self.estimator: StreamingEstimator | None = streaming_estimator(scenario) if live else None
        self.published = 0
        self.stopped = ''  # why the live estimate ended early (a divergence), with the distance
        self.pending: list[tuple[RunRecord, _Estimates]] = []
        run = scenario.run
        self.counters = {
            t.name: LossCounter(first_ns=0, period_ns=run.period_ns, expected=samples)
            for t in COUNTED_TOPICS
            if live or t != ESTIMATE
        }
        self.recorder: BagRecorder | None = None
        if folder is not None:
            self.recorder = BagRecorder(
                bag_path(folder),
                mcap_stem=scenario.name,
                custom_data={'vmv/scenario': scenario_to_yaml(scenario)},
            )
            self.recorder.open()

    def spans(self, records: Iterator[RunRecord]) -> Generator[GridSpan]:
        """The report's spans of the records; a span is handed out once its estimates are in."""
        try:
            for record in records:
                estimates = _Estimates(
                    int(record.stamps_ns[0]) // self.scenario.run.period_ns, record.samples
                )
                self.pending.append((record, estimates))
                self._feed(record)
                for name in (MEASUREMENT.name, ODOMETRY.name, STATE.name, TRUTH.name):
                    self.counters[name].add_many(record.stamps_ns)
                while len(self.pending) > 1:
                    yield self._span(*self.pending.pop(0))
            if self.estimator is not None:
                if not self.stopped:
                    self._publish(self.estimator.flush())
                if self.recorder is not None and self.pending:
                    self.recorder.write(
                        DIAGNOSTICS.name,
                        diagnostics_cdr(
                            int(self.pending[-1][0].stamps_ns[-1]),
                            [
                                estimator_status(
                                    self.scenario.estimator.method,
                                    self.estimator.delay_m,
                                    self.published,
                                    stopped=self.stopped,
                                )
                            ],
                        ),
                    )
            while self.pending:
                yield self._span(*self.pending.pop(0))
        finally:
            if self.recorder is not None:
                self.recorder.close()
                self.recorder = None

    def _feed(self, record: RunRecord) -> None:
        """Publish one chunk: to the estimator and, with a bag, every message of every step."""
        recorder, estimator = self.recorder, self.estimator
        every, n = diagnostics_every(self.scenario), self.samples
        first = int(record.stamps_ns[0]) // self.scenario.run.period_ns
        messages = step_messages(record) if recorder is not None else ()
        lateral, yaw = record.measured[:, 0], record.measured[:, 1]
        vertical, s_m = record.vertical_measured[:, 0], record.odometry_s_m
        for i in range(record.samples):
            k, stamp = first + i, int(record.stamps_ns[i])
            if recorder is not None:
                for topic, data in zip(STEP_TOPICS, messages, strict=True):
                    recorder.write(topic, data[i])
                if (k + 1) % every == 0 or k == n - 1:
                    statuses = [
                        *health_statuses(record, max(0, i + 1 - every), i + 1),
                        run_status(self.progress, k + 1),
                    ]
                    recorder.write(DIAGNOSTICS.name, diagnostics_cdr(stamp, statuses))
            if estimator is not None and not self.stopped:
                try:
                    estimates = estimator.push(
                        stamp, float(s_m[i]), float(lateral[i]), float(yaw[i]), float(vertical[i])
                    )
                except EstimatorError as error:  # a divergence: the live estimate ends here
                    self.stopped = str(error)
                    continue
                self._publish(estimates)

    def _publish(self, estimates: list[Any]) -> None:
        if not estimates:
            return
        period = self.scenario.run.period_ns
        self.published += len(estimates)
        for estimate in estimates:
            self.counters[ESTIMATE.name].add(estimate.stamp_ns)
            if self.recorder is not None:
                self.recorder.write(ESTIMATE.name, joints_cdr(estimate_record(estimate)))
            k = estimate.stamp_ns // period
            for _, target in reversed(self.pending):
                if target.first <= k < target.first + target.alignment.size:
                    i = k - target.first
                    target.alignment[i] = estimate.alignment_m
                    target.level[i] = estimate.level_m
                    std = getattr(estimate, 'alignment_std_m', None)
                    if std is not None:
                        target.std[i], target.has_std = std, True
                    break

    def _span(self, record: RunRecord, estimates: _Estimates) -> GridSpan:
        rails = record.rails
        return GridSpan(
            start=estimates.first,
            alignment_m=rails.alignment_m,
            gauge_m=rails.gauge_m,
            left_m=rails.left_m,
            level_m=rails.level_m,
            lateral_m=record.measured[:, 0],
            yaw_rad=record.measured[:, 1],
            vertical_m=record.vertical_measured[:, 0],
            state_lateral_m=record.states[:, 0],
            # a live estimate that ended early is not scored: the report recomputes the method
            published=estimates.batch()
            if self.estimator is not None and not self.stopped
            else None,
            extra=record.extra_measured,
        )

    def losses(self, spans: Iterator[GridSpan]) -> Callable[[], dict[str, LossReport]]:
        """The loss counts, once the run is through (what is left of ``spans`` is run)."""

        def counts() -> dict[str, LossReport]:
            for _ in spans:
                pass
            return {topic: counter.report() for topic, counter in self.counters.items()}

        return counts


def run_offline(
    scenario: Scenario,
    output_dir: Path,
    plots: bool = True,
    bag: bool = True,
    live: bool = True,
) -> tuple[Path, dict[str, Any]]:
    """Run the scenario in-process; return the run folder and its report (figures optional).

    With ``bag=False`` the folder holds scenario.yaml and the report only; ``live=False`` (only
    without a bag) skips the live estimator.
    """
    folder = prepare_run_folder(output_dir, scenario)
    samples, stopped, records = scenario.simulate_chunks(chunk_samples(scenario))
    run = _ChunkedRun(scenario, samples, stopped, folder if bag else None, live or bag)
    spans = run.spans(records)
    try:
        report = write_span_report(
            folder, scenario, spans, samples, stopped, run.losses(spans), plots=plots
        )
    except Exception:
        for _ in spans:  # the bag holds the whole run, scored or not
            pass
        raise
    finally:
        spans.close()  # closes the bag whatever happened
    return folder, report
