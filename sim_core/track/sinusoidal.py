"""Lateral track irregularities on tangent track: sinusoidal alignment and gauge.

Rails (DESIGN.md, REFERENCE.md §7): ``y_left = alignment + gauge/2``, ``y_right = alignment -
gauge/2``, lateral deviations of each rail's gauge point from its design position, y to the left.
"""

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim_core.errors import ParameterError
from sim_core.validate import finite, non_negative, positive

__all__ = ['RailGeometry', 'SinusoidalTrack', 'TrackModel']


@dataclass(frozen=True, slots=True, kw_only=True)
class RailGeometry:
    """Lateral rail geometry sampled along s, each array of shape (n,) in metres.

    ``left_m`` and ``right_m``, the lateral deviations of each rail's gauge point, are computed
    once from alignment and gauge (read sample by sample by the publishers).
    """

    alignment_m: NDArray[np.float64]
    gauge_m: NDArray[np.float64]
    level_m: NDArray[np.float64]
    left_m: NDArray[np.float64] = field(init=False)
    right_m: NDArray[np.float64] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'left_m', self.alignment_m + 0.5 * self.gauge_m)
        object.__setattr__(self, 'right_m', self.alignment_m - 0.5 * self.gauge_m)


class TrackModel(Protocol):
    """What a vehicle runs over: rail geometry at any distance, and its run-in length."""

    @property
    def run_in_m(self) -> float: ...

    def sample(self, s_m: ArrayLike) -> RailGeometry: ...

    def level_m(self, s_m: ArrayLike) -> NDArray[np.float64]: ...


@dataclass(frozen=True, slots=True, kw_only=True)
class SinusoidalTrack:
    """Sinusoidal centreline (alignment), gauge and longitudinal-level irregularities, smooth run-in.

    alignment(s) = w(s) A_a sin(2π s/λ_a + φ_a), gauge(s) = w(s) A_g sin(2π s/λ_g + φ_g), where the
    run-in window w rises from 0 to 1 as (1 - cos(π s/L))/2 over the first L = ``run_in_m`` metres,
    so that the vehicle starts centred on a straight track and no start-up transient is excited.
    The longitudinal level (vertical, z up) follows the same form with its own λ, A, φ.
    A zero amplitude switches a component off.
    """

    alignment_wavelength_m: float = 20.0
    alignment_amplitude_m: float = 0.002
    alignment_phase_rad: float = 0.0
    gauge_wavelength_m: float = 10.0
    gauge_amplitude_m: float = 0.0
    gauge_phase_rad: float = 0.0
    level_wavelength_m: float = 15.0
    level_amplitude_m: float = 0.0
    level_phase_rad: float = 0.0
    run_in_m: float = 40.0

    def __post_init__(self) -> None:
        positive('alignment_wavelength_m', self.alignment_wavelength_m)
        non_negative('alignment_amplitude_m', self.alignment_amplitude_m)
        finite('alignment_phase_rad', self.alignment_phase_rad)
        positive('gauge_wavelength_m', self.gauge_wavelength_m)
        non_negative('gauge_amplitude_m', self.gauge_amplitude_m)
        finite('gauge_phase_rad', self.gauge_phase_rad)
        positive('level_wavelength_m', self.level_wavelength_m)
        non_negative('level_amplitude_m', self.level_amplitude_m)
        finite('level_phase_rad', self.level_phase_rad)
        non_negative('run_in_m', self.run_in_m)
        if max(self.alignment_amplitude_m, self.gauge_amplitude_m, self.level_amplitude_m) > 0.05:
            raise ParameterError(
                'irregularity amplitudes must be <= 0.05 m (a lateral defect, not a curve), got '
                f'alignment {self.alignment_amplitude_m!r}, gauge {self.gauge_amplitude_m!r}, '
                f'level {self.level_amplitude_m!r}'
            )

    def forcing(self) -> tuple[str, float, float] | None:
        """Seed 002's forcing of this track: ('alignment' | 'gauge', wavelength [m], amplitude
        [m]), the alignment if it has one; None for a track without either."""
        if self.alignment_amplitude_m > 0:
            return 'alignment', self.alignment_wavelength_m, self.alignment_amplitude_m
        if self.gauge_amplitude_m > 0:
            return 'gauge', self.gauge_wavelength_m, self.gauge_amplitude_m
        return None

    def window(self, s_m: ArrayLike) -> NDArray[np.float64]:
        """Run-in window w(s) in [0, 1], shape of ``s_m``."""
        s = np.asarray(s_m, dtype=np.float64)
        if self.run_in_m == 0.0:
            return np.ones_like(s)
        ramp = 0.5 * (1.0 - np.cos(math.pi * np.clip(s / self.run_in_m, 0.0, 1.0)))
        return np.asarray(ramp, dtype=np.float64)

    def _wave(
        self, s_m: ArrayLike, wavelength_m: float, amplitude_m: float, phase_rad: float
    ) -> NDArray[np.float64]:
        s = np.asarray(s_m, dtype=np.float64)
        wave = np.sin(2.0 * math.pi * s / wavelength_m + phase_rad)
        return np.asarray(self.window(s) * amplitude_m * wave, dtype=np.float64)

    def alignment_m(self, s_m: ArrayLike) -> NDArray[np.float64]:
        """Centreline deviation (y_left + y_right)/2 [m] at distances ``s_m`` [m]."""
        return self._wave(
            s_m, self.alignment_wavelength_m, self.alignment_amplitude_m, self.alignment_phase_rad
        )

    def gauge_m(self, s_m: ArrayLike) -> NDArray[np.float64]:
        """Gauge deviation y_left - y_right [m] at distances ``s_m`` [m]."""
        return self._wave(
            s_m, self.gauge_wavelength_m, self.gauge_amplitude_m, self.gauge_phase_rad
        )

    def level_m(self, s_m: ArrayLike) -> NDArray[np.float64]:
        """Longitudinal level, the mean vertical deviation of both rails, z up [m]."""
        return self._wave(
            s_m, self.level_wavelength_m, self.level_amplitude_m, self.level_phase_rad
        )

    def sample(self, s_m: ArrayLike) -> RailGeometry:
        """Rail geometry at distances ``s_m`` [m]."""
        return RailGeometry(
            alignment_m=self.alignment_m(s_m), gauge_m=self.gauge_m(s_m), level_m=self.level_m(s_m)
        )
