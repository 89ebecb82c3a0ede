"""Free waves in the wheel rim: phase and group velocity (seed 001, section 3, eqs. 3.1–3.4).

Reconstructed equations
-----------------------
With W = w − w0, a² = EI/(ρA), k_s = 1/R, c0 = c/(ρA) and T = N0/(ρA) (eq. 3.1; the seed prints
T = N/A, but every term of eq. 3.2 has the unit m²/s² times W'' only for T = N/(ρA))::

    ∂²W/∂t² + a² ∂⁴W/∂s⁴ + (a² k_s² − T) ∂²W/∂s² + c0 W = 0                          (3.2)

A travelling wave W = B sin k(s − v_f t) (eq. 3.3) exists for::

    v_f = ±√(a² k⁴ + k² (T − a² k_s²) + c0) / k                                    (3.4)

i.e. ω² = a² k⁴ + (T − a² k_s²) k² + c0 with ω = k v_f. The group velocity is
v_g = dω/dk = (2a² k³ + (T − a² k_s²) k)/ω. v_f(k) has its minimum — the critical phase velocity —
at k* = (c0/a²)^{1/4} = (c/EI)^{1/4}, independent of tension and curvature::

    v_cr² = 2√(c EI)/(ρA) + (N0 − EI/R²)/(ρA)

and v_g = v_f there. Without tension and curvature v_cr = (4cEI/(ρA)²)^{1/4}. Where the radicand
of eq. 3.4 is negative (compression beyond buckling) there is no real wave; the functions return
NaN there.

In the dimensionless units of eq. 3.6 (κ = k/a0, Ω = ω/√(c/ρA), V = v/(4cEI/(ρA)²)^{1/4}, see
:mod:`sim_core.rim.moving_load`) eq. 3.4 reads Ω_f(κ) = √(1 − eκ² + κ⁴/4), with the softening
e = 1/R_B² − N_B; V_f = Ω_f/κ is smallest, √(1 − e), at κ = √2, and V_gr = (κ³ − 2eκ)/(2Ω_f).
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim_core.rim.errors import RimParameterError, check_softening
from sim_core.rim.params import RimParameters

__all__ = [
    'DispersionCurve',
    'angular_frequency_rad_s',
    'critical_phase_velocity_m_s',
    'critical_wavenumber_1_m',
    'dispersion',
    'free_group_velocity',
    'free_phase_velocity',
    'free_wave_frequency',
    'group_velocity_m_s',
    'phase_velocity_m_s',
]


def _wavenumbers(wavenumber_1_m: ArrayLike) -> NDArray[np.float64]:
    k = np.asarray(wavenumber_1_m, dtype=np.float64)
    if k.size == 0:
        raise RimParameterError('wavenumber_1_m must not be empty')
    if not np.all(np.isfinite(k)) or np.any(k <= 0.0):
        raise RimParameterError(
            f'wavenumber_1_m must be finite and > 0 everywhere, got min {np.min(k)!r}'
        )
    return k


def _omega_squared(params: RimParameters, k: NDArray[np.float64]) -> NDArray[np.float64]:
    """ω² = a² k⁴ + (T − a² k_s²) k² + c0 [rad²/s²] (eq. 3.4 times k²)."""
    rho_a = params.mass_per_length_kg_m
    a2 = params.bending_stiffness_n_m2 / rho_a
    tension = params.effective_tension_n / rho_a  # T − a² k_s²
    c0 = params.foundation_n_per_m2 / rho_a
    return np.asarray(a2 * k**4 + tension * k**2 + c0, dtype=np.float64)


def angular_frequency_rad_s(
    params: RimParameters, wavenumber_1_m: ArrayLike
) -> NDArray[np.float64]:
    """Free-wave angular frequency ω(k) = k v_f(k) [rad/s], NaN where no real wave exists.

    Parameters
    ----------
    params : RimParameters
        Rim (EI, ρA, c, R, N0).
    wavenumber_1_m : array_like, shape (n,)
        Wavenumbers k > 0 [1/m].

    Returns
    -------
    ndarray, shape (n,)
        ω [rad/s].
    """
    omega2 = _omega_squared(params, _wavenumbers(wavenumber_1_m))
    with np.errstate(invalid='ignore'):
        return np.where(omega2 >= 0.0, np.sqrt(np.maximum(omega2, 0.0)), np.nan)


def phase_velocity_m_s(params: RimParameters, wavenumber_1_m: ArrayLike) -> NDArray[np.float64]:
    """Phase velocity v_f(k) of eq. 3.4 (positive root) [m/s], NaN where no real wave exists.

    Parameters
    ----------
    params : RimParameters
        Rim.
    wavenumber_1_m : array_like, shape (n,)
        Wavenumbers k > 0 [1/m].

    Returns
    -------
    ndarray, shape (n,)
        v_f [m/s].
    """
    k = _wavenumbers(wavenumber_1_m)
    return angular_frequency_rad_s(params, k) / k


def group_velocity_m_s(params: RimParameters, wavenumber_1_m: ArrayLike) -> NDArray[np.float64]:
    """Group velocity v_g = dω/dk = (2a²k³ + (T − a²k_s²)k)/ω [m/s], NaN where no real wave exists.

    Parameters
    ----------
    params : RimParameters
        Rim.
    wavenumber_1_m : array_like, shape (n,)
        Wavenumbers k > 0 [1/m].

    Returns
    -------
    ndarray, shape (n,)
        v_g [m/s].
    """
    k = _wavenumbers(wavenumber_1_m)
    rho_a = params.mass_per_length_kg_m
    a2 = params.bending_stiffness_n_m2 / rho_a
    tension = params.effective_tension_n / rho_a
    omega = angular_frequency_rad_s(params, k)
    with np.errstate(invalid='ignore', divide='ignore'):
        vg = (2.0 * a2 * k**3 + tension * k) / omega
    return np.where(omega > 0.0, vg, np.nan)


def critical_wavenumber_1_m(params: RimParameters) -> float:
    """k* = (c/EI)^{1/4} [1/m], where v_f(k) of eq. 3.4 is smallest."""
    return params.foundation_wavenumber_1_m


def critical_phase_velocity_m_s(params: RimParameters) -> float:
    """Minimum (critical) phase velocity v_cr = √((2√(cEI) + N0 − EI/R²)/(ρA)) [m/s].

    Also the critical speed of a constant load moving along the rim
    (:func:`sim_core.rim.moving_load.critical_speed`).

    Raises
    ------
    RimStabilityError
        If N0 − EI/R² <= −2√(cEI): compression (with curvature) beyond buckling, no critical speed.
    """
    params.require_stable()
    return math.sqrt(
        (params.buckling_force_n + params.effective_tension_n) / params.mass_per_length_kg_m
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class DispersionCurve:
    """Phase and group velocity of the rim over a range of wavenumbers (eq. 3.4, Figs. 5–7).

    Attributes
    ----------
    wavenumber_1_m : ndarray, shape (n,)
        k [1/m], read-only.
    phase_velocity_m_s, group_velocity_m_s : ndarray, shape (n,)
        v_f(k), v_g(k) [m/s], read-only, NaN where no real wave exists.
    critical_wavenumber_1_m : float
        k* = (c/EI)^{1/4} [1/m].
    critical_phase_velocity_m_s : float
        min v_f [m/s].
    """

    wavenumber_1_m: NDArray[np.float64]
    phase_velocity_m_s: NDArray[np.float64]
    group_velocity_m_s: NDArray[np.float64]
    critical_wavenumber_1_m: float
    critical_phase_velocity_m_s: float

    def __post_init__(self) -> None:
        shape = self.wavenumber_1_m.shape
        for name in ('wavenumber_1_m', 'phase_velocity_m_s', 'group_velocity_m_s'):
            array = np.array(getattr(self, name), dtype=np.float64)
            if array.ndim != 1 or array.shape != shape:
                raise RimParameterError(
                    f'{name} must be 1-D with the shape {shape} of wavenumber_1_m, '
                    f'got {array.shape}'
                )
            array.flags.writeable = False
            object.__setattr__(self, name, array)


def dispersion(params: RimParameters, wavenumber_1_m: ArrayLike) -> DispersionCurve:
    """Phase velocity, group velocity and critical phase velocity of the rim (eq. 3.4).

    Parameters
    ----------
    params : RimParameters
        Rim; must be stable (N0 − EI/R² > −2√(cEI)).
    wavenumber_1_m : array_like, shape (n,)
        Wavenumbers k > 0 [1/m].

    Returns
    -------
    DispersionCurve
    """
    k = np.atleast_1d(_wavenumbers(wavenumber_1_m))
    return DispersionCurve(
        wavenumber_1_m=k,
        phase_velocity_m_s=phase_velocity_m_s(params, k),
        group_velocity_m_s=group_velocity_m_s(params, k),
        critical_wavenumber_1_m=critical_wavenumber_1_m(params),
        critical_phase_velocity_m_s=critical_phase_velocity_m_s(params),
    )


def free_wave_frequency(kappa: ArrayLike, softening: float = 0.0) -> NDArray[np.float64]:
    """Ω_f(κ) = √(1 − eκ² + κ⁴/4): free-wave frequency of eq. 3.6 at V = 0, any real κ."""
    e = check_softening(softening)
    k = np.asarray(kappa, dtype=np.float64)
    return np.asarray(np.sqrt(1.0 - e * k**2 + 0.25 * k**4), dtype=np.float64)


def free_phase_velocity(kappa: ArrayLike, softening: float = 0.0) -> NDArray[np.float64]:
    """V_f(κ) = Ω_f/κ (κ > 0), the dimensionless eq. 3.4; minimum √(1 − e) at κ = √2."""
    k = np.asarray(kappa, dtype=np.float64)
    if np.any(k <= 0.0):
        raise RimParameterError('kappa must be > 0 everywhere for the phase velocity')
    return free_wave_frequency(k, softening) / k


def free_group_velocity(kappa: ArrayLike, softening: float = 0.0) -> NDArray[np.float64]:
    """V_gr(κ) = dΩ_f/dκ = (κ³ − 2eκ)/(2Ω_f)."""
    k = np.asarray(kappa, dtype=np.float64)
    return (k**3 - 2.0 * check_softening(softening) * k) / (
        2.0 * free_wave_frequency(k, softening)
    )
