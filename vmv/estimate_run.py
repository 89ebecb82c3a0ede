"""``vmv estimate``: one method over a recording, written as an estimate bag plus a report.

The estimate bag (``<folder>/bag``) holds, on the distance grid, ``/track/estimate`` (alignment,
gauge = NaN, level and, where the method gives one, ``alignment_std``) and ``/vehicle/odometry``
(s_k and the speed there), stamped with the recorded time at which the vehicle was at s_k, so
it lines up with the recording in Foxglove; grid points inside a gap of the recording are NaN.
One ``/diagnostics`` message at the end says what was done and whether truth was there.

With ``track/truth`` the report is the run report of ``vmv compare`` (metrics, verdicts).
Without it no truth-based verdict exists, and the report says so and gives what the measurement
alone supports: the estimate's band RMS and 200 m D1 standard deviations (a track-quality
figure, not an error), its posterior standard deviation along s where the method gives one, the
Kalman filter's normalised-innovation (NIS) health, the vehicle's speed against its critical
speed, the recorded diagnostics, and the recording's grid (gaps, stops, repeated stamps). The
wheelset's response class (p:q, gain, phase) is defined against a known forcing, so it is not
derivable without truth. The per-window trust flag (inverse/trust.py) needs no truth: it is
computed from the measurement as in every report, with no verdict beside it.
"""

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bags import (
    DIAGNOSTICS,
    ESTIMATE,
    MEASUREMENT,
    ODOMETRY,
    BagRecorder,
    Joints,
    Odometry,
    Status,
    StatusLevel,
    diagnostics_cdr,
    joints_cdr,
    odometry_cdr,
)
from inverse.errors import EstimatorError
from inverse.metrics import BANDS, band_pass
from inverse.trust import TrustRule
from vmv.estimators import BatchEstimate, batch_estimate, extra_measured, nis_health
from vmv.recording import VERTICAL, Recording
from vmv.report import extra_of_bag, grid_values, vehicle_speeds, write_report
from vmv.run_folder import bag_path
from vmv.scenario import scenario_to_yaml
from vmv.scoring import REFERENCE_METHOD, steady_part, trust_windows

__all__ = ['NO_VERDICT', 'estimate_markdown', 'estimate_recording', 'whole_estimate']

#: What the report of a recording without truth says instead of a verdict.
NO_VERDICT = (
    'the recording has no track/truth, so no truth-based verdict exists: no error, NRMSE, '
    'coherence, pass or fail; what follows is what the measurement alone says'
)
_LEVELS = {StatusLevel.OK: 'OK', StatusLevel.WARN: 'WARN', StatusLevel.ERROR: 'ERROR'}
_SEVERITY = ['OK', 'WARN', 'ERROR', 'STALE']


def _number(value: float | None) -> str:
    return '—' if value is None else f'{value:.2f}'


def _measured(recording: Recording) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lateral displacement and yaw of the leading wheelset on the recording's grid."""
    grid_ns = np.arange(recording.grid.s_m.size, dtype=np.int64) * recording.scenario.run.period_ns
    lateral, yaw = (
        grid_values(recording.bag, MEASUREMENT.name, name, grid_ns)
        for name in ('wheelset_1/lateral', 'wheelset_1/yaw')
    )
    return lateral, yaw


def whole_estimate(recording: Recording, method: str) -> BatchEstimate:
    """``method`` over the whole gridded measurement."""
    grid_ns = np.arange(recording.grid.s_m.size, dtype=np.int64) * recording.scenario.run.period_ns
    lateral, yaw = _measured(recording)
    vertical = (
        grid_values(recording.bag, MEASUREMENT.name, VERTICAL, grid_ns)
        if recording.has_vertical
        else np.full(grid_ns.size, np.nan)  # no level: NaN through its own filter
    )
    extra = extra_measured(recording.scenario, extra_of_bag(recording.bag, grid_ns))
    return batch_estimate(recording.scenario, method, lateral, yaw, vertical, extra)


def _write_bag(folder: Path, recording: Recording, method: str, result: BatchEstimate) -> Path:
    grid = recording.grid
    scenario = recording.scenario
    speed = np.interp(grid.s_m, recording.bag.odometry_s_m, recording.bag.odometry_speed_m_s)
    blank = np.where(grid.bridged, np.nan, 1.0)
    alignment, level = result.alignment_m * blank, result.level_m * blank
    std = None if result.alignment_std_m is None else result.alignment_std_m * blank
    names = ('alignment', 'gauge', 'level') + (
        () if std is None else ('alignment_std', 'gauge_std')
    )
    path = bag_path(folder)
    # not vmv/scenario: the estimate bag is no run (no measurement) that compare could read
    custom = {
        'vmv/estimate_scenario': scenario_to_yaml(scenario),
        'vmv/estimate_of': str(recording.path),
    }
    with BagRecorder(path, mcap_stem=folder.name, custom_data=custom) as recorder:
        for k, stamp in enumerate(int(t) for t in grid.time_ns):
            s_m = float(grid.s_m[k])
            recorder.write(
                ODOMETRY.name,
                odometry_cdr(Odometry(stamp_ns=stamp, s_m=s_m, speed_m_s=float(speed[k]))),
            )
            values: tuple[float, ...] = (float(alignment[k]), math.nan, float(level[k]))
            if std is not None:
                values += (float(std[k]), math.nan)
            recorder.write(
                ESTIMATE.name, joints_cdr(Joints(stamp_ns=stamp, names=names, positions=values))
            )
        truth = 'scored against track/truth' if recording.has_truth else NO_VERDICT
        status = Status(
            name=f'vmv/estimate/{method}',
            level=StatusLevel.OK,
            message=f'{method} estimate of {recording.path}: {truth}',
            values={'samples': str(grid.s_m.size), 'spacing_m': repr(grid.spacing_m)},
        )
        recorder.write(DIAGNOSTICS.name, diagnostics_cdr(int(grid.time_ns[-1]), [status]))
    return path


