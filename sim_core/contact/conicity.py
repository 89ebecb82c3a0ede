"""Equivalent conicity tan γe(ŷ) from a rolling-radius difference Δr(y), by the EN 15302 method.

The wheelset's kinematic (Klingel) oscillation between the turning points y1 < y0 < y2 has
wavelength

    λ = 2 ∫_{y1}^{y2} dy / ψ(y),    ψ² = (S(y2) - S(y)) / (e r0),    S(y) = ∫_{y0}^{y} Δr dy,

with y0 the zero of Δr, S(y1) = S(y2) and y2 - y1 = 2ŷ; the equivalent conicity is the cone that
gives the same wavelength, tan γe = (2π/λ)² e r0 (independent of e r0). The substitution
y = y1 + (y2 - y1)(1 - cos t)/2 removes the inverse-square-root singularities at the turning
points, so Gauss–Legendre quadrature in t is exact there (no trapezoid across a singularity).
Δr is interpolated linearly between the tabulated points, S integrated exactly.

References: EN 15302:2008+A1:2010; REFERENCE.md §6; Meijaard (2016), seed 000.
"""

import math
from functools import cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim_core.errors import ConicityError

__all__ = ['equivalent_conicity', 'kinematic_wavelength']

Array = NDArray[np.float64]

_GAUSS_NODES = 256


class _Primitive:
    """S(y) = ∫_{y0}^{y} Δr for a piecewise-linear Δr table (exact, vectorised)."""

    def __init__(self, y: Array, dr: Array) -> None:
        self.y, self.dr = y, dr
        self.slope = np.diff(dr) / np.diff(y)
        self.cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (dr[1:] + dr[:-1]) * np.diff(y))])
        self.y0 = self._zero()
        self.offset = float(self._from_start(np.array([self.y0]))[0])

    def _zero(self) -> float:
        sign = np.sign(self.dr)
        zero = np.flatnonzero(sign == 0.0)
        up = np.flatnonzero((sign[:-1] < 0.0) & (sign[1:] > 0.0))
        candidates = [float(self.y[k] - self.dr[k] / self.slope[k]) for k in up]
        if zero.size:  # a flat zero run counts by its centre
            runs = np.split(zero, np.flatnonzero(np.diff(zero) > 1) + 1)
            candidates += [0.5 * float(self.y[run[0]] + self.y[run[-1]]) for run in runs]
        if not candidates:
            raise ConicityError(
                f'delta_r_m has no zero crossing from negative to positive in '
                f'{self.y[0]:.6g}..{self.y[-1]:.6g} m (Δr must grow with y, y > 0 to the left)'
            )
        return min(candidates, key=abs)

    def _from_start(self, y: Array) -> Array:
        """∫ Δr from the first table point to y."""
        k = np.clip(np.searchsorted(self.y, y, side='right') - 1, 0, self.y.size - 2)
        h = y - self.y[k]
        return np.asarray(self.cumulative[k] + h * (self.dr[k] + 0.5 * self.slope[k] * h))

    def __call__(self, y: Array) -> Array:
        return self._from_start(y) - self.offset


def _validate(y_m: ArrayLike, delta_r_m: ArrayLike) -> tuple[Array, Array]:
    y = np.asarray(y_m, dtype=np.float64)
    dr = np.asarray(delta_r_m, dtype=np.float64)
    if y.ndim != 1 or y.shape != dr.shape or y.size < 3:
        raise ConicityError(
            f'y_m and delta_r_m must be 1-D of equal length >= 3, got {y.shape} and {dr.shape}'
        )
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(dr))):
        raise ConicityError('y_m and delta_r_m must be finite everywhere')
    if np.any(np.diff(y) <= 0.0):
        raise ConicityError('y_m must be strictly increasing')
    if np.max(np.abs(y)) > 0.1 or np.max(np.abs(dr)) > 0.1:
        raise ConicityError(
            f'y_m and delta_r_m must be in metres (|values| < 0.1 m), got up to '
            f'{np.max(np.abs(y)):.4g} and {np.max(np.abs(dr)):.4g} (a table in mm?)'
        )
    return y, dr


@cache
def _gauss_on_zero_pi(nodes: int) -> tuple[Array, Array]:
    """Gauss–Legendre nodes and weights on [0, π] (computed once per node count)."""
    t, w = np.polynomial.legendre.leggauss(nodes)
    t, w = 0.5 * math.pi * (t + 1.0), 0.5 * math.pi * w
    t.flags.writeable = False
    w.flags.writeable = False
    return t, w


