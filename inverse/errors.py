"""Errors of the estimators and metrics; each is a ValueError."""

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ['EstimatorError', 'MetricsError', 'measured_pair', 'require_positive']


class EstimatorError(ValueError):
    """An estimator was configured or fed wrongly."""


class MetricsError(ValueError):
    """Truth and estimate cannot be compared (too short, misaligned, non-finite)."""


def require_positive(obj: object, *names: str) -> None:
    """Raise EstimatorError unless every attribute ``names`` of ``obj`` is finite and > 0."""
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise EstimatorError(f'{name} must be a finite number > 0, got {value!r}')


def measured_pair(
    lateral_m: ArrayLike, yaw_rad: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A smoother's measured y [m] and ψ [rad] as float arrays, refused unless both are 1-D,
    of equal length >= 2 and finite."""
    y = np.asarray(lateral_m, dtype=np.float64)
    psi = np.asarray(yaw_rad, dtype=np.float64)
    if y.ndim != 1 or y.shape != psi.shape or y.size < 2:
        raise EstimatorError(
            f'lateral_m and yaw_rad must be 1-D of equal length >= 2, got {y.shape}, {psi.shape}'
        )
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(psi))):
        raise EstimatorError('lateral_m and yaw_rad must be finite')
    return y, psi
