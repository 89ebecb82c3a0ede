"""Random track irregularities synthesised from the spectra of :mod:`sim_core.track.spectra`.

**Sum of cosines** (REFERENCE.md §7): between the wavenumbers Ω_min = 2π/λ_max and
Ω_max = 2π/λ_min, K log-spaced bins of widths ΔΩ_k each get one cosine

    y(s) = Σ_k a_k cos(Ω_k s + φ_k),    a_k = √(2 S(Ω_k) ΔΩ_k),

with Ω_k uniform inside its bin (jitter: no common period, and E[a_k²/2] = ∫_bin S dΩ exactly)
and φ_k uniform on [0, 2π). The variance Σ a_k²/2 → ∫ S dΩ (each cosine has mean square a²/2:
dropping the 2 under the root is the common √2 error). The components are drawn once from
``np.random.default_rng(seed)`` and the sum is evaluated at the requested s, so a track is
deterministic for its seed and independent of the sampling grid.

**Filtered white noise** (German alignment and level only): y'' + (Ω_r + Ω_c) y' + Ω_r Ω_c y =
√(π A) Ω_c w(s), E[w(s) w(s + ξ)] = δ(ξ), discretised exactly on a uniform grid (van Loan) and
started from its stationary covariance; this one is grid dependent by nature.

Rails: y_left = alignment + gauge/2, y_right = alignment - gauge/2 (DESIGN.md).
"""

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import cholesky, expm, solve_continuous_lyapunov

from sim_core.errors import ParameterError
from sim_core.track.sinusoidal import RailGeometry
from sim_core.track.spectra import COMPONENTS, TrackSpectrum
from sim_core.validate import non_negative, positive

__all__ = ['CosineSum', 'RandomTrack', 'filtered_white_noise', 'run_in_window']

Array = NDArray[np.float64]

_CHUNK = 2_000_000  # samples × components evaluated at once (memory bound)
_BLOCK = 256  # samples per block of the uniform-grid evaluation
_BLOCKS_PER_PRODUCT = 256


