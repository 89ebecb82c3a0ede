"""Errors of the wheel-rim and corrugation models (seed 001); each is a ValueError.

The small ``check_*`` helpers validate scalar input at the door of the rim modules with messages
that name the argument, the expectation and the value.
"""

import math

__all__ = [
    'CorrugationError',
    'MovingLoadError',
    'RimError',
    'RimParameterError',
    'RimStabilityError',
    'check_finite',
    'check_non_negative',
    'check_positive',
    'check_softening',
]


class RimError(ValueError):
    """Base class of every error raised by the rim and corrugation models."""


class RimParameterError(RimError):
    """A rim, load or corrugation parameter is of the wrong type, non-finite or non-physical."""


class RimStabilityError(RimError):
    """The compressed (or strongly curved) rim has no stable, bounded or unique solution."""


class MovingLoadError(RimError):
    """The moving-load problem has no bounded steady state (a resonance without damping)."""


class CorrugationError(RimError):
    """The wheel-on-corrugation problem is ill-posed for the given geometry or sampling."""


def check_finite(name: str, value: float) -> float:
    """Return ``value`` as float if it is a finite real number, else raise RimParameterError."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RimParameterError(f'{name} must be a real number, got {value!r}')
    if not math.isfinite(value):
        raise RimParameterError(f'{name} must be finite, got {value!r}')
    return float(value)


def check_positive(name: str, value: float, *, allow_inf: bool = False) -> float:
    """Return ``value`` if it is > 0 (and finite unless ``allow_inf``), else raise."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RimParameterError(f'{name} must be a real number, got {value!r}')
    if allow_inf and value == math.inf:
        return math.inf
    if check_finite(name, value) <= 0.0:
        raise RimParameterError(f'{name} must be > 0, got {value!r}')
    return float(value)


def check_non_negative(name: str, value: float) -> float:
    """Return ``value`` if it is finite and >= 0, else raise RimParameterError."""
    if check_finite(name, value) < 0.0:
        raise RimParameterError(f'{name} must be >= 0, got {value!r}')
    return float(value)


def check_softening(softening: float) -> float:
    """Return e = 1/R_B² − N_B if finite and < 1, else raise RimStabilityError (buckling)."""
    e = check_finite('softening', softening)
    if e >= 1.0:
        raise RimStabilityError(f'softening 1/R_B² − N_B must be < 1 (buckling), got {e!r}')
    return e
