"""report.json and report.md of a run, computed from its bag (live and offline alike)."""

import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bags import (
    COUNTED_TOPICS,
    ESTIMATE,
    MEASUREMENT,
    STATE,
    TRUTH,
    LossCounter,
    LossReport,
    RunBag,
    Status,
)
from inverse.metrics import VerdictRule
from inverse.trust import TrustRule
from vmv.errors import PipelineError, VehicleStoppedError
from vmv.estimators import BatchEstimate, estimator_context, model_description
from vmv.grid_span import GridSpan, SpanBuffer, section_windows
from vmv.messages import EXTRA_JOINTS, estimator_stopped, stop_status
from vmv.pooling import pooled_estimators
from vmv.report_markdown import report_markdown, who_stopped
from vmv.scenario import Scenario
from vmv.scoring import SectionScore, score_section

__all__ = [
    'build_report',
    'count_losses',
    'extra_of_bag',
    'grid_values',
    'loss_summary',
    'report_of_spans',
    'run_samples',
    'span_of_bag',
    'stop_of',
    'vehicle_speeds',
    'write_report',
    'write_span_report',
]


def _stop(bag: RunBag) -> Status | None:
    """The simulator's final run status if the vehicle stopped before the end of the run."""
    for _, statuses in reversed(bag.diagnostics):
        status = stop_status(statuses)
        if status is not None:
            return status
    return None


def run_samples(bag: RunBag, scenario: Scenario) -> int:
    """Samples the run has: the scenario's, or those before the event that stopped the vehicle."""
    status = _stop(bag)
    return scenario.run.samples if status is None else int(status.values['samples'])


def stop_of(bag: RunBag) -> str:
    """Why and where the vehicle stopped early, from the simulator's run status ('' if not)."""
    status = _stop(bag)
    return '' if status is None else status.message.removeprefix('stopped: ')


def count_losses(bag: RunBag, scenario: Scenario) -> dict[str, LossReport]:
    """Loss accounting of every grid topic from stamps in arrival (or log) order."""
    run = scenario.run
    samples = run_samples(bag, scenario)
    reports = {}
    for topic in COUNTED_TOPICS:
        counter = LossCounter(first_ns=0, period_ns=run.period_ns, expected=samples)
        counter.add_many(bag.stamps_ns.get(topic.name, []))
        reports[topic.name] = counter.report()
    return reports


def loss_summary(losses: dict[str, LossReport]) -> dict[str, Any]:
    """The loss keys of report.json: totals over the grid topics and the counts per topic."""
    grid = [r for topic, r in losses.items() if topic in {t.name for t in COUNTED_TOPICS}]
    return {
        'dropped': sum(r.dropped for r in grid),
        'duplicated': sum(r.duplicated for r in grid),
        'out_of_order': sum(r.out_of_order for r in grid),
        'topics': {topic: r.as_dict() for topic, r in losses.items()},
    }


def grid_values(
    bag: RunBag, topic: str, name: str, grid_ns: NDArray[np.int64]
) -> NDArray[np.float64]:
    """Joint ``name`` of ``topic`` on the full grid, linearly interpolated over lost samples."""
    series = bag.joints.get(topic)
    if series is None or series.stamps_ns.size < 2:
        raise PipelineError(f'bag has no usable {topic} (needed for the report)')
    stamps, order = np.unique(series.stamps_ns, return_index=True)
    values = series.position(name)[order]
    finite = np.isfinite(values)
    if not finite.any():
        return np.full(grid_ns.size, np.nan)
    return np.asarray(np.interp(grid_ns, stamps[finite], values[finite]), dtype=np.float64)


def vehicle_speeds(scenario: Scenario) -> dict[str, float]:
    """Kinematic wavelength of the (equivalent) wheelset and the vehicle's critical speed."""
    wheelset = estimator_context(scenario).vehicle.equivalent_wheelset
    return {
        'kinematic_wavelength_m': wheelset.kinematic_wavelength_m,
        'critical_speed_m_s': scenario.build_vehicle().critical_speeds().linear_m_s,
    }


