"""Kinematic (Klingel) inversion and the raw baseline, streaming and batch.

A wheelset rolling without slip on conical wheels obeys dy/ds = ψ and
dψ/ds = -γ (y - y_c)/(b r0) (Klingel; Meijaard 2016, seed 000, eqs. 16-19 for γ_eq), so the track
centreline follows from the measured absolute lateral displacement y_w and yaw ψ as

    y_c = y_w + (b r0/γ) dψ/ds                                   (REFERENCE.md §8)

Both terms are low-passed by the same linear-phase FIR (wavelengths shorter than the pass
wavelength, where the derivative only amplifies noise, are removed); the estimate is exact for a
kinematic wheelset and fails where creep and suspension forces make the wheelset deviate from the
kinematic motion. The raw baseline, what a naive in-service measurement assumes, is y_c = y_w.
Neither method sees gauge: a symmetric gauge change produces no first-order force on a conical
wheelset, so the gauge estimate is reported as not observable (NaN), never as zero.

*Amplitude-dependent conicity.* A wheelset on worn or real profiles has no single conicity: the
equivalent conicity tan γe(ŷ) of its contact (EN 15302, sim_core/contact/conicity.py) depends on the
amplitude ŷ of its motion relative to the rails. Given that curve (:class:`ConicityCurve`), the
kinematic method takes γ at the current amplitude, estimated from the data without a first
pass: kinematically y_w - y_c = -(b r0/γ) dψ/ds, so the amplitude of the relative motion solves

    ŷ γe(ŷ) = b r0 ψ̂',    ψ̂' = √2 · RMS of the low-passed dψ/ds over the trailing ``window_m``

(√2 RMS is the amplitude of a sinusoid; for a random track it is the EN 15302-style amplitude of
an equivalent harmonic). ŷ γe(ŷ) grows with ŷ, so the equation has one root, found by linear
interpolation on the curve's grid (clamped at its ends: below its first amplitude the
smallest-amplitude conicity is used). The window trails the sample being estimated, so the
streaming form has the same delay as with a fixed conicity; over the first window the mean runs
over the samples seen so far.

Vertically both methods take the longitudinal level as the low-passed vertical displacement of
the axle: the wheel stays on the rail far below the ≈ 266 Hz contact resonance, so z_r ≈ z_w
(sim_core/vertical_wheelset.py) — the measurement principle of axle-box track recording.
"""

import math
from collections import deque
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from inverse.errors import EstimatorError, require_positive
from inverse.fir import CentredFir, LowPassDesign, apply_centred

__all__ = [
    'METHODS',
    'ConicityCurve',
    'EstimatorParams',
    'KinematicEstimator',
    'TrackEstimate',
    'adaptive_yaw_gain_m2',
    'estimate_batch',
]

Method = Literal['raw', 'kinematic']
#: Estimators of this module, with a one-line description each.
METHODS: dict[str, str] = {
    'raw': 'alignment = lateral displacement of the leading wheelset (naive in-service measurement)',
    'kinematic': 'Klingel inversion y_c = y_w + (b r0/γ) dψ/ds with the vehicle’s conicity',
}


