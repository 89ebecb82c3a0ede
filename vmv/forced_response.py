"""The leading wheelset's response to a sinusoidal forcing, as a report gives it."""

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim_core.analysis.response import classify_response

__all__ = ['forced_response']


def forced_response(
    forcing: tuple[str, float, float] | None,
    wheelset: NDArray[np.float64],
    alignment: NDArray[np.float64],
    left: NDArray[np.float64],
    spacing_m: float,
) -> dict[str, Any]:
    """The leading wheelset's response to a sinusoidal forcing (sim_core.analysis.response), after the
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