def _published(bag: RunBag, grid_ns: NDArray[np.int64]) -> BatchEstimate | None:
    """The live estimator's track/estimate on the grid; None for a run recorded without one or
    whose live estimate ended early (a divergence: the method is recomputed)."""
    if ESTIMATE.name not in bag.stamps_ns or estimator_stopped(bag.diagnostics):
        return None
    names = bag.joints[ESTIMATE.name].names if ESTIMATE.name in bag.joints else ()
    return BatchEstimate(
        alignment_m=grid_values(bag, ESTIMATE.name, 'alignment', grid_ns),
        level_m=grid_values(bag, ESTIMATE.name, 'level', grid_ns),
        alignment_std_m=grid_values(bag, ESTIMATE.name, 'alignment_std', grid_ns)
        if 'alignment_std' in names
        else None,
    )


def extra_of_bag(bag: RunBag, grid_ns: NDArray[np.int64]) -> NDArray[np.float64] | None:
    """The measured extra sensors (n, 2) on the grid, NaN where not recorded; None if none is."""
    series = bag.joints.get(MEASUREMENT.name)
    names = () if series is None else series.names
    if not any(name in names for name in EXTRA_JOINTS.values()):
        return None
    return np.column_stack(
        [
            grid_values(bag, MEASUREMENT.name, name, grid_ns)
            if name in names
            else np.full(grid_ns.size, np.nan)
            for name in EXTRA_JOINTS.values()
        ]
    )


def span_of_bag(bag: RunBag, grid_ns: NDArray[np.int64]) -> GridSpan:
    """The bag's truth, measurement, state, extra sensors and live estimate on the grid (lost
    samples interpolated)."""
    return GridSpan(
        start=0,
        alignment_m=grid_values(bag, TRUTH.name, 'alignment', grid_ns),
        gauge_m=grid_values(bag, TRUTH.name, 'gauge', grid_ns),
        left_m=grid_values(bag, TRUTH.name, 'left', grid_ns),
        level_m=grid_values(bag, TRUTH.name, 'level', grid_ns),
        lateral_m=grid_values(bag, MEASUREMENT.name, 'wheelset_1/lateral', grid_ns),
        yaw_rad=grid_values(bag, MEASUREMENT.name, 'wheelset_1/yaw', grid_ns),
        vertical_m=grid_values(bag, MEASUREMENT.name, 'wheelset_1/vertical', grid_ns),
        state_lateral_m=grid_values(bag, STATE.name, 'wheelset_1/lateral', grid_ns),
        published=_published(bag, grid_ns),
        extra=extra_of_bag(bag, grid_ns),
    )


def build_report(bag: RunBag, scenario: Scenario, losses: dict[str, LossReport]) -> dict[str, Any]:
    """Metrics and verdicts of a run (the report.json keys of DESIGN.md and more)."""
    samples = run_samples(bag, scenario)
    grid = np.arange(samples, dtype=np.int64) * scenario.run.period_ns
    report, _ = report_of_spans(
        scenario, iter([span_of_bag(bag, grid)]), samples, stop_of(bag), lambda: losses
    )
    return report


def report_of_spans(
    scenario: Scenario,
    spans: Iterator[GridSpan],
    samples: int,
    stopped: str,
    losses: Callable[[], dict[str, LossReport]],
) -> tuple[dict[str, Any], GridSpan]:
    """The report of a run of ``samples`` samples delivered as consecutive spans (consumed
    section by section, so only a section and its margins are held at a time), and the window
    of its last section (for the figures). ``stopped``: why the vehicle stopped early ('');
    ``losses`` gives the loss counts once every span is scored."""
    run = scenario.run
    spacing = run.speed_m_s * run.period_ns * 1e-9
    start_m = max(scenario.track_input().run_in_m, run.speed_m_s * scenario.comparator.transient_s)
    s_m = run.speed_m_s * (np.arange(samples, dtype=np.int64) * run.period_ns) * 1e-9
    steady_first = int(np.searchsorted(s_m, start_m))
    del s_m
    steady = samples - steady_first
    if steady < 256:
        raise (VehicleStoppedError if stopped else PipelineError)(
            (
                f'the vehicle stopped before the evaluation could start ({stopped}): '
                if stopped
                else ''
            )
            + f'the run has {steady} samples after the run-in and the transient (from '
            f'{start_m:g} m); need 256 for band metrics'
        )
    sections = section_windows(samples, steady_first, spacing, scenario.comparator.section_m)
    buffer = SpanBuffer()
    scores: list[SectionScore] = []
    window: GridSpan | None = None
    for index, section in enumerate(sections):
        while buffer.stop < section.window_stop:
            buffer.append(next(spans))
        window = buffer.take(section.window_first, section.window_stop)
        scores.append(score_section(scenario, window, section))
        if index + 1 < len(sections):
            buffer.trim(sections[index + 1].window_first)
    assert window is not None
    report = {
        'scenario': scenario.name,
        'speed_m_s': run.speed_m_s,
        'distance_m': float(run.speed_m_s * ((samples - 1) * run.period_ns) * 1e-9),
        'spacing_m': spacing,
        'samples': samples,
        'planned_samples': run.samples,
        'stopped': stopped,
        **loss_summary(losses()),
        'evaluated_from_m': float(run.speed_m_s * (steady_first * run.period_ns) * 1e-9),
        'vehicle_model': scenario.vehicle_model,
        'estimator_model': model_description(scenario),
        **vehicle_speeds(scenario),
        'response': scores[-1].response,
        'estimators': scores[0].estimators
        if len(scores) == 1
        else pooled_estimators(scores, scenario),
        'verdict_rule': VerdictRule().describe(),
        'trust_rule': TrustRule().describe(),
    }
    if len(scores) > 1:
        report['section_m'] = scenario.comparator.section_m
        report['sections'] = [_section_summary(score) for score in scores]
    return report, window


