"""Tangential wheel–rail contact: creep forces behind one interface.

Every law is a function ``law(patch, xi_x, xi_y, spin_per_m) -> (fx_n, fy_n)`` of a
:class:`ContactPatch` (Hertz semi-axes, normal force, material, friction) and the creepages
ξx (longitudinal), ξy (lateral) [-] and the spin φ [1/m]; :data:`CREEP_LAWS` names them. Signs
follow Kalker: the force on the wheel opposes the creepage, Fx = -G c² C11 ξx in the linear range
(c = sqrt(ab), a along the rolling direction). All laws reduce to the linear law at small
creepage (Polach only for one creepage component at a time) and saturate at μN.

References: Kalker, Three-dimensional elastic bodies in rolling contact (1990), table E.3, and
Vehicle System Dynamics 11 (1982) 1-13 (FASTSIM); Shen, Hedrick, Elkins, VSD 12 (1983) 79-83;
Polach, VSD 33 Suppl. (1999) 728-739; REFERENCE.md §5. FASTSIM is also available in Kalker's
normalised variables (:func:`fastsim_normalised`), with the standard equal strips (default) or
the strip layout of Kalker's 1982 routine SIM (``layout='kalker1982'``).
"""

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from sim_core.errors import ContactError

__all__ = [
    'CREEP_LAWS',
    'FASTSIM_LAYOUTS',
    'ContactPatch',
    'creep_force',
    'fastsim',
    'fastsim_normalised',
    'kalker_coefficients',
    'kalker_linear',
    'polach',
    'shen_hedrick_elkins',
]

# Kalker (1990) table E.3: rows a/b = 0.1..1.0 then b/a = 0.9..0.1; for each of C11, C22, C23
# the values at Poisson's ratio ν = 0, 0.25, 0.5.
_KALKER_RATIO = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
_KALKER_TABLE = np.array(
    [
        # C11 (ν = 0, .25, .5)  C22                 C23
        [2.51, 3.31, 4.85, 2.51, 2.52, 2.53, 0.334, 0.473, 0.731],
        [2.59, 3.37, 4.81, 2.59, 2.63, 2.66, 0.483, 0.603, 0.809],
        [2.68, 3.44, 4.80, 2.68, 2.75, 2.81, 0.607, 0.715, 0.889],
        [2.78, 3.53, 4.82, 2.78, 2.88, 2.98, 0.720, 0.823, 0.977],
        [2.88, 3.62, 4.83, 2.88, 3.01, 3.14, 0.827, 0.929, 1.07],
        [2.98, 3.72, 4.91, 2.98, 3.14, 3.31, 0.930, 1.03, 1.18],
        [3.09, 3.81, 4.97, 3.09, 3.28, 3.48, 1.03, 1.14, 1.29],
        [3.19, 3.91, 5.05, 3.19, 3.41, 3.65, 1.13, 1.25, 1.40],
        [3.29, 4.01, 5.12, 3.29, 3.54, 3.82, 1.23, 1.36, 1.51],
        [3.40, 4.12, 5.20, 3.40, 3.67, 3.98, 1.33, 1.47, 1.63],
        [3.51, 4.22, 5.30, 3.51, 3.81, 4.16, 1.44, 1.59, 1.77],  # b/a = 0.9
        [3.65, 4.36, 5.42, 3.65, 3.99, 4.39, 1.58, 1.75, 1.94],
        [3.82, 4.54, 5.58, 3.82, 4.21, 4.67, 1.76, 1.95, 2.18],
        [4.06, 4.78, 5.80, 4.06, 4.50, 5.04, 2.01, 2.23, 2.50],
        [4.37, 5.10, 6.11, 4.37, 4.90, 5.56, 2.35, 2.62, 2.96],
        [4.84, 5.57, 6.57, 4.84, 5.48, 6.31, 2.88, 3.24, 3.70],
        [5.57, 6.34, 7.34, 5.57, 6.40, 7.51, 3.79, 4.32, 5.01],
        [6.96, 7.78, 8.82, 6.96, 8.14, 9.79, 5.72, 6.63, 7.89],
        [10.7, 11.7, 12.9, 10.7, 12.8, 16.0, 12.2, 14.6, 18.0],  # b/a = 0.1
    ]
)
_KALKER_TABLE.flags.writeable = False
_KALKER_NU = (0.0, 0.25, 0.5)


