"""What each extra sensor adds: an estimator scored with the base sensors only and with each
extra sensor added, on the same record.

For every estimator that uses the scenario's enabled extra sensors (sim_core/sensor.py: the
bogie frame's yaw rate, the axle box's lateral acceleration), the report's
``estimators.<method>.alignment.sensor_ablation`` holds one entry per sensor set — ``base`` (the
wheelset's lateral displacement and yaw only), each extra sensor alone added to the base
(named by the sensor) and, with more than one, ``all`` (the method's own estimate) — each
``{"sensors": [...], "bands": {"D1": B, "3-8": B}}`` with B the band metrics of DESIGN.md.
The sensor sets are estimated in the same section windows as the method itself, and pooled over
the sections like every band; a set the method cannot estimate (its smoother left the contact
table, say) is ``{"sensors": [...], "unavailable": reason}``.
"""

from typing import Any

import numpy as np
from numpy.typing import NDArray

from inverse.errors import EstimatorError
from inverse.metrics import BANDS, BandSums, VerdictRule, band_entry, band_sums
from vmv.estimators import BatchEstimate, batch_estimate, extra_measured, sensor_users
from vmv.grid_span import GridSpan

__all__ = ['ABLATION_BANDS', 'Ablation', 'ablation_entry', 'ablation_sums', 'pooled_ablation']

#: The bands an ablation reports.
ABLATION_BANDS = {name: BANDS[name] for name in ('D1', '3-8')}
#: method -> sensor set name -> band -> sums (or why the set could not be estimated)
Ablation = dict[str, dict[str, dict[str, BandSums] | str]]


def _sets(used: tuple[str, ...]) -> dict[str, tuple[str, ...]]:
    sets: dict[str, tuple[str, ...]] = {'base': ()}
    sets |= {name: (name,) for name in used}
    if len(used) > 1:
        sets['all'] = used
    return sets


def ablation_sums(
    scenario: Any,
    window: GridSpan,
    results: dict[str, BatchEstimate],
    steady: NDArray[np.intp],
    truth: NDArray[np.float64],
    spacing_m: float,
) -> Ablation:
    """The band sums of every sensor set of every method in ``results`` that uses extra
    sensors; each set is estimated over ``window`` (the method's own result is the full set)
    and scored on its samples ``steady`` (indices) against ``truth`` (the alignment there)."""
    measured = extra_measured(scenario, window.extra)
    out: Ablation = {}
    for method, used in sensor_users(scenario).items():
        if method not in results or not measured:
            continue
        out[method] = {}
        for name, sensors in _sets(used).items():
            if sensors == used:
                estimate = results[method]
            else:
                try:
                    estimate = batch_estimate(
                        scenario, method, window.lateral_m, window.yaw_rad, window.vertical_m,
                        {n: measured[n] for n in sensors},
                    )  # fmt: skip
                except EstimatorError as error:
                    out[method][name] = str(error)
                    continue
            out[method][name] = band_sums(
                truth, estimate.alignment_m[steady], spacing_m, ABLATION_BANDS
            )
    return out


def ablation_entry(
    scenario: Any, method: str, sums: dict[str, dict[str, BandSums] | str]
) -> dict[str, Any]:
    """The report entry ``sensor_ablation`` of one method from its sets' sums."""
    rule = VerdictRule()
    sets = _sets(sensor_users(scenario)[method])
    return {
        name: {'sensors': list(sets[name])}
        | (
            {'unavailable': bands}
            if isinstance(bands, str)
            else {'bands': {band: band_entry(s, rule) for band, s in bands.items()}}
        )
        for name, bands in sums.items()
    }


def pooled_ablation(parts: list[Ablation]) -> Ablation:
    """The sections' ablation sums added up."""
    total: Ablation = {}
    for part in parts:
        for method, sets in part.items():
            for name, bands in sets.items():
                into = total.setdefault(method, {}).setdefault(name, {})
                if isinstance(into, str):
                    continue  # unavailable in an earlier section
                if isinstance(bands, str):
                    total[method][name] = bands
                    continue
                for band, sums in bands.items():
                    into[band] = into[band] + sums if band in into else sums
    return total