def _section_summary(score: SectionScore) -> dict[str, Any]:
    """A section's own figures in report.json: its span, response and band metrics."""
    return {
        'start_m': score.start_m,
        'end_m': score.end_m,
        'response': score.response,
        'estimators': {
            method: {
                channel: {
                    key: value
                    for key, value in entry[channel].items()
                    if key in ('bands', 'forcing', 'within_2_sigma')
                }
                for channel in ('alignment', 'level')
            }
            | ({'unavailable': entry['unavailable']} if 'unavailable' in entry else {})
            for method, entry in score.estimators.items()
        },
    }


def write_report(
    folder: Path,
    bag: RunBag,
    scenario: Scenario,
    losses: dict[str, LossReport],
    extra: dict[str, Any] | None = None,
    plots: bool = True,
) -> dict[str, Any]:
    """Write report.json, the plots and report.md of a recorded run into its folder; return
    the report (:func:`write_span_report` of the bag's arrays)."""
    samples = run_samples(bag, scenario)
    grid = np.arange(samples, dtype=np.int64) * scenario.run.period_ns
    return write_span_report(
        folder,
        scenario,
        iter([span_of_bag(bag, grid)]),
        samples,
        stop_of(bag),
        lambda: losses,
        extra,
        plots,
    )


def write_span_report(
    folder: Path,
    scenario: Scenario,
    spans: Iterator[GridSpan],
    samples: int,
    stopped: str,
    losses: Callable[[], dict[str, LossReport]],
    extra: dict[str, Any] | None = None,
    plots: bool = True,
) -> dict[str, Any]:
    """Write report.json, the plots and report.md into the run folder; return the report.

    The run's ``samples`` samples come as consecutive ``spans`` (:func:`report_of_spans`);
    ``extra`` adds keys measured by the caller (the live comparator's throughput); ``plots``
    False skips the figures (parameter studies). A run whose vehicle stopped before it could be
    scored still gets a report.json and report.md saying where and why, then the error is raised.
    """
    try:
        report, window = report_of_spans(scenario, spans, samples, stopped, losses)
        report |= extra or {}
    except VehicleStoppedError as error:
        summary = {
            'scenario': scenario.name,
            'samples': samples,
            'planned_samples': scenario.run.samples,
            'stopped': stopped,
            'error': str(error),
            **loss_summary(losses()),
        }
        (folder / 'report.json').write_text(json.dumps(summary, indent=2) + '\n')
        (folder / 'report.md').write_text(
            f'# vmv run `{scenario.name}`\n\n**{who_stopped(stopped)} before the '
            f'run could be scored** ({samples} of {scenario.run.samples} samples): {stopped}.\n'
        )
        raise
    (folder / 'report.json').write_text(json.dumps(report, indent=2, allow_nan=True) + '\n')
    figures: list[str] = []
    if plots:
        try:
            from vmv.plots import plot_run
        except ImportError:  # matplotlib is the optional 'plot' extra
            pass
        else:
            figures = plot_run(folder, window, scenario, report)
    (folder / 'report.md').write_text(report_markdown(report, figures))
    return report
