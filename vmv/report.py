"""report.json and report.md of a run, computed from its bag (live and offline alike)."""

import json
import math
from dataclasses import fields, replace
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
from inverse.errors import EstimatorError
from inverse.metrics import (
    BANDS,
    VerdictRule,
    band_pass,
    band_table,
    section_std,
    sinusoid_amplitude,
)
from inverse.trust import (
    TrustRule,
    nis_windows,
    optimal_error_spectrum,
    reference_indicators,
    unexplained_fraction,
    unobservable_fraction,
    window_slices,
)
from inverse.wiener import modelled_noise
from sim_core.response import classify_response
from vmv.errors import PipelineError, VehicleStoppedError
from vmv.estimators import (
    METHOD_NAMES,
    BatchEstimate,
    alignment_response,
    batch_estimate,
    equivalent_wheelset,
    model_description,
    nis_health,
)
from vmv.messages import stop_status
from vmv.scenario import Scenario

__all__ = [
    'REFERENCE_METHOD',
    'build_report',
    'count_losses',
    'grid_values',
    'loss_summary',
    'report_markdown',
    'run_samples',
    'steady_part',
    'stop_of',
    'vehicle_speeds',
    'write_report',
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
        for stamp in bag.stamps_ns.get(topic.name, []):
            counter.add(stamp)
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


def _whole_cycles(s_m: NDArray[np.float64], wavelength_m: float | None) -> NDArray[np.bool_]:
    """The last whole number of forcing wavelengths of the record (all of it without forcing).

    A sinusoid over a whole number of cycles has no spectral leakage, so a band that does not
    contain the forcing wavelength really holds nothing and is reported as 'no-signal'.
    """
    if wavelength_m is None:
        return np.ones(s_m.size, dtype=bool)
    spacing = s_m[1] - s_m[0]
    cycles = math.floor((s_m[-1] - s_m[0] + spacing) / wavelength_m)
    if cycles < 1:
        return np.ones(s_m.size, dtype=bool)
    samples = round(cycles * wavelength_m / spacing)
    keep = np.zeros(s_m.size, dtype=bool)
    keep[s_m.size - samples :] = True
    return keep


#: Record the recomputed estimators see before the evaluated part: their start-up (filter
#: convergence, FIR and padding edges) is over within it, so a long transient costs no estimation.
_ESTIMATOR_MARGIN_M = 150.0


def vehicle_speeds(scenario: Scenario) -> dict[str, float]:
    """Kinematic wavelength of the (equivalent) wheelset and the vehicle's critical speed."""
    wheelset = equivalent_wheelset(scenario)
    if scenario.vehicle_model == 'half_car':
        from vmv.half_car_run import half_car_critical_speed_m_s  # numba only when it is needed

        critical = half_car_critical_speed_m_s(scenario)
    elif scenario.vehicle_model == 'full_car':
        from vmv.full_car_run import full_car_critical_speed_m_s

        critical = full_car_critical_speed_m_s(scenario)
    else:
        critical = wheelset.critical_speed_m_s()
    return {
        'kinematic_wavelength_m': wheelset.kinematic_wavelength_m,
        'critical_speed_m_s': critical,
    }


def _published(bag: RunBag, grid_ns: NDArray[np.int64]) -> BatchEstimate | None:
    """The live estimator's track/estimate on the grid; None for a run recorded without one."""
    if ESTIMATE.name not in bag.stamps_ns:
        return None
    names = bag.joints[ESTIMATE.name].names if ESTIMATE.name in bag.joints else ()
    return BatchEstimate(
        alignment_m=grid_values(bag, ESTIMATE.name, 'alignment', grid_ns),
        level_m=grid_values(bag, ESTIMATE.name, 'level', grid_ns),
        alignment_std_m=grid_values(bag, ESTIMATE.name, 'alignment_std', grid_ns)
        if 'alignment_std' in names
        else None,
    )


def steady_part(result: BatchEstimate, steady: Any) -> BatchEstimate:
    """``result`` on the evaluated samples ``steady`` only."""
    return replace(
        result,
        **{
            f.name: getattr(result, f.name)[steady]
            for f in fields(result)
            if isinstance(getattr(result, f.name), np.ndarray)
        },
    )


def _padded(result: BatchEstimate, first: int) -> BatchEstimate:
    """``result`` of the record from sample ``first`` on, with NaN before it."""
    if first == 0:
        return result

    def pad(values: Any) -> Any:
        if not isinstance(values, np.ndarray):
            return values
        return np.concatenate([np.full(first, np.nan), values])

    return replace(result, **{f.name: pad(getattr(result, f.name)) for f in fields(result)})


def _response(
    forcing: tuple[str, float, float] | None,
    wheelset: NDArray[np.float64],
    alignment: NDArray[np.float64],
    left: NDArray[np.float64],
    spacing_m: float,
) -> dict[str, Any]:
    """The leading wheelset's response to a sinusoidal forcing (sim_core.response), after the
    transient: relative to the centreline for an alignment, to the left rail for a gauge forcing
    (seed 002's convention); null fields without a sinusoidal forcing or with too short a record.
    """
    empty: dict[str, Any] = {
        'period_ratio': None,
        'gain': None,
        'phase_rad': None,
        'chaotic': False,
        'kind': None,
    }
    if forcing is None:
        return empty
    kind, wavelength, _ = forcing
    cycles = math.floor((wheelset.size - 1) * spacing_m / wavelength)
    description = {'forcing': kind, 'wavelength_m': wavelength, 'cycles': cycles}
    if cycles < 2:
        return empty | description | {'note': 'fewer than 2 forcing cycles after the transient'}
    result = classify_response(
        wheelset,
        alignment if kind == 'alignment' else left,
        spacing_m=spacing_m,
        forcing_wavelength_m=wavelength,
        rng=np.random.default_rng(0),
        reference=alignment,
        max_periods=min(_MAX_PERIODS, cycles // 2),
    )
    return description | {
        'kind': result.kind,
        'period_ratio': result.period_ratio,
        'forcing_periods': result.forcing_periods,
        'oscillations': result.oscillations,
        'gain': result.gain,
        'phase_rad': result.phase_rad,
        'amplitude_m': result.amplitude_m,
        'offset_m': result.offset_m,
        'chaos_k': None if math.isnan(result.chaos_k) else result.chaos_k,
        'chaotic': result.chaotic,
        'periodicity_error': result.periodicity_error,
    }


#: Longest repetition of the motion looked for, in forcing periods (seed 002 reports up to 8:3).
_MAX_PERIODS = 12


def _forcing(scenario: Scenario) -> tuple[str, float, float] | None:
    if scenario.track_model != 'sinusoidal':
        return None
    track = scenario.track
    if track.alignment_amplitude_m > 0:
        return 'alignment', track.alignment_wavelength_m, track.alignment_amplitude_m
    if track.gauge_amplitude_m > 0:
        return 'gauge', track.gauge_wavelength_m, track.gauge_amplitude_m
    return None


def _bands(
    truth: NDArray[np.float64], estimate: NDArray[np.float64], spacing_m: float, rule: VerdictRule
) -> dict[str, Any]:
    return band_table(truth, estimate, spacing_m, BANDS, rule)


def _unobserved_bands(
    truth: NDArray[np.float64], spacing_m: float, rule: VerdictRule
) -> dict[str, Any]:
    """Bands of a quantity the method does not estimate: 'fail' wherever the truth has signal."""
    reference = float(np.sqrt(np.mean(band_pass(truth, spacing_m, 3.0, 70.0) ** 2)))
    bands = {}
    for name, (short, long) in BANDS.items():
        rms = float(np.sqrt(np.mean(band_pass(truth, spacing_m, short, long) ** 2)))
        silent = rms < max(rule.no_signal_fraction * reference, rule.no_signal_floor_m)
        bands[name] = {
            'rms_error_m': None,
            'nrmse': None,
            'correlation': None,
            'gain': None,
            'phase_rad': None,
            'coherence': None,
            'truth_rms_m': rms,
            'verdict': 'no-signal' if silent else 'fail',
        }
    return bands


def _unavailable(
    source: str,
    reason: str,
    alignment: NDArray[np.float64],
    gauge: NDArray[np.float64],
    level: NDArray[np.float64],
    spacing: float,
) -> dict[str, Any]:
    """The entry of a method that cannot model this run (e.g. a linear model above its critical
    speed): its reason, and every band 'fail' wherever the truth has signal."""
    rule = VerdictRule()
    return {
        'source': source,
        'unavailable': reason,
        'alignment': {'bands': _unobserved_bands(alignment, spacing, rule)},
        'gauge': {'observable': False, 'bands': _unobserved_bands(gauge, spacing, rule)},
        'level': {'observable': False, 'bands': _unobserved_bands(level, spacing, rule)},
    }


def build_report(bag: RunBag, scenario: Scenario, losses: dict[str, LossReport]) -> dict[str, Any]:
    """Metrics and verdicts of a run (the report.json keys of DESIGN.md and more)."""
    run = scenario.run
    samples = run_samples(bag, scenario)
    grid = np.arange(samples, dtype=np.int64) * run.period_ns
    spacing = run.speed_m_s * run.period_ns * 1e-9
    s_m = np.asarray(run.speed_m_s * grid * 1e-9, dtype=np.float64)
    start_m = max(scenario.track_input().run_in_m, run.speed_m_s * scenario.comparator.transient_s)
    steady = s_m >= start_m
    if steady.sum() < 256:
        stop = stop_of(bag)
        raise (VehicleStoppedError if stop else PipelineError)(
            (f'the vehicle stopped before the evaluation could start ({stop}): ' if stop else '')
            + f'the run has {steady.sum()} samples after the run-in and the transient (from '
            f'{start_m:g} m); need 256 for band metrics'
        )
    # the recomputed estimators see the record from a margin before the evaluation on
    first = max(0, int(np.argmax(steady)) - round(_ESTIMATOR_MARGIN_M / spacing))
    alignment = grid_values(bag, TRUTH.name, 'alignment', grid)[steady]
    gauge = grid_values(bag, TRUTH.name, 'gauge', grid)[steady]
    lateral = grid_values(bag, MEASUREMENT.name, 'wheelset_1/lateral', grid)
    yaw = grid_values(bag, MEASUREMENT.name, 'wheelset_1/yaw', grid)
    vertical = grid_values(bag, MEASUREMENT.name, 'wheelset_1/vertical', grid)
    level = grid_values(bag, TRUTH.name, 'level', grid)[steady]
    rule = VerdictRule()
    live = scenario.estimator.method
    published = _published(bag, grid)
    track = scenario.track
    forcing = _forcing(scenario)
    cycles = {
        channel: _whole_cycles(
            s_m[steady], wavelength if forcing is not None and amplitude > 0 else None
        )
        for channel, wavelength, amplitude in (
            ('alignment', track.alignment_wavelength_m, track.alignment_amplitude_m),
            ('gauge', track.gauge_wavelength_m, track.gauge_amplitude_m),
            ('level', track.level_wavelength_m, track.level_amplitude_m),
        )
    }
    estimators: dict[str, Any] = {}
    results: dict[str, BatchEstimate] = {}
    for method in sorted(METHOD_NAMES, key=lambda m: m != live):
        if method == live and published is not None:
            result, source = published, ESTIMATE.name
        else:
            source = f'recomputed from {MEASUREMENT.name}'
            try:
                result = _padded(
                    batch_estimate(
                        scenario, method, lateral[first:], yaw[first:], vertical[first:]
                    ),
                    first,
                )
            except EstimatorError as error:  # this method cannot model this run: say so
                estimators[method] = _unavailable(
                    source,
                    str(error),
                    alignment[cycles['alignment']],
                    gauge[cycles['gauge']],
                    level[cycles['level']],
                    spacing,
                )
                continue
        results[method] = result
        alignment_estimate, level_estimate = result.alignment_m[steady], result.level_m[steady]
        entry: dict[str, Any] = {
            'source': source,
            'alignment': {
                'bands': _bands(
                    alignment[cycles['alignment']],
                    alignment_estimate[cycles['alignment']],
                    spacing,
                    rule,
                )
            },
            'gauge': {
                'observable': False,
                'bands': _unobserved_bands(gauge[cycles['gauge']], spacing, rule),
            },
            'level': {
                'observable': True,
                'bands': _bands(
                    level[cycles['level']], level_estimate[cycles['level']], spacing, rule
                ),
            },
        }
        if alignment.size * spacing >= 200.0:
            entry['alignment']['sections_200m'] = section_std(
                alignment, alignment_estimate, spacing
            )
        if result.alignment_std_m is not None:
            # how often the truth lies within ±2σ of the estimate (0.95 when σ is honest)
            inside = np.abs(alignment_estimate - alignment) <= 2 * result.alignment_std_m[steady]
            entry['alignment']['within_2_sigma'] = float(np.mean(inside))
        if result.nis is not None:
            entry['health'] = nis_health(result.nis[steady])
        for channel, truth, estimate, wavelength, amplitude in (
            (
                'alignment',
                alignment,
                alignment_estimate,
                track.alignment_wavelength_m,
                track.alignment_amplitude_m,
            ),
            ('level', level, level_estimate, track.level_wavelength_m, track.level_amplitude_m),
        ):
            if amplitude > 0 and forcing is not None:
                ratio = sinusoid_amplitude(estimate, s_m[steady], wavelength) / sinusoid_amplitude(
                    truth, s_m[steady], wavelength
                )
                entry[channel]['forcing'] = {
                    'wavelength_m': wavelength,
                    'amplitude_ratio': abs(ratio),
                    'phase_rad': math.atan2(ratio.imag, ratio.real),
                }
        estimators[method] = entry
    full = results['kalman_full'].nis if 'kalman_full' in results else None
    nonlinear = results.get(REFERENCE_METHOD)
    windows = trust_windows(
        scenario,
        {method: result.alignment_m[steady] for method, result in results.items()},
        None if full is None else full[steady],
        s_m[steady],
        lateral[steady],
        yaw[steady],
        alignment,
        None if nonlinear is None else steady_part(nonlinear, steady),
    )
    for method, entries in windows.items():
        estimators[method]['alignment']['windows'] = entries
    for entry in estimators.values():
        entry['alignment'].setdefault('windows', [])
    response = _response(
        forcing,
        grid_values(bag, STATE.name, 'wheelset_1/lateral', grid)[steady],
        alignment,
        grid_values(bag, TRUTH.name, 'left', grid)[steady],
        spacing,
    )
    return {
        'scenario': scenario.name,
        'speed_m_s': run.speed_m_s,
        'distance_m': float(s_m[-1]),
        'spacing_m': spacing,
        'samples': samples,
        'planned_samples': run.samples,
        'stopped': stop_of(bag),
        **loss_summary(losses),
        'evaluated_from_m': float(s_m[steady][0]),
        'vehicle_model': scenario.vehicle_model,
        'estimator_model': model_description(scenario),
        **vehicle_speeds(scenario),
        'response': response,
        'estimators': estimators,
        'verdict_rule': rule.describe(),
        'trust_rule': TrustRule().describe(),
    }


#: The estimator whose posterior judges the others' windows (indicator 4 of inverse/trust.py).
REFERENCE_METHOD = 'unscented_rts'
#: The window entries' keys of indicator 4 (inverse.trust.reference_indicators).
_REFERENCE_KEYS = ('disagreement', 'reference_nis_mean', 'reference_spread')


def trust_windows(
    scenario: Scenario,
    estimates: dict[str, NDArray[np.float64]],
    full_nis: NDArray[np.float64] | None,
    s_m: NDArray[np.float64],
    lateral: NDArray[np.float64],
    yaw: NDArray[np.float64],
    truth: NDArray[np.float64] | None = None,
    reference: BatchEstimate | None = None,
) -> dict[str, list[dict[str, Any]]]:
    """Per method, the 200 m windows of the evaluated record (every array (n,) on its grid
    ``s_m``) with the truth-free trust flag and its indicators (inverse/trust.py), and the
    truth-based D1 verdict of the window when ``truth`` is given ('verdict': None without).
    ``reference``, the nonlinear smoother's estimate where it ran, judges every estimate
    against its posterior (indicator 4) instead of the linear indicators."""
    trust = TrustRule()
    spacing = float(s_m[1] - s_m[0])
    windows = window_slices(s_m.size, spacing, trust.window_m)
    if not windows:
        return {method: [] for method in estimates}
    nis = nis_windows(full_nis, windows) if full_nis is not None else np.full(len(windows), np.nan)
    omega = np.asarray(2.0 * math.pi * np.fft.rfftfreq(s_m.size, spacing), dtype=np.float64)
    response = alignment_response(scenario, omega)
    spectrum = optimal_error_spectrum(response, omega, modelled_noise(scenario.sensor), spacing)
    rule = VerdictRule()
    out = {}
    for method, estimate in estimates.items():
        unexplained = unexplained_fraction(estimate, lateral, yaw, response, spacing, windows)
        unobservable = unobservable_fraction(estimate, spectrum, spacing, windows)
        against = (
            None
            if reference is None or reference.alignment_std_m is None or reference.nis is None
            else reference_indicators(
                estimate, reference.alignment_m, reference.alignment_std_m, reference.nis,
                spacing, windows,
            )
        )  # fmt: skip
        entries = []
        for i, (window, nis_mean, fraction, hidden) in enumerate(
            zip(windows, nis, unexplained, unobservable, strict=True)
        ):
            verdict = (
                None
                if truth is None
                else band_table(
                    truth[window], estimate[window], spacing, {'D1': BANDS['D1']}, rule
                )['D1']['verdict']
            )
            linear = trust.trusted(float(nis_mean), float(fraction), float(hidden))
            entry: dict[str, Any] = {
                'start_m': float(s_m[window.start]),
                'end_m': float(s_m[window.stop - 1] + spacing),
                'trusted': linear,
                'verdict': verdict,
                'nis_mean': None if math.isnan(nis_mean) else float(nis_mean),
                'unexplained': float(fraction),
                'unobservable': float(hidden),
            }
            if against is not None:
                indicators = [float(values[i]) for values in against]
                entry['trusted'] = trust.trusted_by_reference(
                    *indicators,
                    is_reference=method == REFERENCE_METHOD,
                    linear_trusted=linear,
                )
                entry.update(zip(_REFERENCE_KEYS, indicators, strict=True))
            entries.append(entry)
        out[method] = entries
    return out


def _who_stopped(reason: str) -> str:
    """'The run was interrupted' for a Ctrl-C or SIGTERM, else 'The vehicle stopped'."""
    return 'The run was interrupted' if reason.startswith('interrupted') else 'The vehicle stopped'


def _fmt(value: Any, scale: float = 1.0, digits: int = 3) -> str:
    if value is None:
        return '—'
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    return f'{value * scale:.{digits}g}'


def report_markdown(report: dict[str, Any], plots: list[str]) -> str:
    """The report for people: headline, losses, response, band tables, plots."""
    lines = [
        f'# vmv run `{report["scenario"]}`',
        '',
        f'{report["distance_m"]:.0f} m at {report["speed_m_s"]:g} m/s, {report["samples"]} samples '
        f'every {report["spacing_m"]:.4g} m; metrics from s = {report["evaluated_from_m"]:.0f} m.',
        '',
        f'Samples dropped {report["dropped"]}, duplicated {report["duplicated"]}, out of order '
        f'{report["out_of_order"]}'
        + (
            ' — **the run has losses**.'
            if report['dropped'] or report['duplicated'] or report['out_of_order']
            else ' (clean).'
        ),
        '',
        f'Kinematic (Klingel) wavelength {report["kinematic_wavelength_m"]:.2f} m; linear critical '
        f'speed {report["critical_speed_m_s"]:.1f} m/s.',
        '',
    ]
    if report.get('stopped'):
        lines += [
            f'**{_who_stopped(report["stopped"])} before the end of the run** '
            f'({report["samples"]} of {report["planned_samples"]} samples): {report["stopped"]}.',
            '',
        ]
    response = report['response']
    if response.get('kind') is not None:
        ratio = response['period_ratio'] or response['kind']
        chaos = '' if response['chaos_k'] is None else f', 0-1 test K {response["chaos_k"]:.2f}'
        lines += [
            f'Wheelset response to the {response["forcing"]} forcing at {response["wavelength_m"]:g} '
            f'm ({response["cycles"]} cycles after the transient): {ratio}, gain '
            f'{response["gain"]:.3f}, phase {math.degrees(response["phase_rad"]):.1f} deg, '
            f'amplitude {response["amplitude_m"] * 1e3:.3f} mm, offset '
            f'{response["offset_m"] * 1e3:.3f} mm{chaos}.',
            '',
        ]
    for method, entry in report['estimators'].items():
        lines += [f'## Estimator `{method}` ({entry["source"]})', '']
        for channel in ('alignment', 'level'):
            forcing = entry[channel].get('forcing')
            if forcing:
                lines += [
                    f'{channel.capitalize()} at its forcing wavelength {forcing["wavelength_m"]:g} m: '
                    f'amplitude ratio {forcing["amplitude_ratio"]:.3f}, phase '
                    f'{math.degrees(forcing["phase_rad"]):.1f} deg.',
                    '',
                ]
        lines += [
            '| quantity | band | verdict | RMS error [mm] | NRMSE | correlation | gain | phase [deg] | coherence |',
            '|---|---|---|---|---|---|---|---|---|',
        ]
        for quantity in ('alignment', 'gauge', 'level'):
            for band, b in entry[quantity]['bands'].items():
                phase = None if b['phase_rad'] is None else math.degrees(b['phase_rad'])
                lines.append(
                    f'| {quantity} | {band} | {b["verdict"]} | {_fmt(b["rms_error_m"], 1e3)} | '
                    f'{_fmt(b["nrmse"])} | {_fmt(b["correlation"])} | {_fmt(b["gain"])} | '
                    f'{_fmt(phase, 1.0, 3)} | {_fmt(b["coherence"])} |'
                )
        lines += [
            '',
            'Gauge is not observable by this method (a symmetric gauge change exerts no '
            'first-order force on a conical wheelset); it is published as NaN.',
            '',
        ]
    lines += [f'Verdict rule: {report["verdict_rule"]}.', '']
    lines += [f'![{name}]({name})' for name in plots]
    return '\n'.join(lines) + '\n'


def write_report(
    folder: Path,
    bag: RunBag,
    scenario: Scenario,
    losses: dict[str, LossReport],
    extra: dict[str, Any] | None = None,
    plots: bool = True,
) -> dict[str, Any]:
    """Write report.json, the plots and report.md into the run folder; return the report.

    ``extra`` adds keys measured by the caller (the live comparator's throughput); ``plots``
    False skips the figures (parameter studies). A run whose vehicle stopped before it could be
    scored still gets a report.json and report.md saying where and why, then the error is raised.
    """
    try:
        report = build_report(bag, scenario, losses) | (extra or {})
    except VehicleStoppedError as error:
        stopped = {
            'scenario': scenario.name,
            'samples': run_samples(bag, scenario),
            'planned_samples': scenario.run.samples,
            'stopped': stop_of(bag),
            'error': str(error),
            **loss_summary(losses),
        }
        (folder / 'report.json').write_text(json.dumps(stopped, indent=2) + '\n')
        (folder / 'report.md').write_text(
            f'# vmv run `{scenario.name}`\n\n**{_who_stopped(stopped["stopped"])} before the '
            f'run could be scored** ({stopped["samples"]} of {stopped["planned_samples"]} '
            f'samples): {stopped["stopped"]}.\n'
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
            figures = plot_run(folder, bag, scenario, report)
    (folder / 'report.md').write_text(report_markdown(report, figures))
    return report
