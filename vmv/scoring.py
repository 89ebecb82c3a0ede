"""The estimators of a run scored against the truth, section by section, and pooled.

A report is computed over sections of the evaluated record (``comparator.section_m`` each,
:func:`vmv.grid_span.section_windows`): every recomputed estimator runs over its section with a
margin either side, and every metric of DESIGN.md is computed per section as it always was for
a whole run. A run shorter than 1.5 sections is one section, whose numbers are the report's. For
a longer run the report's overall figures pool the sections: each band's RMS, NRMSE and
correlation from the sums of squares and products of the sections' band-passed signals, its gain,
phase and coherence from the Welch spectra averaged over all the sections' segments
(:class:`inverse.metrics.BandSums`), ±2σ coverage and the NIS test over every evaluated sample,
the amplitude ratio at the forcing wavelength from the sections' fitted amplitudes (weighted by
their samples), the 200 m indicators and trust windows of all sections in a row, and the
response of the last section (the end of the run, where any transient is longest past).
"""

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bags import ESTIMATE, MEASUREMENT
from inverse.errors import EstimatorError
from inverse.metrics import (
    BANDS,
    BandSums,
    VerdictRule,
    band_entry,
    band_pass,
    band_sums,
    section_std,
    sinusoid_amplitude,
    window_verdicts,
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
from vmv.estimators import (
    BatchEstimate,
    alignment_response,
    batch_estimate,
    estimator_names,
    extra_measured,
    nis_health,
    scored_names,
)
from vmv.forced_response import forced_response
from vmv.grid_span import GridSpan, Section
from vmv.scenario import Scenario
from vmv.sensor_ablation import Ablation, ablation_entry, ablation_sums

__all__ = [
    'CHANNELS',
    'REFERENCE_METHOD',
    'SectionScore',
    'score_section',
    'steady_part',
    'trust_windows',
    'unobserved_entry',
]

CHANNELS = ('alignment', 'gauge', 'level')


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


def _forcing(scenario: Scenario) -> tuple[str, float, float] | None:
    return scenario.track.forcing() if scenario.track_model == 'sinusoidal' else None


#: The estimator whose posterior judges the others' windows (indicator 4 of inverse/trust.py).
REFERENCE_METHOD = 'unscented_rts'
#: The window entries' keys of indicator 4 (inverse.trust.reference_indicators).
_REFERENCE_KEYS = ('disagreement', 'reference_nis_mean', 'reference_spread')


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
        verdicts = (
            [None] * len(windows)
            if truth is None
            else window_verdicts(truth, estimate, spacing, windows, rule)
        )
        entries = []
        for i, (window, nis_mean, fraction, hidden, verdict) in enumerate(
            zip(windows, nis, unexplained, unobservable, verdicts, strict=True)
        ):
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


def _truth_sums(truth: NDArray[np.float64], spacing_m: float) -> dict[str, BandSums]:
    """Band sums of a quantity without an estimate: only the truth's (n, Σ band², reference)."""
    reference_sq = float(np.sum(band_pass(truth, spacing_m, 3.0, 70.0) ** 2))
    return {
        name: BandSums(
            n=truth.size,
            truth_sum=0.0,
            truth_sq=float(np.sum(band_pass(truth, spacing_m, short, long) ** 2)),
            estimate_sum=0.0,
            estimate_sq=0.0,
            cross=0.0,
            error_sq=0.0,
            segments=0,
            sxy=0j,
            sxx=0.0,
            syy=0.0,
            reference_n=truth.size,
            reference_sq=reference_sq,
        )
        for name, (short, long) in BANDS.items()
    }


def unobserved_entry(sums: BandSums, rule: VerdictRule) -> dict[str, Any]:
    """A band of a quantity the method does not estimate: 'fail' wherever the truth has signal."""
    rms = math.sqrt(sums.truth_sq / sums.n)
    reference = math.sqrt(sums.reference_sq / sums.reference_n)
    silent = rms < max(rule.no_signal_fraction * reference, rule.no_signal_floor_m)
    return {
        'rms_error_m': None,
        'nrmse': None,
        'correlation': None,
        'gain': None,
        'phase_rad': None,
        'coherence': None,
        'truth_rms_m': rms,
        'verdict': 'no-signal' if silent else 'fail',
    }


@dataclass(slots=True)
class SectionScore:
    """The report entries of one section and what the overall figures pool from it."""

    estimators: dict[str, Any]
    response: dict[str, Any]
    start_m: float
    end_m: float
    #: (method, channel) -> band -> sums; 'observed' says whether the channel was estimated
    sums: dict[tuple[str, str], dict[str, BandSums]] = field(default_factory=dict)
    observed: dict[tuple[str, str], bool] = field(default_factory=dict)
    #: method -> (samples within ±2σ, samples)
    within: dict[str, tuple[int, int]] = field(default_factory=dict)
    #: method -> finite NIS of the evaluated samples
    nis: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    #: (method, channel) -> (Σ w X_estimate, Σ w X_truth) at the forcing wavelength
    forcing: dict[tuple[str, str], tuple[complex, complex]] = field(default_factory=dict)
    #: the extra sensors' ablation (vmv/sensor_ablation.py)
    ablation: Ablation = field(default_factory=dict)


def score_section(scenario: Scenario, window: GridSpan, section: Section) -> SectionScore:
    """Every estimator of ``scenario`` scored on one section; ``window`` holds the samples its
    estimators see (``section.window_first`` … ``section.window_stop - 1``)."""
    run = scenario.run
    spacing = run.speed_m_s * run.period_ns * 1e-9
    index = np.arange(window.start, window.stop)
    s_window = np.asarray(run.speed_m_s * (index * run.period_ns) * 1e-9, dtype=np.float64)
    steady = (index >= section.first) & (index < section.stop)
    s_m = s_window[steady]
    alignment, gauge, level = (
        window.alignment_m[steady],
        window.gauge_m[steady],
        window.level_m[steady],
    )
    rule = VerdictRule()
    live = scenario.estimator.method
    track = scenario.track
    forcing = _forcing(scenario)
    cycles = {
        channel: _whole_cycles(s_m, wavelength if forcing is not None and amplitude > 0 else None)
        for channel, wavelength, amplitude in (
            ('alignment', track.alignment_wavelength_m, track.alignment_amplitude_m),
            ('gauge', track.gauge_wavelength_m, track.gauge_amplitude_m),
            ('level', track.level_wavelength_m, track.level_amplitude_m),
        )
    }
    truths = {'alignment': alignment, 'gauge': gauge, 'level': level}
    score = SectionScore(
        estimators={},
        response={},
        start_m=float(s_m[0]),
        end_m=float(s_m[-1] + spacing),
    )
    results: dict[str, BatchEstimate] = {}
    for method in sorted(scored_names(live), key=lambda m: m != live):
        if method == live and window.published is not None:
            result, source = window.published, ESTIMATE.name
        else:
            source = f'recomputed from {MEASUREMENT.name}'
            try:
                result = batch_estimate(
                    scenario, method, window.lateral_m, window.yaw_rad, window.vertical_m,
                    extra_measured(scenario, window.extra),
                )  # fmt: skip
            except EstimatorError as error:  # this method cannot model this run: say so
                entry: dict[str, Any] = {'source': source, 'unavailable': str(error)}
                for channel in CHANNELS:
                    sums = _truth_sums(truths[channel][cycles[channel]], spacing)
                    score.sums[method, channel], score.observed[method, channel] = sums, False
                    entry[channel] = {
                        'bands': {b: unobserved_entry(s, rule) for b, s in sums.items()}
                    }
                    if channel != 'alignment':
                        entry[channel] = {'observable': False} | entry[channel]
                score.estimators[method] = entry
                continue
        results[method] = result
        estimates = {'alignment': result.alignment_m[steady], 'level': result.level_m[steady]}
        entry = {'source': source}
        for channel in CHANNELS:
            keep = cycles[channel]
            if channel == 'gauge':
                sums = _truth_sums(gauge[keep], spacing)
                bands = {b: unobserved_entry(s, rule) for b, s in sums.items()}
            else:
                sums = band_sums(truths[channel][keep], estimates[channel][keep], spacing, BANDS)
                bands = {b: band_entry(s, rule) for b, s in sums.items()}
            score.sums[method, channel] = sums
            score.observed[method, channel] = channel != 'gauge'
            entry[channel] = {'bands': bands}
            if channel != 'alignment':
                entry[channel] = {'observable': channel == 'level'} | entry[channel]
        alignment_estimate = estimates['alignment']
        if alignment.size * spacing >= 200.0:
            entry['alignment']['sections_200m'] = section_std(
                alignment, alignment_estimate, spacing
            )
        if result.alignment_std_m is not None:
            # how often the truth lies within ±2σ of the estimate (0.95 when σ is honest)
            inside = np.abs(alignment_estimate - alignment) <= 2 * result.alignment_std_m[steady]
            entry['alignment']['within_2_sigma'] = float(np.mean(inside))
            score.within[method] = (int(np.count_nonzero(inside)), int(inside.size))
        if result.nis is not None:
            nis = result.nis[steady]
            entry['health'] = nis_health(nis)
            score.nis[method] = nis[np.isfinite(nis)]
        for channel, wavelength, amplitude in (
            ('alignment', track.alignment_wavelength_m, track.alignment_amplitude_m),
            ('level', track.level_wavelength_m, track.level_amplitude_m),
        ):
            if amplitude > 0 and forcing is not None:
                estimated = sinusoid_amplitude(estimates[channel], s_m, wavelength)
                true = sinusoid_amplitude(truths[channel], s_m, wavelength)
                ratio = estimated / true
                entry[channel]['forcing'] = {
                    'wavelength_m': wavelength,
                    'amplitude_ratio': abs(ratio),
                    'phase_rad': math.atan2(ratio.imag, ratio.real),
                }
                score.forcing[method, channel] = (estimated * s_m.size, true * s_m.size)
        score.estimators[method] = entry
    full = results['kalman_full'].nis if 'kalman_full' in results else None
    nonlinear = results.get(REFERENCE_METHOD)
    windows = trust_windows(
        scenario,
        {method: result.alignment_m[steady] for method, result in results.items()},
        None if full is None else full[steady],
        s_m,
        window.lateral_m[steady],
        window.yaw_rad[steady],
        alignment,
        None if nonlinear is None else steady_part(nonlinear, steady),
    )
    for method, entries in windows.items():
        score.estimators[method]['alignment']['windows'] = entries
    for entry in score.estimators.values():
        entry['alignment'].setdefault('windows', [])
    keep = cycles['alignment']
    score.ablation = ablation_sums(
        scenario, window, results, np.flatnonzero(steady)[keep], alignment[keep], spacing
    )
    for method, ablated in score.ablation.items():
        score.estimators[method]['alignment']['sensor_ablation'] = ablation_entry(
            scenario, method, ablated
        )
    score.response = forced_response(
        forcing, window.state_lateral_m[steady], alignment, window.left_m[steady], spacing
    )
    return score