def _rms(values: NDArray[np.float64]) -> float:
    return float(np.sqrt(np.mean(values**2)))


def _channel(values: NDArray[np.float64], spacing_m: float) -> dict[str, Any]:
    """Band RMS and 200 m D1 standard deviations of an estimated channel (no truth needed)."""
    entry: dict[str, Any] = {
        'bands': {
            band: {'rms_m': _rms(band_pass(values, spacing_m, *limits))}
            for band, limits in BANDS.items()
        }
    }
    per = round(200.0 / spacing_m)
    if values.size >= per:
        d1 = band_pass(values, spacing_m, *BANDS['D1'])
        sections = d1[: values.size // per * per].reshape(-1, per)
        entry['sections_200m_d1_std_m'] = [float(v) for v in sections.std(axis=1)]
    return entry


def _diagnostics(recording: Recording) -> dict[str, Any]:
    summary: dict[str, Any] = {}
    for _, statuses in recording.bag.diagnostics:
        for status in statuses:
            entry = summary.setdefault(status.name, {'messages': 0, 'worst_level': 'OK'})
            entry['messages'] += 1
            level = _LEVELS.get(status.level, 'STALE')
            if _SEVERITY.index(level) > _SEVERITY.index(entry['worst_level']):
                entry['worst_level'] = level
            entry['last_message'] = status.message
    return summary


def _truth_free_report(recording: Recording, method: str, result: BatchEstimate) -> dict[str, Any]:
    scenario = recording.scenario
    grid = recording.grid
    spacing = grid.spacing_m
    start_m = max(
        scenario.track_input().run_in_m,
        scenario.run.speed_m_s * scenario.comparator.transient_s,
    )
    steady = (grid.s_m - grid.s_m[0]) >= start_m
    if steady.sum() < 256:
        raise ValueError(
            f"the recording has {steady.sum()} grid samples after the scenario's run-in and "
            f'transient ({start_m:g} m); need 256 (set track.run_in_m, comparator.transient_s)'
        )
    estimate: dict[str, Any] = {
        'alignment': _channel(result.alignment_m[steady], spacing),
        'level': _channel(result.level_m[steady], spacing) if recording.has_vertical else None,
    }
    if result.alignment_std_m is not None:
        std = result.alignment_std_m[steady]
        estimate['alignment_std_m'] = {
            'median': float(np.median(std)),
            'mean': float(np.mean(std)),
            'max': float(np.max(std)),
        }
        estimate['uncertainty'] = 'posterior standard deviation along s: alignment_std in the bag'
    else:
        estimate['alignment_std_m'] = None
        estimate['uncertainty'] = (
            f'{method} gives none; kalman, kalman_rts and wiener give a standard deviation'
        )
    wheelset = vehicle_speeds(scenario)
    speeds = grid.as_dict()['recorded_speed_m_s']
    return {
        'scenario': scenario.name,
        'method': method,
        'truth': False,
        'verdict': None,
        'verdicts': NO_VERDICT,
        'recording': recording.describe(),
        'speed_m_s': scenario.run.speed_m_s,
        'distance_m': float(grid.s_m[-1] - grid.s_m[0]),
        'spacing_m': spacing,
        'samples': int(grid.s_m.size),
        'evaluated_from_m': float(grid.s_m[steady][0]),
        'vehicle_model': scenario.vehicle_model,
        **wheelset,
        'response': {
            'kind': None,
            'reason': "the response class (p:q, gain, phase) is the wheelset's motion against "
            'a known forcing; without track/truth there is none',
            'above_critical_speed': speeds['max'] > wheelset['critical_speed_m_s'],
        },
        'estimate': estimate,
        'health': None if result.nis is None else nis_health(result.nis[steady]),
        'diagnostics': _diagnostics(recording),
        'trust_rule': TrustRule().describe(),
        'windows': _windows(recording, method, result, steady),
    }


def _windows(
    recording: Recording, method: str, result: BatchEstimate, steady: NDArray[np.bool_]
) -> list[dict[str, Any]]:
    """The method's 200 m windows with the truth-free trust flag (no verdict: no truth)."""
    full = result if method == 'kalman_full' else whole_estimate(recording, 'kalman_full')
    try:  # the nonlinear posterior judges the estimate where that smoother can run
        reference: BatchEstimate | None = (
            result if method == REFERENCE_METHOD else whole_estimate(recording, REFERENCE_METHOD)
        )
    except EstimatorError:
        reference = None
    lateral, yaw = _measured(recording)
    return trust_windows(
        recording.scenario,
        {method: result.alignment_m[steady]},
        None if full.nis is None else full.nis[steady],
        recording.grid.s_m[steady],
        lateral[steady],
        yaw[steady],
        None,
        None if reference is None else steady_part(reference, steady),
    )[method]


def estimate_markdown(report: dict[str, Any]) -> str:
    """The truth-free report for people."""
    grid = report['recording']['grid']
    speed = grid['recorded_speed_m_s']
    estimate = report['estimate']
    lines = [
        f'# vmv estimate `{report["method"]}` of `{report["recording"]["bag"]}`',
        '',
        f'**No truth-based verdict exists**: {report["verdicts"]}.',
        '',
        f'Scenario from {report["recording"]["scenario_source"]}; topics '
        + ', '.join(f'{role} `{topic}`' for role, topic in report['recording']['topics'].items())
        + '.',
        '',
        f'Grid: {grid["samples"]} samples every {grid["spacing_m"]:.4g} m from s = '
        f'{grid["start_s_m"]:.1f} m to {grid["end_s_m"]:.1f} m'
        + (' (recorded on it)' if grid['on_grid'] else ' (resampled)')
        + f'; recorded speed {speed["min"]:.2f}–{speed["max"]:.2f} m/s (mean {speed["mean"]:.2f}); '
        f'{len(grid["gaps_m"])} gaps bridged ({100 * grid["bridged_fraction"]:.1f} % of the '
        f'grid); standstill samples merged {sum(grid["standstill_samples"].values())}; repeated '
        f'stamps {sum(grid["repeated_stamps"].values())}.',
        '',
        f'Vehicle: linear critical speed {report["critical_speed_m_s"]:.1f} m/s, kinematic '
        f'wavelength {report["kinematic_wavelength_m"]:.2f} m; response class: not derivable '
        f'({report["response"]["reason"]}).',
        '',
        '| channel | band | RMS of the estimate [mm] |',
        '|---|---|---|',
    ]
    for channel in ('alignment', 'level'):
        if estimate[channel] is None:
            lines.append(f'| {channel} | — | not measured (no {VERTICAL}) |')
            continue
        for band, b in estimate[channel]['bands'].items():
            lines.append(f'| {channel} | {band} | {b["rms_m"] * 1e3:.3g} |')
    std = estimate['alignment_std_m']
    lines += [
        '',
        'Uncertainty: '
        + (
            f'alignment standard deviation median {std["median"] * 1e3:.3g} mm, max '
            f'{std["max"] * 1e3:.3g} mm ({estimate["uncertainty"]}).'
            if std
            else f'{estimate["uncertainty"]}.'
        ),
        '',
    ]
    health = report['health']
    if health is not None:
        lines += [
            f'Kalman health (NIS, 2 dof): mean {health["nis_mean"]:.3f} within '
            f'{health["nis_mean_bounds"]}, {100 * health["nis_fraction_inside_95"]:.1f} % inside '
            f'the 95 % interval: {"consistent" if health["consistent"] else "NOT consistent"}.',
            '',
        ]
    windows = report['windows']
    trusted = sum(w['trusted'] for w in windows)
    lines += [
        f'Trust flag ({report["trust_rule"]}): {trusted} of {len(windows)} windows of 200 m '
        'trusted.',
        '',
        '| from [m] | to [m] | trusted | mean NIS | unexplained | unobservable |',
        '|---|---|---|---|---|---|',
        *(
            f'| {w["start_m"]:.0f} | {w["end_m"]:.0f} | {"yes" if w["trusted"] else "no"} | '
            f'{_number(w["nis_mean"])} | {w["unexplained"]:.2f} | {w["unobservable"]:.2f} |'
            for w in windows
        ),
        '',
    ]
    return '\n'.join(lines) + '\n'


def estimate_recording(recording: Recording, method: str, folder: Path) -> dict[str, Any]:
    """Write the estimate bag and the report of ``method`` into ``folder``; return the report.

    With truth the report is the run report (``vmv compare``'s) plus the recording's keys.
    """
    folder.mkdir(parents=True, exist_ok=True)
    result = whole_estimate(recording, method)
    _write_bag(folder, recording, method, result)
    if recording.has_truth:
        extra = {'recording': recording.describe(), 'estimate_bag': 'bag'}
        return write_report(folder, recording.bag, recording.scenario, recording.losses(), extra)
    report = _truth_free_report(recording, method, result) | {'estimate_bag': 'bag'}
    (folder / 'report.json').write_text(json.dumps(report, indent=2, allow_nan=True) + '\n')
    (folder / 'report.md').write_text(estimate_markdown(report))
    return report
