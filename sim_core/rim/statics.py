"""Static radial deflection of the wheel rim under the contact force (seed 001, section 2).

Model and reconstructed equations
---------------------------------
With s = Rφ the arc coordinate, λ⁴ = c/EI and w the radial displacement, *positive towards the
wheel centre* (the direction of the contact force F), the rim obeys away from the contact point
(eq. 2.7, fifth order, with constant normal force N0)::

    w⁽⁵⁾ + (1/R² − N0/EI) w''' + λ⁴ w' = 0                                        (2.7)

Eq. 2.7 is the derivative of ``EI w'''' + (EI/R² − N0) w'' + c w = K``; the constant K (a uniform
displacement w0) is fixed by the global equilibrium of the closed rim, ``∮ c w ds = F`` (the
foundation reaction balances the load), which gives K = 0. For N0 = 0 the same characteristic
polynomial governs the normal force N'' of Mahrenholtz's eq. 2.1::

    N⁽⁶⁾ + N⁽⁴⁾/R² + λ⁴ N'' = 0                                                    (2.1)

With w ∝ exp(r s) (eq. 2.2), the non-zero characteristic roots solve r⁴ + b r² + λ⁴ = 0 with
b = 1/R² − N0/EI. For N0 = 0 (the printed eq. 2.3 lost the fourth power under the inner root)::

    r₁…₄ = ±√( −(1/(2R²)) (1 ± i √((λR√2)⁴ − 1)) ),   λR√2 > 1                      (2.3)
    r₁…₄ = ±(δ ± i)/L                                                             (2.4)

so δ = Re r / Im r is dimensionless and L = 1/Im r is a length (the seed's "δ [1/m]" is a
misprint). For λR√2 ≤ 1 (the seed's c3 = 2.26e6 N/m²) the roots are purely imaginary and the rim
deflection does not decay around the wheel. The symmetric half-rim 0 ≤ s ≤ πR carries the
boundary conditions of eq. 2.6, written here for w positive towards the centre (the seed's
−EI w'''(0) = F/2 is the same condition for w positive outwards)::

    w'(0) = 0,   w'(πR) = 0,   EI w'''(0⁺) = F/2,   w'''(πR) = 0                     (2.6)

The "straight beam" of Figs. 2–4 is the same closed rim with the 1/R² term dropped. The infinite
straight beam with N0 = 0 is Hetényi's w(x) = Fβ/(2c) e^{−β|x|}(cos βx + sin β|x|) with
β = (c/4EI)^{1/4}.

Written with real functions this is the form of eq. 2.5, exp(±δs/L)[C₁ cos(s/L) + C₂ sin(s/L)].
It is computed as a sum of exp(r_j (s − s_j)) terms, each anchored at the end of the span towards
which it decays (s_j = 0 or πR), so the 4×4 boundary-value system stays well conditioned however
long the span; a double root (b² = 4λ⁴) adds the (s − s_j) exp(r (s − s_j)) terms.
"""

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim_core.rim.errors import RimParameterError, RimStabilityError, check_finite
from sim_core.rim.params import RimParameters

__all__ = [
    'characteristic_roots_1_m',
    'decay_ratio_and_length',
    'infinite_beam_deflection_m',
    'rim_deflection_m',
]

# Relative discriminant below which the two r² roots are treated as one double root.
_DOUBLE_ROOT_TOL = 1e-9
# Condition number above which the rim is taken to sit on one of its buckling resonances.
_MAX_CONDITION = 1e11

_Basis = tuple[complex, int, float]  # (root r, power m of (s − s0), anchor s0)


def _quartic_coefficient(params: RimParameters, curved: bool) -> float:
    """b = 1/R² − N0/EI of r⁴ + b r² + λ⁴ = 0 (eq. 2.7); the 1/R² term only if ``curved``."""
    curvature = params.curvature_1_m**2 if curved else 0.0
    return curvature - params.normal_force_n / params.bending_stiffness_n_m2


def _squared_roots(b: float, lam4: float) -> tuple[complex, complex, bool]:
    """Roots q = r² of q² + b q + λ⁴ = 0 and whether they coincide."""
    disc = b * b - 4.0 * lam4
    if abs(disc) <= _DOUBLE_ROOT_TOL * (b * b + 4.0 * lam4):
        return complex(-b / 2.0), complex(-b / 2.0), True
    root = complex(disc) ** 0.5
    return (-b + root) / 2.0, (-b - root) / 2.0, False


