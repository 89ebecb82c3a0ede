"""The measured window of the nonlinear inversion: axle measurement, candidate wavelengths, track family.

Track family over a window with reference point s_c (its centre):

    a(s) = p₀ sin κ(s - s_c) + p₁ cos κ(s - s_c),   g(s) = p₂ sin κ(s - s_c) + p₃ cos κ(s - s_c),

κ = 2π/λ, λ = p₄ (alignment a and gauge g = y_left - y_right as in
:class:`~sim_core.track.sinusoidal.SinusoidalTrack`). Linear coefficients rather than amplitude and phase keep
the family smooth at zero amplitude; the centre as reference decorrelates λ from the phases.
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar

from inverse.nonlinear_verdict import InversionError
from sim_core.track.sinusoidal import SinusoidalTrack

__all__ = [
    'COMPONENTS',
    'AxleMeasurement',
    'candidate_wavelengths',
    'parameter_names',
    'positive_number',
    'sinusoid_fit',
    'window_parameters',
]

Array = NDArray[np.float64]

#: What the family can hold, in parameter order.
COMPONENTS = ('alignment', 'gauge')


def positive_number(name: str, value: float) -> float:
    """``value`` as float if it is a finite real number > 0, else InversionError naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InversionError(f'{name} must be a finite number > 0, got {value!r}')
    if not (math.isfinite(value) and value > 0):
        raise InversionError(f'{name} must be a finite number > 0, got {value!r}')
    return float(value)


def parameter_names(components: tuple[str, ...]) -> tuple[str, ...]:
    """Names in vector order: alignment_sin_m, alignment_cos_m, gauge_sin_m, ..., wavelength_m."""
    return (*(f'{c}_{part}_m' for c in components for part in ('sin', 'cos')), 'wavelength_m')


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class AxleMeasurement:
    """Measured absolute y [m] and ψ [rad] of the leading wheelset at s_m (n,) on a uniform grid.

    ``lateral_std_m`` and ``yaw_std_rad`` are the std of the sensor's white noise (known).
    """

    s_m: Array
    lateral_m: Array
    yaw_rad: Array
    lateral_std_m: float
    yaw_std_rad: float
    speed_m_s: float

    def __post_init__(self) -> None:
        positive_number('speed_m_s', self.speed_m_s)
        positive_number('lateral_std_m', self.lateral_std_m)
        positive_number('yaw_std_rad', self.yaw_std_rad)
        for name in ('s_m', 'lateral_m', 'yaw_rad'):
            array = np.array(getattr(self, name), dtype=np.float64)
            if array.ndim != 1:
                raise InversionError(f'{name} must be one-dimensional, got shape {array.shape}')
            bad = np.flatnonzero(~np.isfinite(array))
            if bad.size:
                raise InversionError(
                    f'{name} must be finite, got {float(array[bad[0]])!r} at sample {bad[0]}'
                )
            array.flags.writeable = False
            object.__setattr__(self, name, array)
        if not self.s_m.shape == self.lateral_m.shape == self.yaw_rad.shape:
            raise InversionError(
                f's_m, lateral_m and yaw_rad must have one shape, got {self.s_m.shape}, '
                f'{self.lateral_m.shape}, {self.yaw_rad.shape}'
            )
        if self.s_m.size < 3:
            raise InversionError(f's_m must hold at least 3 samples, got {self.s_m.size}')
        steps = np.diff(self.s_m)
        if steps[0] <= 0 or np.max(np.abs(steps - steps[0])) > 1e-6 * steps[0]:
            raise InversionError('s_m must be uniformly spaced and increasing')

    @property
    def spacing_m(self) -> float:
        """Sample spacing [m]."""
        return float(self.s_m[1] - self.s_m[0])

    def part(self, rows: slice) -> 'AxleMeasurement':
        """The measurement restricted to ``rows``."""
        return AxleMeasurement(
            s_m=self.s_m[rows], lateral_m=self.lateral_m[rows], yaw_rad=self.yaw_rad[rows],
            lateral_std_m=self.lateral_std_m, yaw_std_rad=self.yaw_std_rad,
            speed_m_s=self.speed_m_s,
        )  # fmt: skip


