"""Measures of a lateral oscillation from a time history: limit-cycle amplitude and frequency,
decay rate and frequency of a transient.

Both work on any sampled signal (a state of the project's runs or a column of a peer's output), so
the same numbers are taken from both codes. Frequency: the mean period between upward zero
crossings of the signal less its mean, crossings located by linear interpolation. Decay: the
successive positive peaks p_k at t_k (local maxima of the signal less its final mean, refined by
a parabola through the three samples) fitted by least squares as ln p_k = ln p_0 + σ t_k; σ < 0 is
a decaying motion (the rate of the least damped mode once the faster ones have died out).
"""

import math

import numpy as np
from numpy.typing import NDArray

from sim_core.errors import ParameterError

__all__ = ['cycle_amplitude_frequency', 'decay_rate_frequency', 'zero_crossing_frequency']

Array = NDArray[np.float64]


def _check(t_s: Array, y: Array) -> tuple[Array, Array]:
    t = np.asarray(t_s, dtype=np.float64)
    v = np.asarray(y, dtype=np.float64)
    if t.ndim != 1 or t.shape != v.shape or t.size < 5:
        raise ParameterError(f't_s and y must be 1-D of one length >= 5, got {t.shape}, {v.shape}')
    if np.any(np.diff(t) <= 0.0) or not np.all(np.isfinite(v)):
        raise ParameterError('t_s must increase and y must be finite')
    return t, v


def zero_crossing_frequency(t_s: Array, y: Array) -> float:
    """Mean frequency [Hz] from the upward zero crossings of y - mean(y); nan below 2 periods."""
    t, v = _check(t_s, y)
    v = v - v.mean()
    k = np.flatnonzero((v[:-1] < 0.0) & (v[1:] >= 0.0))
    if k.size < 3:
        return math.nan
    crossings = t[k] - v[k] * (t[k + 1] - t[k]) / (v[k + 1] - v[k])
    return float((crossings.size - 1) / (crossings[-1] - crossings[0]))


def cycle_amplitude_frequency(t_s: Array, y: Array) -> tuple[float, float]:
    """(amplitude (max - min)/2, frequency [Hz]) of a settled periodic motion."""
    t, v = _check(t_s, y)
    return 0.5 * float(v.max() - v.min()), zero_crossing_frequency(t, v)


def decay_rate_frequency(t_s: Array, y: Array, floor: float = 0.0) -> tuple[float, float]:
    """(σ [1/s], frequency [Hz]) of a decaying oscillation (module docstring).

    Peaks below ``floor`` (e.g. the integration noise) are ignored; nan if fewer than 3 peaks.
    """
    t, v = _check(t_s, y)
    v = v - v[-max(v.size // 10, 1) :].mean()
    k = 1 + np.flatnonzero((v[1:-1] > v[:-2]) & (v[1:-1] >= v[2:]) & (v[1:-1] > floor))
    if k.size < 3:
        return math.nan, zero_crossing_frequency(t, v)
    left, mid, right = v[k - 1], v[k], v[k + 1]
    shift = 0.5 * (left - right) / (left - 2.0 * mid + right)  # < 0 curvature at a maximum
    peak = mid - 0.25 * (left - right) * shift
    dt = t[k + 1] - t[k]
    time = t[k] + shift * dt
    slope = np.polyfit(time, np.log(peak), 1)[0]
    return float(slope), zero_crossing_frequency(t, v)
