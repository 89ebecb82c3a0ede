"""Hertz normal contact of wheel and rail: ellipse semi-axes, penetration and normal stiffness.

The undeformed separation near the contact point is h = A x² + B y² (x rolling direction, y
lateral in the contact plane). With g = minor/major, e² = 1 - g² and the complete elliptic
integrals K(e), E(e) (computed, not tabulated), the ellipse shape follows from

    B/A (or A/B) = [E/(1 - e²) - K] / (K - E),

and with ρ = 2/(A + B), c = sqrt(ab) and the contact modulus 1/E* = (1-ν₁²)/E₁ + (1-ν₂²)/E₂:

    c³ = 3 N ρ E(e) / (4π E* sqrt(g)),   major = c/sqrt(g),   minor = c sqrt(g),
    δ = minor² (A + B) K(e)/E(e),   p_max = 3N / (2π a b),   N ∝ δ^1.5.

The major axis lies along the direction of the smaller curvature sum. The classic coefficients
m, n (a = m [3N/(4E*(A+B))]^(1/3), b = n [...]^(1/3)) are returned by :func:`hertz_m_n`.

References: Johnson, Contact Mechanics (1985) §4.2; REFERENCE.md §5.
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ellipe, ellipk

from sim_core.errors import ContactError

__all__ = [
    'STEEL_POISSON_RATIO',
    'STEEL_YOUNGS_MODULUS_PA',
    'HertzContact',
    'contact_modulus',
    'curvature_sums',
    'hertz_contact',
    'hertz_m_n',
    'hertz_normal_force',
]

Array = NDArray[np.float64]

# Rail and wheel steel (EN 13674-1 / EN 13262 typical values).
STEEL_YOUNGS_MODULUS_PA = 2.1e11
STEEL_POISSON_RATIO = 0.28


def contact_modulus(
    youngs_modulus_pa: float = STEEL_YOUNGS_MODULUS_PA, poisson_ratio: float = STEEL_POISSON_RATIO
) -> float:
    """E* [Pa] of two bodies of the same material: E / (2 (1 - ν²))."""
    if not (math.isfinite(youngs_modulus_pa) and youngs_modulus_pa > 0.0):
        raise ContactError(f'youngs_modulus_pa must be > 0, got {youngs_modulus_pa!r}')
    if not 0.0 <= poisson_ratio < 0.5:
        raise ContactError(f'poisson_ratio must be in [0, 0.5), got {poisson_ratio!r}')
    return youngs_modulus_pa / (2.0 * (1.0 - poisson_ratio**2))


def curvature_sums(
    *,
    rolling_radius_m: ArrayLike,
    contact_angle_rad: ArrayLike,
    wheel_curvature_per_m: ArrayLike,
    rail_curvature_per_m: ArrayLike,
) -> tuple[Array, Array]:
    """A (rolling direction) and B (lateral) [1/m] of a wheel–rail contact on straight track.

    A = cos δ / (2 r), B = (κ_wheel + κ_rail) / 2, with δ the contact angle relative to the
    wheel's radial direction (the wheelset-frame angle) and the lateral profile curvatures
    positive when convex (as in :class:`~sim_core.contact.geometry.ContactGeometry`).
    """
    r = np.asarray(rolling_radius_m, dtype=np.float64)
    a_sum = np.cos(np.asarray(contact_angle_rad, dtype=np.float64)) / (2.0 * r)
    b_sum = 0.5 * (np.asarray(wheel_curvature_per_m) + np.asarray(rail_curvature_per_m))
    return np.asarray(a_sum, dtype=np.float64), np.asarray(b_sum, dtype=np.float64)


def _shape(ratio: Array) -> tuple[Array, Array, Array]:
    """g = minor/major, K(e), E(e) for curvature ratios max/min >= 1 (vectorised bisection)."""
    low = np.full_like(ratio, -20.0)  # log g
    high = np.zeros_like(ratio)
    for _ in range(64):
        mid = 0.5 * (low + high)
        g = np.exp(mid)
        m = -np.expm1(2.0 * mid)  # 1 - g², accurate near g = 1
        k, e = ellipk(m), ellipe(m)
        with np.errstate(divide='ignore', invalid='ignore'):
            value = (e / (g * g) - k) / (k - e)  # decreases from inf (g → 0) to 1 (g = 1)
        too_round = ~(value >= ratio)
        high = np.where(too_round, mid, high)
        low = np.where(too_round, low, mid)
    g = np.where(ratio <= 1.0 + 1e-12, 1.0, np.exp(0.5 * (low + high)))
    m = 1.0 - g * g
    return g, ellipk(m), ellipe(m)


def hertz_m_n(curvature_a_per_m: ArrayLike, curvature_b_per_m: ArrayLike) -> tuple[Array, Array]:
    """Hertz coefficients m (major) and n (minor) for the curvature sums A, B (any scale).

    For cos θ = |B - A|/(A + B): θ = 30° gives m = 2.731, n = 0.493; θ = 90° gives 1, 1.
    """
    a_sum, b_sum = _validated_sums(curvature_a_per_m, curvature_b_per_m)
    g, _, e = _shape(np.maximum(a_sum, b_sum) / np.minimum(a_sum, b_sum))
    m = np.cbrt(2.0 * e / (math.pi * g * g))
    return m, m * g


def _validated_sums(a: ArrayLike, b: ArrayLike) -> tuple[Array, Array]:
    a_sum = np.asarray(a, dtype=np.float64)
    b_sum = np.asarray(b, dtype=np.float64)
    if not (np.all(np.isfinite(a_sum)) and np.all(np.isfinite(b_sum))):
        raise ContactError('curvature sums must be finite')
    if np.any(a_sum <= 0.0) or np.any(b_sum <= 0.0):
        raise ContactError(
            'curvature sums A and B must be > 0 (non-conformal contact), got '
            f'A = {np.min(a_sum)!r}, B = {np.min(b_sum)!r} 1/m: conformal or concave contact '
            'is outside Hertz theory'
        )
    return a_sum, b_sum


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class HertzContact:
    """Hertz contact ellipse; each field has the broadcast shape of the inputs.

    Attributes
    ----------
    a_m, b_m : ndarray
        Semi-axes along the rolling direction and laterally [m].
    penetration_m : ndarray
        Approach δ of the two bodies [m].
    stiffness_n_per_m : ndarray
        Tangent normal stiffness dN/dδ = 1.5 N/δ [N/m].
    max_pressure_pa : ndarray
        Peak pressure 3N/(2πab) [Pa].
    """

    a_m: Array
    b_m: Array
    penetration_m: Array
    stiffness_n_per_m: Array
    max_pressure_pa: Array


def hertz_contact(
    *,
    normal_force_n: ArrayLike,
    curvature_a_per_m: ArrayLike,
    curvature_b_per_m: ArrayLike,
    contact_modulus_pa: float | None = None,
) -> HertzContact:
    """Hertz ellipse for normal force N [N] and curvature sums A (rolling), B (lateral) [1/m].

    ``contact_modulus_pa`` is E* (default: steel on steel, E = 210 GPa, ν = 0.28).
    """
    a_sum, b_sum = _validated_sums(curvature_a_per_m, curvature_b_per_m)
    force = np.asarray(normal_force_n, dtype=np.float64)
    if not np.all(np.isfinite(force)) or np.any(force <= 0.0):
        raise ContactError(f'normal_force_n must be finite and > 0, got {normal_force_n!r}')
    modulus = contact_modulus() if contact_modulus_pa is None else contact_modulus_pa
    if not (math.isfinite(modulus) and modulus > 0.0):
        raise ContactError(f'contact_modulus_pa must be > 0, got {contact_modulus_pa!r}')
    g, k, e = _shape(np.maximum(a_sum, b_sum) / np.minimum(a_sum, b_sum))
    rho = 2.0 / (a_sum + b_sum)
    c = np.cbrt(3.0 * force * rho * e / (4.0 * math.pi * modulus * np.sqrt(g)))
    major, minor = c / np.sqrt(g), c * np.sqrt(g)
    along_x = a_sum <= b_sum  # the major axis lies along the smaller curvature sum
    a_m = np.where(along_x, major, minor)
    b_m = np.where(along_x, minor, major)
    penetration = minor**2 * (a_sum + b_sum) * k / e
    return HertzContact(
        a_m=a_m,
        b_m=b_m,
        penetration_m=penetration,
        stiffness_n_per_m=1.5 * force / penetration,
        max_pressure_pa=3.0 * force / (2.0 * math.pi * a_m * b_m),
    )


def hertz_normal_force(
    *,
    penetration_m: ArrayLike,
    curvature_a_per_m: ArrayLike,
    curvature_b_per_m: ArrayLike,
    contact_modulus_pa: float | None = None,
) -> Array:
    """Normal force N = N₁ (δ/δ₁)^1.5 [N] for penetration δ [m] (0 where δ <= 0: no contact)."""
    delta = np.asarray(penetration_m, dtype=np.float64)
    if not np.all(np.isfinite(delta)):
        raise ContactError(f'penetration_m must be finite, got {penetration_m!r}')
    unit = hertz_contact(
        normal_force_n=1.0,
        curvature_a_per_m=curvature_a_per_m,
        curvature_b_per_m=curvature_b_per_m,
        contact_modulus_pa=contact_modulus_pa,
    )
    return np.asarray(np.maximum(delta, 0.0) / unit.penetration_m, dtype=np.float64) ** 1.5