def characteristic_roots_1_m(
    params: RimParameters, *, curved: bool = True
) -> NDArray[np.complex128]:
    """Characteristic roots r of eqs. 2.3/2.7: r⁴ + (1/R² − N0/EI) r² + c/EI = 0.

    Parameters
    ----------
    params : RimParameters
        Rim; ``radius_m = inf`` or ``curved=False`` drops the curvature term.
    curved : bool
        Keep the 1/R² term (curved beam) or drop it (straight beam).

    Returns
    -------
    ndarray of complex, shape (4,)
        The four roots [1/m], sorted by real then imaginary part.
    """
    lam4 = params.foundation_n_per_m2 / params.bending_stiffness_n_m2
    q1, q2, _ = _squared_roots(_quartic_coefficient(params, curved), lam4)
    roots = np.array([q1**0.5, -(q1**0.5), q2**0.5, -(q2**0.5)], dtype=np.complex128)
    return np.sort_complex(roots)


def decay_ratio_and_length(params: RimParameters, *, curved: bool = True) -> tuple[float, float]:
    """δ and L of eq. 2.4, r = ±(δ ± i)/L, for a rim whose roots are complex (λR√2 > 1 at N0 = 0).

    Returns
    -------
    delta : float
        Ratio of decay to oscillation, δ = |Re r| / |Im r| (dimensionless).
    length_m : float
        L = 1/|Im r| [m]: the deflection oscillates as cos(s/L) and decays as exp(−δ s/L).

    Raises
    ------
    RimStabilityError
        If the roots are real or purely imaginary (no form ±(δ ± i)/L).
    """
    r = characteristic_roots_1_m(params, curved=curved)[0]
    scale = abs(r)
    if abs(r.real) <= 1e-12 * scale or abs(r.imag) <= 1e-12 * scale:
        raise RimStabilityError(
            f'roots must be complex with non-zero real and imaginary parts for eq. 2.4, got {r!r} '
            f'(λR√2 = {params.foundation_wavenumber_1_m * params.radius_m * math.sqrt(2):.4g})'
        )
    return abs(r.real) / abs(r.imag), 1.0 / abs(r.imag)


def _basis(b: float, lam4: float, half_length_m: float) -> list[_Basis]:
    """Exponential basis of r⁴ + b r² + λ⁴ = 0 anchored where each term is largest."""
    q1, q2, double = _squared_roots(b, lam4)
    roots: list[tuple[complex, int]] = []
    if double:
        for r in (q1**0.5, -(q1**0.5)):
            roots += [(r, 0), (r, 1)]
    else:
        roots = [(q1**0.5, 0), (-(q1**0.5), 0), (q2**0.5, 0), (-(q2**0.5), 0)]
    scale = lam4**0.25 + abs(b) ** 0.5
    basis: list[_Basis] = []
    for r, m in roots:
        decaying = r.real < -1e-12 * scale
        if math.isinf(half_length_m):
            if decaying:
                basis.append((r, m, 0.0))
        else:
            basis.append((r, m, 0.0 if r.real <= 0.0 else half_length_m))
    return basis


def _derivative(term: _Basis, order: int, s: NDArray[np.float64]) -> NDArray[np.complex128]:
    """d^order/ds^order of (s − s0)^m exp(r (s − s0)), m ∈ {0, 1}."""
    r, m, s0 = term
    u = s - s0
    e = np.exp(r * u)
    if m == 0:
        return np.asarray(r**order * e, dtype=np.complex128)
    lead = order * r ** (order - 1) if order > 0 else 0.0
    return np.asarray((r**order * u + lead) * e, dtype=np.complex128)