@dataclass(frozen=True, slots=True, kw_only=True)
class ContactPatch:
    """An elliptical contact: semi-axes a (rolling direction) and b [m], load, material, μ."""

    a_m: float
    b_m: float
    normal_force_n: float
    friction_coefficient: float = 0.3
    shear_modulus_pa: float = 8.0e10
    poisson_ratio: float = 0.28

    def __post_init__(self) -> None:
        for name in ('a_m', 'b_m', 'normal_force_n', 'friction_coefficient', 'shear_modulus_pa'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ContactError(f'{name} must be a real number, got {value!r}')
            if not (math.isfinite(value) and value > 0.0):
                raise ContactError(f'{name} must be finite and > 0, got {value!r}')
        if not 0.1 <= self.a_m / self.b_m <= 10.0:
            raise ContactError(
                f'a_m / b_m must be between 0.1 and 10 (Kalker table), got {self.a_m / self.b_m!r}'
            )
        if not 0.0 <= self.poisson_ratio <= 0.5:
            raise ContactError(f'poisson_ratio must be in [0, 0.5], got {self.poisson_ratio!r}')

    @property
    def c_m(self) -> float:
        """Geometric mean radius c = sqrt(ab) [m]."""
        return math.sqrt(self.a_m * self.b_m)


def kalker_coefficients(a_over_b: float, poisson_ratio: float) -> tuple[float, float, float]:
    """Kalker's C11, C22, C23 from table E.3: linear in min(a/b, b/a), parabolic in ν on 1/C."""
    if not 0.1 <= a_over_b <= 10.0:
        raise ContactError(f'a_over_b must be between 0.1 and 10, got {a_over_b!r}')
    if a_over_b <= 1.0:
        rows, key = _KALKER_TABLE[:10], a_over_b
    else:
        rows, key = _KALKER_TABLE[9:][::-1], 1.0 / a_over_b
    values = np.array([np.interp(key, _KALKER_RATIO, rows[:, k]) for k in range(9)])
    nu0, nu1, nu2 = _KALKER_NU
    nu = poisson_ratio
    basis = np.array(
        [
            (nu - nu1) * (nu - nu2) / ((nu0 - nu1) * (nu0 - nu2)),
            (nu - nu0) * (nu - nu2) / ((nu1 - nu0) * (nu1 - nu2)),
            (nu - nu0) * (nu - nu1) / ((nu2 - nu0) * (nu2 - nu1)),
        ]
    )
    inverse = (1.0 / values.reshape(3, 3)) @ basis
    c11, c22, c23 = (float(v) for v in 1.0 / inverse)
    return c11, c22, c23


def kalker_linear(
    patch: ContactPatch, xi_x: float, xi_y: float, spin_per_m: float
) -> tuple[float, float]:
    """Kalker's linear law: Fx = -G c² C11 ξx, Fy = -G c² (C22 ξy + c C23 φ)."""
    c11, c22, c23 = kalker_coefficients(patch.a_m / patch.b_m, patch.poisson_ratio)
    gc2 = patch.shear_modulus_pa * patch.c_m**2
    return -gc2 * c11 * xi_x, -gc2 * (c22 * xi_y + patch.c_m * c23 * spin_per_m)


def shen_hedrick_elkins(
    patch: ContactPatch, xi_x: float, xi_y: float, spin_per_m: float
) -> tuple[float, float]:
    """Shen–Hedrick–Elkins: the linear force scaled to μN(u - u²/3 + u³/27), u = F/(μN) < 3."""
    fx, fy = kalker_linear(patch, xi_x, xi_y, spin_per_m)
    limit = patch.friction_coefficient * patch.normal_force_n
    return saturate(
        0, fx, fy, xi_x, xi_y, spin_per_m, 0.0, 0.0, 0.0, patch.a_m, patch.b_m, limit, 0.0
    )


def polach(
    patch: ContactPatch, xi_x: float, xi_y: float, spin_per_m: float
) -> tuple[float, float]:
    """Polach (1999): F = (2Qf/π)(ε/(1+ε²) + atan ε) with the spin correction of the paper.

    The lateral creepage is augmented by the spin, ξyC = ξy + φa, only where that increases
    |ξy| (one public transcription has this inequality the wrong way round, which loses the
    force of pure spin); the spin force uses K_S = 1 + 6.3(1 - exp(-a/b)).
    """
    c11, c22, c23 = kalker_coefficients(patch.a_m / patch.b_m, patch.poisson_ratio)
    limit = patch.friction_coefficient * patch.normal_force_n
    return saturate(
        1, 0.0, 0.0, xi_x, xi_y, spin_per_m, c11, c22, c23, patch.a_m, patch.b_m, limit,
        patch.shear_modulus_pa,
    )  # fmt: skip


def saturate(
    law: int, fx: float, fy: float, xi_x: float, xi_y: float, spin: float, c11: float,
    c22: float, c23: float, a: float, b: float, mu_n: float, g: float,
) -> tuple[float, float]:  # fmt: skip
    """Saturated creep force (Fx, Fy) [N]: law 0 Shen–Hedrick–Elkins of the linear Kalker forces
    (fx, fy), law 1 Polach of the creepages ξx, ξy, the spin [1/m], Kalker's c11, c22, c23, the
    semi-axes a, b [m] and G [Pa]; μN [N] either way. The one Python copy, which the vehicles'
    references call (the compiled kernels have their own, tested against these)."""
    if law == 0:  # Shen–Hedrick–Elkins
        force = math.hypot(fx, fy)
        if force == 0.0:
            return 0.0, 0.0
        u = force / mu_n
        sat = mu_n * (u - u * u / 3.0 + u**3 / 27.0) if u < 3.0 else mu_n
        return fx * sat / force, fy * sat / force
    xi_yc = xi_y + spin * a if abs(xi_y + spin * a) > abs(xi_y) else xi_y
    s_c = math.hypot(xi_x, xi_yc)
    if s_c == 0.0:
        return 0.0, 0.0
    s = math.hypot(xi_x, xi_y)
    c_jj = math.hypot(c11 * xi_x / s, c22 * xi_y / s) if s > 0.0 else 0.0
    eps = 0.25 * g * math.pi * a * b * c_jj * s_c / mu_n
    total = 2.0 * mu_n / math.pi * (eps / (1.0 + eps * eps) + math.atan(eps))
    k_s = 1.0 + 6.3 * (1.0 - math.exp(-a / b))
    eps_m = 8.0 / 3.0 * g * b * math.sqrt(a * b) / mu_n * c23 * s_c / k_s
    delta = (eps_m**2 - 1.0) / (eps_m**2 + 1.0)
    k_m = (
        abs(eps_m) * (delta**3 / 3.0 - delta**2 / 2.0 + 1.0 / 6.0)
        - math.sqrt((1.0 - delta**2) ** 3) / 3.0
    )
    f_spin = -9.0 / 16.0 * a * mu_n * k_m * k_s * spin / s_c
    return -total * xi_x / s_c, -(total * xi_y / s_c + f_spin)


FASTSIM_LAYOUTS = ('uniform', 'kalker1982')
_MAX_HALVINGS = 30


def _fastsim_strips(
    ux: float, uy: float, fx: float, fy: float, strips: int, layout: str, tolerance: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Centres and widths of the strips y = const on the unit disc (normalised y = y/b).

    ``uniform``: ``strips`` strips of width 2/strips. ``kalker1982`` (Kalker 1982, routine SIM)
    puts floor(L strips/2) + 1 equal strips on a band of width L. When the spin dominates
    (|ux| < |fx| and |uy| <= |fy|) the longitudinal rigid slip ux - fx y changes sign on the
    line y0 = ux/fx inside the contact; each side of that line (L = 1 ∓ y0) is divided on its
    own, so that a strip boundary lies on the line, and the strip next to the line is halved,
    its inner half again, while half its width exceeds ``tolerance`` (Kalker's TOL; TOL = 3
    means no halving). Otherwise the whole width (L = 2) gets strips + 1 equal strips. The
    spin-dominated rule follows a public transcription of SIM; the strips + 1 rule is inferred
    from the 1982 test table, whose last row it reproduces (MY equal strips are 1.5e-3 off).
    """
    if layout == 'uniform' or not (abs(ux) < abs(fx) and abs(uy) <= abs(fy)):
        count = strips if layout == 'uniform' else strips + 1
        width = 2.0 / count
        centres = -1.0 + width * (np.arange(count, dtype=np.float64) + 0.5)
        return centres, np.full(count, width, dtype=np.float64)
    pole = ux / fx
    centre_list: list[float] = []
    width_list: list[float] = []
    for side in (1.0, -1.0):
        length = 1.0 - side * pole  # from the line y0 to the edge y = side
        count = math.floor(length * strips / 2.0) + 1
        width = length / count
        for k in range(count - 1):  # the outer strips, from the edge inwards
            centre_list.append(side * (1.0 - (k + 0.5) * width))
            width_list.append(width)
        inner = pole + side * width  # outer boundary of the strip next to the line
        halvings = 0
        while width / 2.0 > tolerance and halvings < _MAX_HALVINGS:
            width /= 2.0
            centre_list.append(inner - side * 0.5 * width)
            width_list.append(width)
            inner -= side * width
            halvings += 1
        centre_list.append(pole + side * 0.5 * width)
        width_list.append(width)
    return np.array(centre_list, dtype=np.float64), np.array(width_list, dtype=np.float64)


def fastsim_normalised(
    ux: float,
    uy: float,
    fx: float,
    fy: float,
    *,
    strips: int = 5,
    elements: int = 5,
    layout: str = 'uniform',
    tolerance: float = 3.0,
) -> tuple[float, float]:
    """FASTSIM in Kalker's normalised variables: total traction (Tx, Ty) = (Fx, Fy)/(μN).

    The contact is the unit disc (x = x/a, y = y/b), the traction bound the parabola
    1 - x² - y² (traction scaled by μ p0, p0 = 2N/(πab)), and the rigid slip, scaled the same
    way, is (ux - fx y, uy + fy x): ux = a ξ/(μ p0 L1), uy = a η/(μ p0 L2), fx = a b φ/(μ p0 L3),
    fy = a² φ/(μ p0 L3) (so fy/fx = a/b). Each strip y = const has ``elements`` equal cells;
    the traction at the cell centres builds up from the leading edge x = sqrt(1 - y²),
    p ← p - w(x_mid) Δx (half a cell for the first, the slip taken midway along the step),
    and is scaled back onto the bound where it exceeds it; T = Σ p Δx Δy / (π/2). The sign is
    that of the force on the wheel (opposing the slip); Kalker's 1982 table lists -Tx, +Ty.
    ``layout`` picks the strips (:func:`_fastsim_strips`): ``uniform`` (standard, ``strips``
    equal strips) or ``kalker1982`` (strips aligned with the line of zero longitudinal slip
    and refined there down to ``tolerance``, as in Kalker's 1982 routine SIM).
    """
    for name, value in (('ux', ux), ('uy', uy), ('fx', fx), ('fy', fy)):
        if not math.isfinite(value):
            raise ContactError(f'{name} must be finite, got {value!r}')
    if strips < 1 or elements < 1:
        raise ContactError(f'strips and elements must be >= 1, got {strips}, {elements}')
    if layout not in FASTSIM_LAYOUTS:
        raise ContactError(f'layout must be one of {list(FASTSIM_LAYOUTS)}, got {layout!r}')
    if not (math.isfinite(tolerance) and tolerance > 0.0):
        raise ContactError(f'tolerance must be finite and > 0, got {tolerance!r}')
    y, dy = _fastsim_strips(ux, uy, fx, fy, strips, layout, tolerance)
    half = np.sqrt(1.0 - y * y)  # leading edge x = half, trailing edge x = -half
    dx = 2.0 * half / elements
    slip_x = ux - fx * y
    px = np.zeros_like(y)
    py = np.zeros_like(y)
    tx = ty = 0.0
    previous = half
    for i in range(elements):
        centre = half - (i + 0.5) * dx
        step = previous - centre
        px = px - slip_x * step
        py = py - (uy + fy * 0.5 * (previous + centre)) * step
        bound = 1.0 - centre * centre - y * y
        traction = np.hypot(px, py)
        scale = np.where(traction > bound, bound / np.where(traction > 0.0, traction, 1.0), 1.0)
        px, py = px * scale, py * scale
        tx += float(np.sum(px * dx * dy))
        ty += float(np.sum(py * dx * dy))
        previous = centre
    return tx / (0.5 * math.pi), ty / (0.5 * math.pi)


def fastsim(
    patch: ContactPatch,
    xi_x: float,
    xi_y: float,
    spin_per_m: float,
    *,
    strips: int = 40,
    elements: int = 40,
    layout: str = 'uniform',
    tolerance: float = 3.0,
) -> tuple[float, float]:
    """Kalker's FASTSIM with a parabolic traction bound on ``strips`` × ``elements`` cells.

    The surface flexibilities L1 = 8a/(3G C11), L2 = 8a/(3G C22), L3 = πa sqrt(a/b)/(4G C23)
    make it exact to Kalker's linear law at small creepage; in each strip the traction builds
    up from the leading edge, p ← p - w dx with the rigid slip w = (ξx/L1 - φy/L3, ξy/L2 + φx/L3),
    and is cut to the bound μ p_z where it exceeds it. The work is done in Kalker's normalised
    variables by :func:`fastsim_normalised`; ``layout='uniform'`` (default) is the standard
    algorithm with equal strips, ``layout='kalker1982'`` the strip layout of Kalker's 1982
    routine SIM (strips aligned with the line of zero longitudinal slip, refined there down to
    ``tolerance`` in units of b).
    """
    if strips < 2 or elements < 2:
        raise ContactError(f'strips and elements must be >= 2, got {strips}, {elements}')
    a, b, g = patch.a_m, patch.b_m, patch.shear_modulus_pa
    c11, c22, c23 = kalker_coefficients(a / b, patch.poisson_ratio)
    l1, l2 = 8.0 * a / (3.0 * g * c11), 8.0 * a / (3.0 * g * c22)
    l3 = math.pi * a * math.sqrt(a / b) / (4.0 * g * c23)
    limit = patch.friction_coefficient * patch.normal_force_n
    mu_p0 = limit / (0.5 * math.pi * a * b)  # μ × peak of the parabolic pressure
    tx, ty = fastsim_normalised(
        a * xi_x / (mu_p0 * l1),
        a * xi_y / (mu_p0 * l2),
        a * b * spin_per_m / (mu_p0 * l3),
        a * a * spin_per_m / (mu_p0 * l3),
        strips=strips,
        elements=elements,
        layout=layout,
        tolerance=tolerance,
    )
    return limit * tx, limit * ty


CreepLaw = Callable[[ContactPatch, float, float, float], tuple[float, float]]

CREEP_LAWS: Mapping[str, CreepLaw] = MappingProxyType(
    {
        'kalker': kalker_linear,
        'shen_hedrick_elkins': shen_hedrick_elkins,
        'polach': polach,
        'fastsim': fastsim,
    }
)


def creep_force(
    law: str, patch: ContactPatch, xi_x: float, xi_y: float, spin_per_m: float
) -> tuple[float, float]:
    """Creep force (Fx, Fy) [N] on the wheel by the law named in :data:`CREEP_LAWS`."""
    try:
        function = CREEP_LAWS[law]
    except KeyError:
        raise ContactError(f'law must be one of {sorted(CREEP_LAWS)}, got {law!r}') from None
    for name, value in (('xi_x', xi_x), ('xi_y', xi_y), ('spin_per_m', spin_per_m)):
        if not math.isfinite(value):
            raise ContactError(f'{name} must be finite, got {value!r}')
    return function(patch, xi_x, xi_y, spin_per_m)
