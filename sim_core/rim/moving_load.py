"""Moving oscillating load on the rim: steady state, resonances, regions (seed 001, eqs. 3.5–3.6).

Reconstructed equations
-----------------------
The rim under a contact force F0 cos ωt moving at speed v along the arc (eq. 3.5, T = N0)::

    EI W'''' + ρA Ẅ + (EI/R² − N0) W'' + η Ẇ + c W = F0 δ(s − vt) cos ωt             (3.5)

In the frame moving with the load, with a0 = (c/4EI)^{1/4} (the seed prints √(c/4EI), which is
not a wavenumber), X = a0 (s − vt), τ = t √(c/ρA), Ω = ω √(ρA/c), V = v ((ρA)²/(4cEI))^{1/4}
(the seed's square root would leave V in s²/m²), W_r = W · 8EI a0³/F0 and μ = η/√(cρA)::

    W_r'''' + 4 ∂²W_r/∂τ² − 8V ∂²W_r/∂X∂τ + (4V² + 4/R_B² − 4N_B) W_r''
        + 4μ (∂W_r/∂τ − V W_r') + 4 W_r = 8 δ(X) cos Ωτ                            (3.6)

(the seed prints the 4V² W_r'' term twice), with the dimensionless curvature and residual force
1/R_B = 1/(2 a0 R) and N_B = N0/(2√(cEI)), so N_B = −1 is buckling. Only the combination
e = 1/R_B² − N_B (the *softening*) enters; the rim is stable for e < 1.

The steady state W_r = Re[Ŵ(X) e^{iΩτ}] is a sum of e^{iκX} with κ the roots of::

    D(κ) = κ⁴ − 4(V² + e) κ² + (8ΩV − 4iμV) κ + 4(1 − Ω² + iμΩ) = 0

Terms decaying (Im κ > 0) or, for real κ, carrying energy forward (group velocity relative to the
load c_g = D_κ/(8(Vκ − Ω)) > 0, the Sommerfeld radiation condition) form the field ahead of the
load (X > 0), the others the field behind; Ŵ, Ŵ', Ŵ'' are continuous at X = 0 and Ŵ''' jumps by 8.
Both rules agree: with small damping real roots move to Im κ of the sign of c_g.

The free waves in these units (Ω_f, V_f, V_gr) are in :mod:`sim_core.rim.waves`. Resonances
(double real roots of D at μ = 0) lie where the load speed equals a group velocity::

    V = |V_gr(κ)|,   Ω = |κ V_gr(κ) − Ω_f(κ)|,   κ > 0

They pass through (V, Ω) = (√(1 − e), 0): the critical speed of a constant load equals the
minimum phase velocity. They split the speed–frequency plane into regions with 0, 2 or 4
propagating waves, labelled here regions 1, 2, 3 (Figs. 8–10).
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim_core.rim.errors import (
    MovingLoadError,
    RimParameterError,
    check_finite,
    check_non_negative,
    check_softening,
)
from sim_core.rim.params import RimParameters
from sim_core.rim.waves import free_group_velocity, free_wave_frequency

__all__ = [
    'MovingLoad',
    'MovingLoadScales',
    'critical_speed',
    'load_point_amplitude',
    'moving_load_response_m',
    'propagating_wavenumbers',
    'resonance_curve',
    'solution_region',
    'steady_state_response',
    'wavenumber_roots',
]

# |Im κ| below this (relative to 1 + |κ|) makes a root a propagating wave when μ = 0.
_REAL_TOL = 1e-7
# Roots closer than this (relative) are one double root.
_DOUBLE_TOL = 1e-6
# Condition number of the 4×4 matching system above which the load sits on a resonance.
_MAX_CONDITION = 1e12


@dataclass(frozen=True, slots=True, kw_only=True)
class MovingLoad:
    """Dimensionless moving oscillating load of eq. 3.6.

    Parameters
    ----------
    speed : float
        V = v/v_ref with v_ref = (4cEI/(ρA)²)^{1/4}, >= 0.
    frequency : float
        Ω = ω/√(c/ρA), >= 0.
    inverse_radius : float
        Curvature 1/R_B = 1/(2 a0 R), >= 0 (0: straight beam).
    normal_force : float
        N_B = N0/(2√(cEI)), tension positive.
    damping : float
        μ = η/√(cρA), >= 0.
    """

    speed: float
    frequency: float
    inverse_radius: float = 0.0
    normal_force: float = 0.0
    damping: float = 0.0

    def __post_init__(self) -> None:
        check_non_negative('speed', self.speed)
        check_non_negative('frequency', self.frequency)
        check_non_negative('inverse_radius', self.inverse_radius)
        check_finite('normal_force', self.normal_force)
        check_non_negative('damping', self.damping)
        check_softening(self.softening)

    @property
    def softening(self) -> float:
        """e = 1/R_B² − N_B: curvature and compression lower the stiffness of the rim."""
        return self.inverse_radius**2 - self.normal_force


@dataclass(frozen=True, slots=True, kw_only=True)
class MovingLoadScales:
    """Scales between eq. 3.5 (SI) and eq. 3.6 (dimensionless) for one rim.

    Attributes
    ----------
    wavenumber_1_m : float
        a0 = (c/4EI)^{1/4} [1/m]; X = a0 (s − vt).
    frequency_rad_s : float
        ω0 = √(c/ρA) [rad/s]; Ω = ω/ω0, τ = ω0 t.
    speed_m_s : float
        v_ref = (4cEI/(ρA)²)^{1/4} [m/s]; V = v/v_ref.
    displacement_per_force_m_n : float
        1/(8EI a0³) [m/N]; W = W_r F0/(8EI a0³).
    inverse_radius : float
        1/R_B = 1/(2 a0 R).
    normal_force : float
        N_B = N0/(2√(cEI)).
    damping : float
        μ = η/√(cρA).
    """

    wavenumber_1_m: float
    frequency_rad_s: float
    speed_m_s: float
    displacement_per_force_m_n: float
    inverse_radius: float
    normal_force: float
    damping: float

    @classmethod
    def from_rim(cls, params: RimParameters) -> 'MovingLoadScales':
        """Scales of eq. 3.6 for ``params``."""
        a0 = params.hetenyi_wavenumber_1_m
        ei = params.bending_stiffness_n_m2
        return cls(
            wavenumber_1_m=a0,
            frequency_rad_s=params.cutoff_frequency_rad_s,
            speed_m_s=params.reference_speed_m_s,
            displacement_per_force_m_n=1.0 / (8.0 * ei * a0**3),
            inverse_radius=0.0 if params.is_straight else 1.0 / (2.0 * a0 * params.radius_m),
            normal_force=params.normal_force_n / params.buckling_force_n,
            damping=params.damping_n_s_per_m2
            / math.sqrt(params.foundation_n_per_m2 * params.mass_per_length_kg_m),
        )

    def load(self, speed_m_s: float, frequency_rad_s: float) -> MovingLoad:
        """Dimensionless :class:`MovingLoad` for a load at ``speed_m_s`` oscillating at ω."""
        return MovingLoad(
            speed=check_non_negative('speed_m_s', speed_m_s) / self.speed_m_s,
            frequency=check_non_negative('frequency_rad_s', frequency_rad_s)
            / self.frequency_rad_s,
            inverse_radius=self.inverse_radius,
            normal_force=self.normal_force,
            damping=self.damping,
        )


def critical_speed(softening: float = 0.0) -> float:
    """Critical speed √(1 − e) of a constant moving load = minimum free phase velocity V_f."""
    return math.sqrt(1.0 - check_softening(softening))


def resonance_curve(
    kappa: ArrayLike, softening: float = 0.0
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Resonance curve (V, Ω) of the undamped moving oscillating load, parametrised by κ > 0.

    Returns
    -------
    speed, frequency : ndarray, shape of ``kappa``
        V = |V_gr(κ)| and Ω = |κ V_gr(κ) − Ω_f(κ)| (double real roots of D).
    """
    k = np.asarray(kappa, dtype=np.float64)
    if np.any(k <= 0.0):
        raise RimParameterError('kappa must be > 0 everywhere for the resonance curve')
    vg = free_group_velocity(k, softening)
    return np.abs(vg), np.abs(k * vg - free_wave_frequency(k, softening))


