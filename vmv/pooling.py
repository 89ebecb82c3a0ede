"""The overall figures of a run scored in several sections, pooled from the sections' scores.

Each band's RMS, NRMSE and correlation come from the sums of squares and products of the
sections' band-passed signals, its gain, phase and coherence from the Welch spectra averaged
over all the sections' segments (:class:`inverse.metrics.BandSums`); ±2σ coverage and the NIS
test over every evaluated sample; the amplitude ratio at the forcing wavelength from the
sections' fitted amplitudes, weighted by their samples; the 200 m indicators and trust windows
of all sections in a row.
"""

import math
from typing import Any

import numpy as np

from inverse.metrics import BandSums, VerdictRule, band_entry
from vmv.estimators import nis_health
from vmv.scoring import CHANNELS, SectionScore, unobserved_entry
from vmv.sensor_ablation import ablation_entry, pooled_ablation

__all__ = ['pooled_estimators']


def _pooled_sections_200m(parts: list[dict[str, Any]]) -> dict[str, Any]:
    return {
        'section_m': parts[0]['section_m'],
        'truth_std_m': [v for p in parts for v in p['truth_std_m']],
        'estimate_std_m': [v for p in parts for v in p['estimate_std_m']],
        'max_std_error_m': max(p['max_std_error_m'] for p in parts),
        'max_relative_std_error': max(p['max_relative_std_error'] for p in parts),
    }


def pooled_estimators(scores: list[SectionScore], scenario: Any) -> dict[str, Any]:
    """The report's ``estimators`` of a run of several sections: their figures pooled."""
    rule = VerdictRule()
    out: dict[str, Any] = {}
    ablation = pooled_ablation([s.ablation for s in scores])
    for method, last in scores[-1].estimators.items():
        entry: dict[str, Any] = {'source': last['source']}
        reasons = [s.estimators[method].get('unavailable') for s in scores]
        reason = next((r for r in reasons if r), None)
        if reason:
            entry['unavailable'] = reason
        for channel in CHANNELS:
            total: dict[str, BandSums] = {}
            for score in scores:
                for band, sums in score.sums[method, channel].items():
                    total[band] = total[band] + sums if band in total else sums
            observed = not reason and all(s.observed[method, channel] for s in scores)
            bands = {
                band: band_entry(sums, rule) if observed else unobserved_entry(sums, rule)
                for band, sums in total.items()
            }
            entry[channel] = {'bands': bands}
            if channel != 'alignment':
                entry[channel] = {'observable': observed} | entry[channel]
        if not reason:
            alignment = entry['alignment']
            parts = [
                s.estimators[method]['alignment']['sections_200m']
                for s in scores
                if 'sections_200m' in s.estimators[method]['alignment']
            ]
            if parts:
                alignment['sections_200m'] = _pooled_sections_200m(parts)
            if method in scores[-1].within:
                inside = sum(s.within[method][0] for s in scores)
                alignment['within_2_sigma'] = inside / sum(s.within[method][1] for s in scores)
            if method in scores[-1].nis:
                entry['health'] = nis_health(np.concatenate([s.nis[method] for s in scores]))
            for channel in ('alignment', 'level'):
                if (method, channel) in scores[-1].forcing:
                    estimated = sum(s.forcing[method, channel][0] for s in scores)
                    true = sum(s.forcing[method, channel][1] for s in scores)
                    ratio = estimated / true
                    entry[channel]['forcing'] = last[channel]['forcing'] | {
                        'amplitude_ratio': abs(ratio),
                        'phase_rad': math.atan2(ratio.imag, ratio.real),
                    }
        entry['alignment']['windows'] = [
            w for s in scores for w in s.estimators[method]['alignment']['windows']
        ]
        if method in ablation and not reason:
            entry['alignment']['sensor_ablation'] = ablation_entry(
                scenario, method, ablation[method]
            )
        out[method] = entry
    return out
