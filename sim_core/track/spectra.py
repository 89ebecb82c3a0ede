"""Power spectral densities of track irregularities: German/ERRI B176 and FRA classes 1-6.

All spectra are **one-sided** in the angular wavenumber Ω [rad/m], S(Ω) in m²/(rad/m), so that
the variance of the irregularity between Ω1 and Ω2 is ∫ S dΩ over [Ω1, Ω2] (per cycle/m:
S_f = 2π S_Ω). REFERENCE.md §7:

* German / ERRI B176 (low and high level; ORE B176 "high" is the German high):
  S_a = A_a Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²)) for alignment, the same with A_v for the vertical
  level, S_g = A_g Ω_c² Ω² / ((Ω² + Ω_r²)(Ω² + Ω_c²)(Ω² + Ω_s²)) for the gauge deviation.
* FRA classes 1-6: S = k A Ω_c² / (Ω² (Ω² + Ω_c²)), k = 0.25, A in cm² rad/m. The 1/Ω² growth at
  long wavelengths makes the variance diverge, so the FRA spectra are **truncated**: S = 0 for
  Ω < :data:`FRA_OMEGA_MIN_RAD_M` (wavelengths beyond 300 m, which no vehicle dynamics or
  EN 13848 band uses). FRA defines no gauge spectrum here (REFERENCE.md gives none): 0.
  The FRA alignment coefficients are marked *unverified* in REFERENCE.md.
"""

import itertools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import quad

from sim_core.errors import ParameterError

__all__ = [
    'COMPONENTS',
    'FRA_OMEGA_MIN_RAD_M',
    'SPECTRA',
    'Component',
    'TrackSpectrum',
    'spectrum',
]

Component = Literal['alignment', 'level', 'gauge']
COMPONENTS: tuple[Component, ...] = ('alignment', 'level', 'gauge')

# German / ERRI B176 (REFERENCE.md §7): break wavenumbers [rad/m] and A [m rad] per level.
_GERMAN_OMEGA_C = 0.8246
_GERMAN_OMEGA_R = 0.0206
_GERMAN_OMEGA_S = 0.4380
_GERMAN_A = {  # (alignment, vertical level, gauge)
    'low': (2.119e-7, 4.032e-7, 0.532e-7),
    'high': (6.125e-7, 10.80e-7, 1.032e-7),
}

# FRA (REFERENCE.md §7): k, Ω_c [rad/m], A [cm² rad/m] for classes 1-6 (alignment unverified).
_FRA_K = 0.25
_FRA_OMEGA_C = 0.8245
_FRA_A_LEVEL_CM2 = (1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339)
_FRA_A_ALIGNMENT_CM2 = (3.3634, 1.2107, 0.4128, 0.3027, 0.0762, 0.0339)
#: Lowest wavenumber of the truncated FRA spectra [rad/m] (wavelength 300 m).
FRA_OMEGA_MIN_RAD_M = 2.0 * math.pi / 300.0


@dataclass(frozen=True, slots=True, kw_only=True)
class TrackSpectrum:
    """One irregularity spectrum: family ``'german'`` or ``'fra'``, its level and component.

    ``level`` is ``'low'``/``'high'`` for the German spectra and ``'1'`` … ``'6'`` for the FRA
    classes (6 is the best track).
    """

    family: str
    level: str
    component: Component

    def __post_init__(self) -> None:
        if self.family not in ('german', 'fra'):
            raise ParameterError(f"spectrum must be 'german' or 'fra', got {self.family!r}")
        levels = tuple(_GERMAN_A) if self.family == 'german' else tuple('123456')
        if self.level not in levels:
            raise ParameterError(
                f'level of the {self.family} spectrum must be one of {levels}, got {self.level!r}'
            )
        if self.component not in COMPONENTS:
            raise ParameterError(f'component must be one of {COMPONENTS}, got {self.component!r}')

    @property
    def german_parameters(self) -> tuple[float, float, float, float]:
        """(A [m rad], Ω_r, Ω_c, Ω_s [rad/m]) of a German spectrum (ParameterError for FRA)."""
        if self.family != 'german':
            raise ParameterError(f'{self.name} is not a German spectrum')
        a = _GERMAN_A[self.level][COMPONENTS.index(self.component)]
        return a, _GERMAN_OMEGA_R, _GERMAN_OMEGA_C, _GERMAN_OMEGA_S

    @property
    def name(self) -> str:
        """E.g. ``german_low_alignment``, ``fra_4_level``."""
        return f'{self.family}_{self.level}_{self.component}'

    def psd(self, omega_rad_m: ArrayLike) -> NDArray[np.float64]:
        """One-sided S(Ω) [m²/(rad/m)] at the wavenumbers ``omega_rad_m`` [rad/m] (≥ 0)."""
        omega = np.asarray(omega_rad_m, dtype=np.float64)
        if not np.all(np.isfinite(omega)) or np.any(omega < 0.0):
            raise ParameterError('omega_rad_m must be finite and >= 0')
        w2 = omega * omega
        if self.family == 'german':
            a, omega_r, omega_c, omega_s = self.german_parameters
            c2, r2 = omega_c**2, omega_r**2
            base = a * c2 / ((w2 + r2) * (w2 + c2))
            if self.component == 'gauge':
                base = base * w2 / (w2 + omega_s**2)
            return np.asarray(base, dtype=np.float64)
        if self.component == 'gauge':
            return np.zeros_like(omega)
        table = _FRA_A_LEVEL_CM2 if self.component == 'level' else _FRA_A_ALIGNMENT_CM2
        a = table[int(self.level) - 1] * 1e-4  # cm² rad/m → m² rad/m
        c2 = _FRA_OMEGA_C**2
        inside = omega >= FRA_OMEGA_MIN_RAD_M
        safe = np.where(inside, w2, 1.0)
        return np.asarray(np.where(inside, _FRA_K * a * c2 / (safe * (safe + c2)), 0.0))

    def variance_m2(self, omega_min_rad_m: float, omega_max_rad_m: float) -> float:
        """σ² = ∫ S dΩ between the two wavenumbers [m²] (adaptive quadrature)."""
        if not 0.0 <= omega_min_rad_m < omega_max_rad_m < math.inf:
            raise ParameterError(
                'need 0 <= omega_min_rad_m < omega_max_rad_m < inf, got '
                f'{omega_min_rad_m!r}, {omega_max_rad_m!r}'
            )
        low = omega_min_rad_m
        if self.family == 'fra':
            low = max(low, FRA_OMEGA_MIN_RAD_M)
            if low >= omega_max_rad_m:
                return 0.0
        # split at the break wavenumbers so that quad resolves each slope
        breaks = (_GERMAN_OMEGA_R, _GERMAN_OMEGA_S, _GERMAN_OMEGA_C)
        knots = sorted({low, omega_max_rad_m, *(k for k in breaks if low < k < omega_max_rad_m)})
        total = 0.0
        for a, b in itertools.pairwise(knots):
            value, _ = quad(
                lambda w: float(self.psd(w)), a, b, epsabs=0.0, epsrel=1e-10, limit=200
            )
            total += value
        return total


#: Every spectrum family with its levels.
SPECTRA: dict[str, tuple[str, ...]] = {'german': tuple(_GERMAN_A), 'fra': tuple('123456')}


def spectrum(family: str, level: str, component: Component) -> TrackSpectrum:
    """The validated :class:`TrackSpectrum` (``spectrum('german', 'low', 'alignment')``)."""
    return TrackSpectrum(family=family, level=level, component=component)