@dataclass(frozen=True, slots=True, kw_only=True)
class EstimatorParams:
    """Configuration of the kinematic-family estimators (the estimator's model of the vehicle)."""

    method: str = 'kinematic'
    spacing_m: float = 0.25
    contact_semi_distance_m: float = 0.75
    rolling_radius_m: float = 0.425
    conicity: float = 0.15
    pass_wavelength_m: float = 3.0
    stop_wavelength_m: float = 2.0

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise EstimatorError(f'method must be one of {sorted(METHODS)}, got {self.method!r}')
        require_positive(
            self, 'spacing_m', 'contact_semi_distance_m', 'rolling_radius_m', 'conicity'
        )
        self.design()  # validates the wavelengths against the spacing

    def design(self) -> LowPassDesign:
        """The band-limiting low-pass filter of this estimator."""
        return LowPassDesign(
            spacing_m=self.spacing_m,
            pass_wavelength_m=self.pass_wavelength_m,
            stop_wavelength_m=self.stop_wavelength_m,
        )

    @property
    def yaw_gain_m2(self) -> float:
        """b r0/γ for the kinematic method, 0 for the raw one [m²]."""
        if self.method == 'raw':
            return 0.0
        return self.contact_semi_distance_m * self.rolling_radius_m / self.conicity


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class ConicityCurve:
    """Equivalent conicity tan γe at amplitudes ŷ of the wheelset relative to the rails.

    ``amplitude_m`` (k,) increasing and > 0, ``conicity`` (k,) > 0, with ŷ γe(ŷ) increasing;
    ``window_m`` the trailing window of the amplitude estimate (module docstring).
    """

    amplitude_m: NDArray[np.float64]
    conicity: NDArray[np.float64]
    window_m: float = 50.0

    def __post_init__(self) -> None:
        amplitude = np.array(self.amplitude_m, dtype=np.float64)
        conicity = np.array(self.conicity, dtype=np.float64)
        if amplitude.ndim != 1 or amplitude.shape != conicity.shape or amplitude.size < 2:
            raise EstimatorError(
                f'amplitude_m and conicity must be 1-D of equal length >= 2, got '
                f'{amplitude.shape} and {conicity.shape}'
            )
        if not (np.all(np.isfinite(amplitude)) and np.all(np.isfinite(conicity))):
            raise EstimatorError('amplitude_m and conicity must be finite')
        if amplitude[0] <= 0.0 or np.any(np.diff(amplitude) <= 0.0):
            raise EstimatorError('amplitude_m must be > 0 and strictly increasing')
        if np.any(conicity <= 0.0) or np.any(conicity > 1.0):
            raise EstimatorError('conicity must be in (0, 1]')
        if np.any(np.diff(amplitude * conicity) <= 0.0):
            raise EstimatorError(
                'amplitude_m * conicity must increase with the amplitude (one amplitude per '
                'yaw-rate amplitude)'
            )
        for array in (amplitude, conicity):
            array.flags.writeable = False
        object.__setattr__(self, 'amplitude_m', amplitude)
        object.__setattr__(self, 'conicity', conicity)
        require_positive(self, 'window_m')

    def conicity_at(
        self, b_r0_m2: float, slope_amplitude: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """γe at the amplitude ŷ solving ŷ γe(ŷ) = b r0 ψ̂' for yaw-rate amplitudes ψ̂' [rad/m]."""
        target = b_r0_m2 * np.asarray(slope_amplitude, dtype=np.float64)
        amplitude = np.interp(target, self.amplitude_m * self.conicity, self.amplitude_m)
        return np.asarray(np.interp(amplitude, self.amplitude_m, self.conicity), dtype=np.float64)

    def window_samples(self, spacing_m: float) -> int:
        """Samples in the trailing amplitude window on a grid of ``spacing_m``."""
        return max(1, round(self.window_m / spacing_m))


def adaptive_yaw_gain_m2(
    params: EstimatorParams, curve: ConicityCurve, yaw_slope: NDArray[np.float64]
) -> NDArray[np.float64]:
    """b r0/γe(ŷ) at every sample of the low-passed dψ/ds (n,) (module docstring) [m²]."""
    n_w = curve.window_samples(params.spacing_m)
    slope = np.asarray(yaw_slope, dtype=np.float64)
    cumulative = np.cumsum(slope * slope)
    before = np.concatenate(
        [np.zeros(min(n_w, slope.size)), cumulative[: max(slope.size - n_w, 0)]]
    )
    count = np.minimum(np.arange(1, slope.size + 1), n_w)
    mean_square = np.maximum(cumulative - before, 0.0) / count
    b_r0 = params.contact_semi_distance_m * params.rolling_radius_m
    return b_r0 / curve.conicity_at(b_r0, np.sqrt(2.0 * mean_square))


@dataclass(frozen=True, slots=True, kw_only=True)
class TrackEstimate:
    """Estimate of the rail geometry at the sample with stamp ``stamp_ns`` (NaN: not observable)."""

    stamp_ns: int
    s_m: float
    alignment_m: float
    level_m: float
    gauge_m: float = math.nan


def estimate_batch(
    params: EstimatorParams,
    lateral_m: NDArray[np.float64],
    yaw_rad: NDArray[np.float64],
    vertical_m: NDArray[np.float64],
    curve: ConicityCurve | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Alignment and level estimates [m], each (n,), from measured y_w, ψ, z_w (n,) on the grid.

    With a ``curve`` the kinematic method takes γ at the estimated amplitude (module docstring);
    the raw method ignores it.
    """
    h, g = params.design().kernels()
    alignment = apply_centred(h, lateral_m)
    if params.yaw_gain_m2:
        slope = apply_centred(g, yaw_rad)
        if curve is None:
            alignment = alignment + params.yaw_gain_m2 * slope
        else:
            alignment = alignment + adaptive_yaw_gain_m2(params, curve, slope) * slope
    return alignment, apply_centred(h, vertical_m)


class KinematicEstimator:
    """Streaming form of :func:`estimate_batch` (identical output, delayed by the filter).

    Feed the samples in order with :meth:`push`; each call returns the estimates it completes,
    stamped with the stamp and distance of the sample they belong to. :meth:`flush` completes
    the last ones at the end of the run. With a ``curve`` the conicity follows the amplitude
    (as :func:`estimate_batch` with the same curve).
    """

    def __init__(self, params: EstimatorParams, curve: ConicityCurve | None = None) -> None:
        self.params = params
        self.curve = curve if params.yaw_gain_m2 else None
        self._b_r0 = params.contact_semi_distance_m * params.rolling_radius_m
        self._n_window = curve.window_samples(params.spacing_m) if curve is not None else 1
        self._cumulative: deque[float] = deque([0.0], maxlen=self._n_window + 1)
        self._seen = 0
        h, g = params.design().kernels()
        self._lateral = CentredFir(h)
        self._yaw = CentredFir(g)
        self._vertical = CentredFir(h)
        self._pending: deque[tuple[int, float]] = deque()
        self._last_stamp_ns: int | None = None

    @property
    def delay_m(self) -> float:
        """Distance by which the estimate trails the measurement [m]."""
        return self._lateral.delay * self.params.spacing_m

    def push(
        self, stamp_ns: int, s_m: float, lateral_m: float, yaw_rad: float, vertical_m: float
    ) -> list[TrackEstimate]:
        """Add one measured sample; samples must come in increasing stamp order."""
        if self._last_stamp_ns is not None and stamp_ns <= self._last_stamp_ns:
            raise EstimatorError(
                f'samples must arrive in increasing stamp order, got {stamp_ns} after '
                f'{self._last_stamp_ns}'
            )
        if not all(math.isfinite(v) for v in (lateral_m, yaw_rad, vertical_m, s_m)):
            raise EstimatorError(f'non-finite sample at stamp {stamp_ns}')
        self._last_stamp_ns = stamp_ns
        self._pending.append((stamp_ns, s_m))
        return self._combine(
            self._lateral.push(lateral_m), self._yaw.push(yaw_rad), self._vertical.push(vertical_m)
        )

    def flush(self) -> list[TrackEstimate]:
        """Estimates of the samples still inside the filter window."""
        return self._combine(self._lateral.flush(), self._yaw.flush(), self._vertical.flush())

    def _combine(
        self, lateral: list[float], yaw: list[float], vertical: list[float]
    ) -> list[TrackEstimate]:
        out = []
        for y_f, dpsi, z_f in zip(lateral, yaw, vertical, strict=True):
            stamp_ns, s_m = self._pending.popleft()
            alignment = y_f + self._yaw_gain(dpsi) * dpsi
            out.append(
                TrackEstimate(stamp_ns=stamp_ns, s_m=s_m, alignment_m=alignment, level_m=z_f)
            )
        return out

    def _yaw_gain(self, dpsi: float) -> float:
        """b r0/γ: fixed, or at the amplitude of the trailing window (:func:`adaptive_yaw_gain_m2`)."""
        if self.curve is None:
            return self.params.yaw_gain_m2
        self._seen += 1
        total = float(np.float64(self._cumulative[-1]) + np.float64(dpsi) * np.float64(dpsi))
        self._cumulative.append(total)
        before = self._cumulative[0] if self._seen >= self._n_window else 0.0
        mean_square = max(total - before, 0.0) / min(self._seen, self._n_window)
        gamma = self.curve.conicity_at(self._b_r0, np.array([math.sqrt(2.0 * mean_square)]))
        return self._b_r0 / float(gamma[0])