def _quartic_roots(
    speed: NDArray[np.float64],
    frequency: NDArray[np.float64],
    softening: float,
    damping: float,
) -> NDArray[np.complex128]:
    """Roots κ of D(κ) for flat arrays of V and Ω, shape (n, 4), via companion matrices."""
    n = speed.size
    p = 4.0 * (speed**2 + softening)
    a1 = (8.0 * frequency * speed - 4j * damping * speed).astype(np.complex128)
    a0 = (4.0 * (1.0 - frequency**2) + 4j * damping * frequency).astype(np.complex128)
    companion = np.zeros((n, 4, 4), dtype=np.complex128)
    companion[:, 0, 1] = p
    companion[:, 0, 2] = -a1
    companion[:, 0, 3] = -a0
    companion[:, 1, 0] = companion[:, 2, 1] = companion[:, 3, 2] = 1.0
    return np.asarray(np.linalg.eigvals(companion), dtype=np.complex128)


def _moving_group_velocity(
    kappa: NDArray[np.float64],
    speed: NDArray[np.float64],
    frequency: NDArray[np.float64],
    e: float,
) -> NDArray[np.float64]:
    """c_g = D_κ/(8(Vκ − Ω)) of a real root κ, relative to the load (μ = 0)."""
    d_kappa = 4.0 * kappa**3 - 8.0 * (speed**2 + e) * kappa + 8.0 * frequency * speed
    # Vκ = Ω is never a real root for e < 1 (D = κ⁴ − 4eκ² + 4 > 0 there); other κ may hit it.
    with np.errstate(divide='ignore', invalid='ignore'):
        return np.asarray(d_kappa / (8.0 * (speed * kappa - frequency)), dtype=np.float64)