def window_parameters(
    track: SinusoidalTrack, s_ref_m: float, components: tuple[str, ...] = COMPONENTS
) -> Array:
    """The parameter vector p of a sinusoidal track about ``s_ref_m`` (last entry λ [m]).

    A sin(κ s + φ) = A cos(κ s_c + φ) sin κ(s - s_c) + A sin(κ s_c + φ) cos κ(s - s_c). The
    components with non-zero amplitude must share one wavelength.
    """
    out: list[float] = []
    wavelengths = set()
    for component in components:
        amplitude = getattr(track, f'{component}_amplitude_m')
        wavelength = getattr(track, f'{component}_wavelength_m')
        phase = 2.0 * math.pi * s_ref_m / wavelength + getattr(track, f'{component}_phase_rad')
        out += [amplitude * math.cos(phase), amplitude * math.sin(phase)]
        if amplitude > 0.0:
            wavelengths.add(wavelength)
    if len(wavelengths) > 1:
        raise InversionError(
            f'track: the fitted components must share one wavelength, got {sorted(wavelengths)}'
        )
    any_wavelength = getattr(track, f'{components[0]}_wavelength_m')
    return np.array([*out, wavelengths.pop() if wavelengths else any_wavelength])


def sinusoid_fit(
    s: Array, channels: list[tuple[Array, float]], wavelength_m: float
) -> tuple[float, Array]:
    """(Σ ‖x - fit‖²/σ² over the channels, [sin, cos] of the first) for x ≈ c + [sin, cos] κ s."""
    kappa = 2.0 * math.pi / wavelength_m
    basis = np.column_stack([np.ones_like(s), np.sin(kappa * s), np.cos(kappa * s)])
    total, first = 0.0, np.zeros(2)
    for index, (x, sigma) in enumerate(channels):
        coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
        total += float(np.sum((x - basis @ coef) ** 2)) / sigma**2
        if index == 0:
            first = coef[1:]
    return total, first


def candidate_wavelengths(
    measurement: AxleMeasurement, false_alarm: float = 0.01
) -> tuple[float, ...]:
    """λ* of the strongest significant line of y and ψ, then λ*/2 and 2λ* (empty if no line).

    Under noise alone the normalised periodogram Z(f) = I_y(f)/σ_y² + I_ψ(f)/σ_ψ²,
    I(f) = |Σ_k x_k e^{-2πi f s_k}|²/n, is Gamma(2, 1) distributed at each frequency, so a line is
    significant if its peak exceeds the Gamma(2, 1) quantile at 1 - false_alarm/K (Bonferroni
    over the K = n/2 independent bins). λ* is refined by minimising the residual of the best
    sinusoid fit to both channels (variable projection). Wavelengths between four samples and
    half the window (two cycles) are kept.
    """
    from scipy.stats import gamma  # slow to import; only the search needs it

    m = measurement
    s = m.s_m - m.s_m[0]
    n = s.size
    length = n * m.spacing_m
    channels = [
        (m.lateral_m - m.lateral_m.mean(), m.lateral_std_m),
        (m.yaw_rad - m.yaw_rad.mean(), m.yaw_std_rad),
    ]
    n_fft = 16 * n
    freq = np.fft.rfftfreq(n_fft, m.spacing_m)  # cycles per metre
    z = np.zeros(freq.size)
    for x, sigma in channels:
        z += np.abs(np.fft.rfft(x, n_fft)) ** 2 / n / sigma**2
    band = np.flatnonzero((freq >= 2.0 / length) & (freq <= 1.0 / (4.0 * m.spacing_m)))
    if band.size == 0:
        return ()
    k = int(band[np.argmax(z[band])])
    if z[k] <= gamma.isf(false_alarm / max(n // 2, 1), 2.0):
        return ()
    df = float(freq[1])
    refined = minimize_scalar(
        lambda f: sinusoid_fit(s, channels, 1.0 / f)[0],
        bounds=(max(freq[k] - 2 * df, 0.5 / length), freq[k] + 2 * df),
        method='bounded',
        options={'xatol': 1e-7 * freq[k]},
    )
    best = 1.0 / float(refined.x)
    return tuple(w for w in (best, best / 2.0, 2.0 * best) if 4 * m.spacing_m <= w <= length / 2)