def run_in_window(s_m: ArrayLike, run_in_m: float) -> Array:
    """w(s) = (1 - cos(π s/L))/2 on [0, L], 1 beyond, 0 before: the run-in of SinusoidalTrack."""
    s = np.asarray(s_m, dtype=np.float64)
    if run_in_m == 0.0:
        return np.ones_like(s)
    return np.asarray(0.5 * (1.0 - np.cos(math.pi * np.clip(s / run_in_m, 0.0, 1.0))))


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class CosineSum:
    """y(s) = Σ a_k cos(Ω_k s + φ_k); arrays of shape (K,) [rad/m], [m], [rad]."""

    omega_rad_m: Array
    amplitude_m: Array
    phase_rad: Array

    @classmethod
    def from_spectrum(
        cls,
        spectrum: TrackSpectrum,
        *,
        omega_min_rad_m: float,
        omega_max_rad_m: float,
        components: int,
        rng: np.random.Generator,
        scale: float = 1.0,
    ) -> 'CosineSum':
        """Draw K jittered log-spaced components of ``spectrum`` (see the module docstring)."""
        edges = np.geomspace(omega_min_rad_m, omega_max_rad_m, components + 1)
        width = np.diff(edges)
        omega = edges[:-1] + rng.uniform(0.0, 1.0, components) * width
        phase = rng.uniform(0.0, 2.0 * math.pi, components)
        amplitude = scale * np.sqrt(2.0 * spectrum.psd(omega) * width)
        for array in (omega, amplitude, phase):
            array.flags.writeable = False
        return cls(omega_rad_m=omega, amplitude_m=amplitude, phase_rad=phase)

    @property
    def variance_m2(self) -> float:
        """Σ a_k²/2: the mean square of the sum over a long record [m²]."""
        return float(0.5 * np.sum(self.amplitude_m**2))

    def __call__(self, s_m: ArrayLike) -> Array:
        """y at the distances ``s_m`` [m] (any shape and spacing)."""
        s = np.asarray(s_m, dtype=np.float64)
        flat = s.ravel()
        if flat.size >= 2 * _BLOCK and _uniform(flat):
            return self._uniform(flat).reshape(s.shape)
        out = np.empty_like(flat)
        step = max(1, _CHUNK // max(1, self.omega_rad_m.size))
        for start in range(0, flat.size, step):
            part = flat[start : start + step, None]
            phase = part * self.omega_rad_m + self.phase_rad
            out[start : start + step] = np.cos(phase) @ self.amplitude_m
        return out.reshape(s.shape)

    def _uniform(self, s: Array) -> Array:
        """The same sum on a uniform grid: e^{iΩ(s_b + jh)} = e^{iΩ s_b} e^{iΩ jh} for blocks of
        samples starting at s_b, one complex matrix product for many blocks (BLAS)."""
        h = (s[-1] - s[0]) / (s.size - 1)
        steps = np.exp(1j * np.outer(np.arange(_BLOCK) * h, self.omega_rad_m))  # (B, K)
        starts = s[::_BLOCK]
        out = np.empty((starts.size, _BLOCK))
        for first in range(0, starts.size, _BLOCKS_PER_PRODUCT):
            chunk = starts[first : first + _BLOCKS_PER_PRODUCT]
            coefficient = self.amplitude_m[:, None] * np.exp(
                1j * (np.outer(self.omega_rad_m, chunk) + self.phase_rad[:, None])
            )  # (K, blocks)
            out[first : first + chunk.size] = (steps @ coefficient).real.T
        return out.ravel()[: s.size]


def _uniform(s: Array) -> bool:
    """True if ``s`` is an evenly spaced increasing grid (to 1e-12 of its largest |s|)."""
    h = (s[-1] - s[0]) / (s.size - 1)
    if not h > 0.0:
        return False
    expected = s[0] + h * np.arange(s.size)
    return bool(np.max(np.abs(s - expected)) <= 1e-12 * max(1.0, float(np.max(np.abs(s)))))


@dataclass(frozen=True, slots=True, kw_only=True)
class RandomTrack:
    """Random alignment, gauge and level from a spectrum of REFERENCE.md §7, seeded.

    Same interface as :class:`~sim_core.track.sinusoidal.SinusoidalTrack`. ``spectrum`` is ``'german'``
    (``level`` ``'low'`` or ``'high'``) or ``'fra'`` (``level`` ``'1'`` … ``'6'``; no gauge
    spectrum, so gauge is 0). The three components are independent, drawn in the order
    alignment, level, gauge from ``np.random.default_rng(seed)``; ``*_scale`` multiplies a
    component (0 switches it off). Wavelengths between ``shortest_wavelength_m`` and
    ``longest_wavelength_m`` with ``components`` cosines each; the run-in window of
    SinusoidalTrack over the first ``run_in_m``.
    """

    spectrum: str = 'german'
    level: str = 'low'
    seed: int = 0
    shortest_wavelength_m: float = 1.0
    longest_wavelength_m: float = 300.0
    components: int = 1000
    alignment_scale: float = 1.0
    gauge_scale: float = 1.0
    level_scale: float = 1.0
    run_in_m: float = 40.0
    _sums: dict[str, CosineSum] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ParameterError(f'seed must be an integer >= 0, got {self.seed!r}')
        if isinstance(self.components, bool) or not isinstance(self.components, int):
            raise ParameterError(f'components must be an integer, got {self.components!r}')
        if not 10 <= self.components <= 100_000:
            raise ParameterError(f'components must be in 10..100000, got {self.components!r}')
        shortest = positive('shortest_wavelength_m', self.shortest_wavelength_m)
        longest = positive('longest_wavelength_m', self.longest_wavelength_m)
        if not longest > shortest:
            raise ParameterError(
                f'longest_wavelength_m must exceed shortest_wavelength_m, got {longest!r} <= '
                f'{shortest!r}'
            )
        for name in ('alignment_scale', 'gauge_scale', 'level_scale'):
            if non_negative(name, getattr(self, name)) > 10.0:
                raise ParameterError(f'{name} must be <= 10, got {getattr(self, name)!r}')
        non_negative('run_in_m', self.run_in_m)
        rng = np.random.default_rng(self.seed)
        sums = {}
        for component in COMPONENTS:
            spectrum = TrackSpectrum(family=self.spectrum, level=self.level, component=component)
            sums[component] = CosineSum.from_spectrum(
                spectrum,
                omega_min_rad_m=2.0 * math.pi / longest,
                omega_max_rad_m=2.0 * math.pi / shortest,
                components=self.components,
                rng=rng,
                scale=float(getattr(self, f'{component}_scale')),
            )
        object.__setattr__(self, '_sums', sums)

    def spectrum_of(self, component: str) -> TrackSpectrum:
        """The :class:`TrackSpectrum` of ``'alignment'``, ``'level'`` or ``'gauge'``."""
        for known in COMPONENTS:
            if component == known:
                return TrackSpectrum(family=self.spectrum, level=self.level, component=known)
        raise ParameterError(f'component must be one of {COMPONENTS}, got {component!r}')

    def cosine_sum(self, component: str) -> CosineSum:
        """The drawn components of ``'alignment'``, ``'level'`` or ``'gauge'`` (no window)."""
        self.spectrum_of(component)
        return self._sums[component]

    def window(self, s_m: ArrayLike) -> Array:
        """Run-in window w(s) in [0, 1], shape of ``s_m``."""
        return run_in_window(s_m, self.run_in_m)

    def alignment_m(self, s_m: ArrayLike) -> Array:
        """Centreline deviation (y_left + y_right)/2 [m] at distances ``s_m`` [m]."""
        return self.window(s_m) * self._sums['alignment'](s_m)

    def gauge_m(self, s_m: ArrayLike) -> Array:
        """Gauge deviation y_left - y_right [m] at distances ``s_m`` [m]."""
        return self.window(s_m) * self._sums['gauge'](s_m)

    def level_m(self, s_m: ArrayLike) -> Array:
        """Longitudinal level, the mean vertical deviation of both rails, z up [m]."""
        return self.window(s_m) * self._sums['level'](s_m)

    def sample(self, s_m: ArrayLike) -> RailGeometry:
        """Rail geometry at distances ``s_m`` [m]."""
        return RailGeometry(
            alignment_m=self.alignment_m(s_m), gauge_m=self.gauge_m(s_m), level_m=self.level_m(s_m)
        )


def filtered_white_noise(
    spectrum: TrackSpectrum, *, spacing_m: float, samples: int, rng: np.random.Generator
) -> Array:
    """German alignment or level as filtered white noise on a uniform grid (module docstring).

    Returns
    -------
    ndarray, shape (samples,)
        y at s = 0, spacing_m, …, stationary from the start (variance ∫_0^∞ S dΩ
        = π A Ω_c / (2 Ω_r (Ω_r + Ω_c))).
    """
    if spectrum.family != 'german' or spectrum.component == 'gauge':
        raise ParameterError(
            'filtered white noise is available for the German alignment and level spectra, got '
            f'{spectrum.name!r}'
        )
    positive('spacing_m', spacing_m)
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise ParameterError(f'samples must be an integer >= 1, got {samples!r}')
    a, wr, wc, _ = spectrum.german_parameters
    F = np.array([[0.0, 1.0], [-wr * wc, -(wr + wc)]])
    G = np.array([[0.0], [math.sqrt(math.pi * a) * wc]])
    # van Loan: expm([[-F, GGᵀ], [0, Fᵀ]] h) gives Φ = e^{Fh} and Q = ∫ e^{Fτ} G Gᵀ e^{Fᵀτ} dτ
    block = np.zeros((4, 4))
    block[:2, :2], block[:2, 2:], block[2:, 2:] = -F, G @ G.T, F.T
    vl = expm(block * spacing_m)
    Phi = vl[2:, 2:].T
    Q = Phi @ vl[:2, 2:]
    L = cholesky(0.5 * (Q + Q.T), lower=True)
    P = solve_continuous_lyapunov(F, -G @ G.T)
    x = cholesky(P, lower=True) @ rng.standard_normal(2)
    noise = rng.standard_normal((samples, 2)) @ L.T
    out = np.empty(samples)
    for k in range(samples):
        out[k] = x[0]
        x = Phi @ x + noise[k]
    return out