def _ahead(
    roots: NDArray[np.complex128],
    speed: NDArray[np.float64],
    frequency: NDArray[np.float64],
    e: float,
    damping: float,
) -> NDArray[np.bool_]:
    """Which roots form the field ahead of the load (X > 0), by decay or radiation condition."""
    real = np.abs(roots.imag) <= _REAL_TOL * (1.0 + np.abs(roots))
    if damping > 0.0:
        real[:] = False
    cg = _moving_group_velocity(roots.real, speed[:, None], frequency[:, None], e)
    return np.where(real, cg > 0.0, roots.imag > 0.0)


def wavenumber_roots(load: MovingLoad) -> NDArray[np.complex128]:
    """The four roots κ of D(κ) = 0 for ``load``, sorted, shape (4,)."""
    roots = _quartic_roots(
        np.array([load.speed]), np.array([load.frequency]), load.softening, load.damping
    )
    return np.sort_complex(roots[0])


def propagating_wavenumbers(load: MovingLoad) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Real roots κ of the undamped D(κ) and their group velocities relative to the load.

    Returns
    -------
    kappa : ndarray, shape (m,)
        Wavenumbers of the propagating waves (m ∈ {0, 2, 4}), sorted.
    group_velocity : ndarray, shape (m,)
        c_g relative to the load; > 0: the wave radiates ahead of the load (X > 0).
    """
    roots = _quartic_roots(np.array([load.speed]), np.array([load.frequency]), load.softening, 0.0)
    roots = roots[0]
    kappa = np.sort(roots[np.abs(roots.imag) <= _REAL_TOL * (1.0 + np.abs(roots))].real)
    cg = _moving_group_velocity(
        kappa, np.full_like(kappa, load.speed), np.full_like(kappa, load.frequency), load.softening
    )
    return kappa, cg


def solution_region(
    speed: ArrayLike, frequency: ArrayLike, softening: float = 0.0
) -> NDArray[np.int_]:
    """Region of the speed–frequency plane: 1, 2 or 3 for 0, 2 or 4 propagating waves (Figs. 9–10).

    Parameters
    ----------
    speed, frequency : array_like, broadcastable
        V >= 0 and Ω >= 0 (dimensionless, eq. 3.6).
    softening : float
        e = 1/R_B² − N_B < 1.
    """
    e = check_softening(softening)
    v, w = np.broadcast_arrays(np.asarray(speed, float), np.asarray(frequency, float))
    roots = _quartic_roots(v.ravel(), w.ravel(), e, 0.0)
    count = np.sum(np.abs(roots.imag) <= _REAL_TOL * (1.0 + np.abs(roots)), axis=1)
    return np.asarray(1 + count // 2, dtype=np.int_).reshape(v.shape)


def _coefficients(
    speed: NDArray[np.float64], frequency: NDArray[np.float64], e: float, damping: float
) -> tuple[NDArray[np.complex128], NDArray[np.complex128], NDArray[np.bool_], NDArray[np.bool_]]:
    """Roots, amplitudes and the ahead mask of the matched field; ``ok`` false at resonances."""
    roots = _quartic_roots(speed, frequency, e, damping)
    ahead = _ahead(roots, speed, frequency, e, damping)
    ok = np.sum(ahead, axis=1) == 2
    # A double root (eigvals splits it by ~√eps) is a resonance: no bounded steady state.
    gaps = np.abs(roots[:, :, None] - roots[:, None, :])
    gaps[:, np.arange(4), np.arange(4)] = np.inf
    ok &= np.min(gaps, axis=(1, 2)) > _DOUBLE_TOL * (1.0 + np.max(np.abs(roots), axis=1))
    powers = (1j * roots[:, None, :]) ** np.arange(4)[None, :, None]  # (n, order, root)
    matrix = np.where(ahead[:, None, :], powers, -powers)
    cond = np.linalg.cond(matrix)
    ok &= np.isfinite(cond) & (cond < _MAX_CONDITION)
    matrix[~ok] = np.eye(4)
    rhs = np.zeros((speed.size, 4, 1), dtype=np.complex128)
    rhs[:, 3, 0] = 8.0
    coeff = np.asarray(np.linalg.solve(matrix, rhs)[:, :, 0], dtype=np.complex128)
    return roots, coeff, ahead, np.asarray(ok, dtype=np.bool_)


def steady_state_response(load: MovingLoad, position: ArrayLike) -> NDArray[np.complex128]:
    """Complex amplitude Ŵ(X) of the steady state W_r = Re[Ŵ(X) e^{iΩτ}] of eq. 3.6.

    Parameters
    ----------
    load : MovingLoad
        Dimensionless load.
    position : array_like
        X = a0 (s − vt), distance ahead of the load (dimensionless).

    Returns
    -------
    ndarray of complex, shape of ``position``
        Ŵ. At V = Ω = μ = 0 it is Hetényi's e^{−|X|}(cos X + sin |X|).

    Raises
    ------
    MovingLoadError
        At a resonance of the undamped problem (double real root: no bounded steady state).
    """
    x = np.asarray(position, dtype=np.float64)
    if not np.all(np.isfinite(x)):
        raise RimParameterError('position must be finite everywhere')
    roots, coeff, ahead, ok = _coefficients(
        np.array([load.speed]), np.array([load.frequency]), load.softening, load.damping
    )
    if not ok[0]:
        raise MovingLoadError(
            f'no bounded steady state at V = {load.speed!r}, Ω = {load.frequency!r}, '
            f'e = {load.softening!r}, μ = {load.damping!r}: the load sits on a resonance curve'
        )
    flat = x.ravel()
    phase = np.exp(1j * roots[0][None, :] * flat[:, None])  # (m, 4)
    side = np.where(flat[:, None] >= 0.0, ahead[0][None, :], ~ahead[0][None, :])
    w = np.sum(np.where(side, coeff[0][None, :] * phase, 0.0), axis=1)
    return np.asarray(w, dtype=np.complex128).reshape(x.shape)


def load_point_amplitude(
    speed: ArrayLike,
    frequency: ArrayLike,
    *,
    softening: float = 0.0,
    damping: float = 0.0,
) -> NDArray[np.float64]:
    """|Ŵ(0)|: dimensionless displacement amplitude under the load over a (V, Ω) grid (Fig. 8).

    Parameters
    ----------
    speed, frequency : array_like, broadcastable
        V >= 0 and Ω >= 0.
    softening : float
        e = 1/R_B² − N_B < 1.
    damping : float
        μ >= 0. With μ = 0, points on a resonance curve give ``inf``.

    Returns
    -------
    ndarray, broadcast shape
        |Ŵ(0)| (1 for the static load on the straight beam).
    """
    e = check_softening(softening)
    mu = check_non_negative('damping', damping)
    v, w = np.broadcast_arrays(np.asarray(speed, float), np.asarray(frequency, float))
    if np.any(v < 0.0) or np.any(w < 0.0) or not np.all(np.isfinite(v) & np.isfinite(w)):
        raise RimParameterError('speed and frequency must be finite and >= 0 everywhere')
    _, coeff, ahead, ok = _coefficients(v.ravel(), w.ravel(), e, mu)
    amplitude = np.abs(np.sum(np.where(ahead, coeff, 0.0), axis=1))
    return np.where(ok, amplitude, np.inf).reshape(v.shape)


def moving_load_response_m(
    params: RimParameters,
    force_n: float,
    speed_m_s: float,
    frequency_rad_s: float,
    ahead_m: ArrayLike,
) -> NDArray[np.complex128]:
    """Complex displacement amplitude [m] of eq. 3.5: w(s, t) = Re[ŵ(s − vt) e^{iωt}].

    Parameters
    ----------
    params : RimParameters
        Rim (curvature, N0 and η included through eq. 3.6).
    force_n : float
        Amplitude F0 [N].
    speed_m_s : float
        Load speed v >= 0 [m/s].
    frequency_rad_s : float
        Load angular frequency ω >= 0 [rad/s].
    ahead_m : array_like
        s − vt [m].

    Returns
    -------
    ndarray of complex, shape of ``ahead_m``
        ŵ [m].
    """
    scales = MovingLoadScales.from_rim(params)
    load = scales.load(speed_m_s, frequency_rad_s)
    x = scales.wavenumber_1_m * np.asarray(ahead_m, dtype=np.float64)
    force = check_finite('force_n', force_n)
    return steady_state_response(load, x) * force * scales.displacement_per_force_m_n