def _half_span(
    b: float, lam4: float, ei: float, force_n: float, half_length_m: float, s: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Solve the symmetric half-span problem (eq. 2.6) and evaluate w at 0 <= s <= half length."""
    basis = _basis(b, lam4, half_length_m)
    rows = [(1, 0.0, 0.0), (3, 0.0, force_n / (2.0 * ei))]
    if math.isinf(half_length_m):
        if len(basis) != 2:
            raise RimStabilityError(
                'the infinite beam has no decaying solution: normal_force_n must be > '
                f'-2*sqrt(c*EI) (b = {b:.6g} 1/m², 2λ² = {2.0 * math.sqrt(lam4):.6g} 1/m²)'
            )
    else:
        rows += [(1, half_length_m, 0.0), (3, half_length_m, 0.0)]
    matrix = np.array(
        [[_derivative(t, n, np.array([x]))[0] for t in basis] for n, x, _ in rows],
        dtype=np.complex128,
    )
    rhs = np.array([v for _, _, v in rows], dtype=np.complex128)
    if np.linalg.cond(matrix) > _MAX_CONDITION:
        raise RimStabilityError(
            'the rim sits on a buckling resonance (singular boundary-value problem): '
            f'b = {b:.6g} 1/m², λ⁴ = {lam4:.6g} 1/m⁴, half length = {half_length_m:.6g} m'
        )
    coeff = np.linalg.solve(matrix, rhs)
    w = sum(
        (c * _derivative(t, 0, s) for c, t in zip(coeff, basis, strict=True)),
        start=np.zeros(s.shape, dtype=np.complex128),
    )
    return np.ascontiguousarray(w.real, dtype=np.float64)


def _force(force_n: float) -> float:
    return check_finite('force_n', force_n)


def rim_deflection_m(
    params: RimParameters, force_n: float, angle_rad: ArrayLike, *, curved: bool = True
) -> NDArray[np.float64]:
    """Radial deflection w(Φ) of the closed rim under a radial contact force at Φ = 0 (Figs. 2–4).

    Solves eq. 2.7 with the boundary conditions 2.6 on the half rim 0 <= s <= πR and mirrors it.

    Parameters
    ----------
    params : RimParameters
        Rim; must have a finite radius (it sets the length 2πR of the closed rim).
    force_n : float
        Contact force F [N], positive towards the wheel centre.
    angle_rad : array_like, shape (n,) or scalar
        Angles Φ from the contact point [rad]; any value, wrapped to [−π, π].
    curved : bool
        True: curved beam (1/R² term kept). False: the seed's straight beam of the same length.

    Returns
    -------
    ndarray, shape of ``angle_rad``
        w [m], positive towards the wheel centre. ``c ∮ w ds = F`` (global equilibrium).

    Raises
    ------
    RimParameterError
        If the radius is infinite or the force or angles are not finite.
    RimStabilityError
        If the rim sits on a buckling resonance (compressive N0 too large).
    """
    if params.is_straight:
        raise RimParameterError(
            'params.radius_m must be finite for the closed rim, got inf '
            '(use infinite_beam_deflection_m for the unbounded straight beam)'
        )
    phi = np.asarray(angle_rad, dtype=np.float64)
    if not np.all(np.isfinite(phi)):
        raise RimParameterError('angle_rad must be finite everywhere')
    wrapped = np.abs(np.angle(np.exp(1j * phi)))
    lam4 = params.foundation_n_per_m2 / params.bending_stiffness_n_m2
    s = params.radius_m * wrapped.ravel()
    w = _half_span(
        _quartic_coefficient(params, curved),
        lam4,
        params.bending_stiffness_n_m2,
        _force(force_n),
        math.pi * params.radius_m,
        s,
    )
    return w.reshape(phi.shape)


def infinite_beam_deflection_m(
    params: RimParameters, force_n: float, x_m: ArrayLike
) -> NDArray[np.float64]:
    """Deflection of the infinite straight beam on the foundation under a point force at x = 0.

    ``EI w'''' − N0 w'' + c w = F δ(x)``; the curvature of ``params`` is ignored. For N0 = 0 this
    is Hetényi's closed form w = Fβ/(2c) e^{−β|x|}(cos βx + sin β|x|), β = (c/4EI)^{1/4}.

    Parameters
    ----------
    params : RimParameters
        Beam (EI, c, N0).
    force_n : float
        Point force F [N], positive in the direction of w.
    x_m : array_like
        Positions along the beam [m], finite.

    Returns
    -------
    ndarray, shape of ``x_m``
        w [m].

    Raises
    ------
    RimStabilityError
        If N0 <= −2√(cEI): the compressed beam has no decaying solution (it buckles).
    """
    x = np.asarray(x_m, dtype=np.float64)
    if not np.all(np.isfinite(x)):
        raise RimParameterError('x_m must be finite everywhere')
    lam4 = params.foundation_n_per_m2 / params.bending_stiffness_n_m2
    b = -params.normal_force_n / params.bending_stiffness_n_m2
    w = _half_span(
        b, lam4, params.bending_stiffness_n_m2, _force(force_n), math.inf, np.abs(x).ravel()
    )
    return w.reshape(x.shape)