def _wavelength_factor(primitive: _Primitive, amplitude: Array, nodes: int) -> Array:
    """λ / sqrt(e r0) = 2 ∫ dy / sqrt(S(y2) - S(y)) for amplitudes ŷ (k,) [m]; inf if Δr ≡ 0."""
    y0, y = primitive.y0, primitive.y
    span = 2.0 * amplitude
    low = np.maximum(y0 - span, y[0])
    high = np.minimum(y0, y[-1] - span)
    bad = np.flatnonzero(low > high)
    if bad.size == 0:
        g_low = primitive(low + span) - primitive(low)
        g_high = primitive(high + span) - primitive(high)
        bad = np.flatnonzero((g_low > 0.0) | (g_high < 0.0))
    if bad.size:
        raise ConicityError(
            f'amplitude {float(amplitude[bad[0]])!r} m is beyond the Δr table '
            f'{y[0]:.6g}..{y[-1]:.6g} m: no turning points y1 < {y0:.6g} < y2 with '
            f'S(y1) = S(y2) inside it'
        )
    # Bisection on S(y1 + 2ŷ) - S(y1), increasing in y1: 60 halvings reach rounding.
    for _ in range(60):
        mid = 0.5 * (low + high)
        up = primitive(mid + span) - primitive(mid) > 0.0
        high = np.where(up, mid, high)
        low = np.where(up, low, mid)
    y1 = 0.5 * (low + high)
    y2 = y1 + span
    t, w = _gauss_on_zero_pi(nodes)
    yt = y1[:, None] + span[:, None] * 0.5 * (1.0 - np.cos(t))[None, :]
    depth = primitive(y2)[:, None] - primitive(yt)
    integrand = span[:, None] * 0.5 * np.sin(t)[None, :] / np.sqrt(np.maximum(depth, 1e-300))
    factor = 2.0 * integrand @ w
    flat = (primitive(y2) == 0.0) & (primitive(y1) == 0.0)
    return np.where(flat, np.inf, factor)


def kinematic_wavelength(
    y_m: ArrayLike,
    delta_r_m: ArrayLike,
    amplitude_m: ArrayLike,
    *,
    r0_m: float = 0.46,
    contact_half_distance_m: float = 0.75,
    nodes: int = _GAUSS_NODES,
) -> Array:
    """Wavelength λ [m] of the kinematic oscillation of amplitude ŷ (same method, see module).

    Parameters
    ----------
    y_m : array_like, shape (n,)
        Lateral displacements [m], increasing (y > 0 to the left).
    delta_r_m : array_like, shape (n,)
        Δr = r_left - r_right [m] at ``y_m``, increasing through its zero.
    amplitude_m : array_like, shape (k,) or scalar
        Amplitudes ŷ [m], > 0.
    r0_m, contact_half_distance_m : float
        Nominal rolling radius r0 and half the contact-point distance e [m].

    Returns
    -------
    ndarray, shape of ``amplitude_m``
        λ [m]; inf where Δr vanishes over the whole oscillation.
    """
    y, dr = _validate(y_m, delta_r_m)
    for name, value in (('r0_m', r0_m), ('contact_half_distance_m', contact_half_distance_m)):
        if not (math.isfinite(value) and 0.1 < value < 2.0):
            raise ConicityError(f'{name} must be between 0.1 and 2 m, got {value!r}')
    if not isinstance(nodes, int) or nodes < 8:
        raise ConicityError(f'nodes must be an integer >= 8, got {nodes!r}')
    amplitudes = np.asarray(amplitude_m, dtype=np.float64)
    if not (np.all(np.isfinite(amplitudes)) and np.all(amplitudes > 0.0)):
        raise ConicityError(f'amplitude_m must be finite and > 0, got {amplitude_m!r}')
    primitive = _Primitive(y, dr)
    factor = _wavelength_factor(primitive, amplitudes.ravel(), nodes)
    scale = math.sqrt(contact_half_distance_m * r0_m)
    return np.asarray(factor.reshape(amplitudes.shape) * scale, dtype=np.float64)


def equivalent_conicity(
    y_m: ArrayLike,
    delta_r_m: ArrayLike,
    amplitude_m: ArrayLike,
    *,
    r0_m: float = 0.46,
    contact_half_distance_m: float = 0.75,
    nodes: int = _GAUSS_NODES,
) -> Array:
    """Equivalent conicity tan γe = (2π/λ)² e r0 at the amplitudes ``amplitude_m`` (EN 15302).

    Arguments as for :func:`kinematic_wavelength`; the result does not depend on ``r0_m`` and
    ``contact_half_distance_m``. A cone of conicity γ (Δr = 2γy) gives tan γe = γ exactly.

    Raises
    ------
    ConicityError
        Input not in metres or not increasing, Δr without a zero crossing, or an amplitude whose
        turning points lie outside the table.
    """
    wavelength = kinematic_wavelength(
        y_m,
        delta_r_m,
        amplitude_m,
        r0_m=r0_m,
        contact_half_distance_m=contact_half_distance_m,
        nodes=nodes,
    )
    return np.asarray(
        (2.0 * math.pi / wavelength) ** 2 * contact_half_distance_m * r0_m, dtype=np.float64
    )
