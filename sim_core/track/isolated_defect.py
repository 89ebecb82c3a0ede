"""Isolated track defects and the superposition of tracks (e.g. a random track plus a defect).

An :class:`IsolatedDefect` is a single bump of length L centred at s_c in one component:

* ``'cosine'``: d(s) = A (1 - cos(2π (s - s_c + L/2)/L))/2, a one-signed bump of peak A;
* ``'sine'``: d(s) = A sin(2π (s - s_c + L/2)/L), one full wave (an S-shaped kink, zero mean),

and zero outside |s - s_c| < L/2. The component is ``'alignment'``, ``'gauge'``, ``'level'``,
or one rail: ``'left'`` (y_left = d: alignment d/2, gauge +d) or ``'right'`` (alignment d/2,
gauge -d), DESIGN.md conventions. Every class here has the interface of
:class:`~sim_core.track.sinusoidal.SinusoidalTrack` (:class:`Track`).
"""

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim_core.errors import ParameterError
from sim_core.track.sinusoidal import RailGeometry
from sim_core.validate import finite, positive

__all__ = ['DEFECT_COMPONENTS', 'IsolatedDefect', 'SuperposedTrack', 'Track']

Array = NDArray[np.float64]

DEFECT_COMPONENTS = ('alignment', 'gauge', 'level', 'left', 'right')


class Track(Protocol):
    """What the simulator needs of a track: the three components along s and a run-in window."""

    def window(self, s_m: ArrayLike) -> Array:
        """Run-in window in [0, 1]."""
        ...

    def alignment_m(self, s_m: ArrayLike) -> Array:
        """Centreline deviation [m]."""
        ...

    def gauge_m(self, s_m: ArrayLike) -> Array:
        """Gauge deviation [m]."""
        ...

    def level_m(self, s_m: ArrayLike) -> Array:
        """Longitudinal level [m]."""
        ...

    def sample(self, s_m: ArrayLike) -> RailGeometry:
        """All three at s."""
        ...


@dataclass(frozen=True, slots=True, kw_only=True)
class IsolatedDefect:
    """One cosine bump or sine wave of ``length_m`` centred at ``position_m`` (module docstring).

    ``amplitude_m`` is signed (a negative level defect is a dip) with |A| <= 0.05 m.
    """

    component: str = 'alignment'
    position_m: float = 100.0
    length_m: float = 10.0
    amplitude_m: float = 0.005
    shape: str = 'cosine'

    def __post_init__(self) -> None:
        if self.component not in DEFECT_COMPONENTS:
            raise ParameterError(
                f'component must be one of {DEFECT_COMPONENTS}, got {self.component!r}'
            )
        if self.shape not in ('cosine', 'sine'):
            raise ParameterError(f"shape must be 'cosine' or 'sine', got {self.shape!r}")
        finite('position_m', self.position_m)
        if positive('length_m', self.length_m) > 1e4:
            raise ParameterError(f'length_m must be <= 1e4 m, got {self.length_m!r}')
        if abs(finite('amplitude_m', self.amplitude_m)) > 0.05:
            raise ParameterError(
                f'|amplitude_m| must be <= 0.05 m (a defect, not a curve), got {self.amplitude_m!r}'
            )

    def window(self, s_m: ArrayLike) -> Array:
        """No run-in: ones (the defect is zero away from it anyway)."""
        return np.ones_like(np.asarray(s_m, dtype=np.float64))

    def defect_m(self, s_m: ArrayLike) -> Array:
        """The bump d(s) [m] itself, before it is assigned to a component."""
        s = np.asarray(s_m, dtype=np.float64)
        x = (s - self.position_m) / self.length_m + 0.5  # 0..1 over the defect
        inside = (x > 0.0) & (x < 1.0)
        if self.shape == 'cosine':
            wave = 0.5 * (1.0 - np.cos(2.0 * math.pi * x))
        else:
            wave = np.sin(2.0 * math.pi * x)
        return np.asarray(np.where(inside, self.amplitude_m * wave, 0.0), dtype=np.float64)

    def _part(self, s_m: ArrayLike, weights: dict[str, float]) -> Array:
        factor = weights.get(self.component, 0.0)
        if factor == 0.0:
            return np.zeros_like(np.asarray(s_m, dtype=np.float64))
        return factor * self.defect_m(s_m)

    def alignment_m(self, s_m: ArrayLike) -> Array:
        """Centreline deviation [m]."""
        return self._part(s_m, {'alignment': 1.0, 'left': 0.5, 'right': 0.5})

    def gauge_m(self, s_m: ArrayLike) -> Array:
        """Gauge deviation y_left - y_right [m]."""
        return self._part(s_m, {'gauge': 1.0, 'left': 1.0, 'right': -1.0})

    def level_m(self, s_m: ArrayLike) -> Array:
        """Longitudinal level, z up [m]."""
        return self._part(s_m, {'level': 1.0})

    def sample(self, s_m: ArrayLike) -> RailGeometry:
        """Rail geometry at distances ``s_m`` [m]."""
        return RailGeometry(
            alignment_m=self.alignment_m(s_m), gauge_m=self.gauge_m(s_m), level_m=self.level_m(s_m)
        )


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class SuperposedTrack:
    """The sum of several tracks (e.g. ``SuperposedTrack(parts=(RandomTrack(), defect))``).

    Components add; the window is the largest of the parts' windows.
    """

    parts: tuple[Track, ...]

    def __post_init__(self) -> None:
        if not isinstance(self.parts, tuple) or not self.parts:
            raise ParameterError(f'parts must be a non-empty tuple of tracks, got {self.parts!r}')
        for part in self.parts:
            if not all(hasattr(part, name) for name in ('alignment_m', 'gauge_m', 'level_m')):
                raise ParameterError(f'parts must be tracks (alignment_m, ...), got {part!r}')

    def window(self, s_m: ArrayLike) -> Array:
        """max over the parts of their run-in windows."""
        return np.asarray(np.max([part.window(s_m) for part in self.parts], axis=0))

    def alignment_m(self, s_m: ArrayLike) -> Array:
        """Sum of the parts' alignment [m]."""
        return np.asarray(np.sum([part.alignment_m(s_m) for part in self.parts], axis=0))

    def gauge_m(self, s_m: ArrayLike) -> Array:
        """Sum of the parts' gauge deviation [m]."""
        return np.asarray(np.sum([part.gauge_m(s_m) for part in self.parts], axis=0))

    def level_m(self, s_m: ArrayLike) -> Array:
        """Sum of the parts' level [m]."""
        return np.asarray(np.sum([part.level_m(s_m) for part in self.parts], axis=0))

    def sample(self, s_m: ArrayLike) -> RailGeometry:
        """Rail geometry at distances ``s_m`` [m]."""
        return RailGeometry(
            alignment_m=self.alignment_m(s_m), gauge_m=self.gauge_m(s_m), level_m=self.level_m(s_m)
        )
