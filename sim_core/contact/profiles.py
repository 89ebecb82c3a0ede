"""Wheel and rail profiles as validated value objects, and the built-in profiles.

A profile is a single-valued curve z(y) in its own cross-section frame, in metres:

* ``y`` lateral, positive toward the **field side** (away from the track centre);
* ``z`` up.

A *wheel* profile has its origin on the tape circle, so the rolling radius at ``y`` is
``r0 - z(y)`` (the flange, at negative ``y``, has negative ``z``: a larger radius). A *rail*
profile has any origin; the contact geometry places it by its top and its gauge point. The right
side of the track is the mirror image, so one profile serves both sides.

Built in: S1002 (EN 13715) from its piecewise definition, 60E1 (EN 13674-1) from its tangent arcs
with a cant parameter, and analytic profiles for checks (cone, toroid, circular head, knife edge).
The loaders of profile files are in :mod:`sim_core.contact.profile_files`.
"""

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from sim_core.errors import ProfileError

__all__ = [
    'CANT_1_IN_20',
    'CANT_1_IN_40',
    'Profile',
    'circular_rail',
    'conical_wheel',
    'knife_edge_rail',
    'rail_60e1',
    'toroidal_wheel',
    'wheel_s1002',
]

ProfileKind = Literal['wheel', 'rail']

CANT_1_IN_20 = math.atan(1.0 / 20.0)
CANT_1_IN_40 = math.atan(1.0 / 40.0)

# A real wheel or rail profile spans 20 mm to 0.4 m laterally; outside that the unit is wrong.
_MIN_EXTENT_M = 0.02
_MAX_EXTENT_M = 0.4

# S1002 (EN 13715 / UIC 510-2), REFERENCE.md §2: F(S) [mm] above the tape circle radius, S [mm]
# from the tape circle toward the field side. Sections A..H, lower bounds of S for each.
# fmt: off
_S1002_BREAKS_MM = (60.0, 32.15796, -26.0, -35.0, -38.426669071, -39.764473993, -49.662510381,
                    -62.764705882, -70.0)
_S1002_A = (1.364323640, 0.066666667)  # F = AA - BA*S
# Sections B (S^0..S^8) and C (S^0..S^7) as polynomial coefficients, signs of the definition
# folded in: F = AB - BB*S + CB*S^2 - ... and F = -AC - BC*S - CC*S^2 - ...
_S1002_B = (0.0, -3.358537058e-02, 1.565681624e-03, -2.810427944e-05, 5.844240864e-08,
            -1.562379023e-08, 5.309217349e-15, -5.957839843e-12, 2.646656573e-13)
_S1002_C = (-4.320221063e03, -1.038384026e03, -1.065501873e02, -6.051367875, -2.054332446e-01,
            -4.169739389e-03, -4.687195829e-05, -2.252755540e-07)
# fmt: on
_S1002_D = (16.446, 13.0, 26.210665)  # F = AD - sqrt(BD^2 - (S + CD)^2)
_S1002_E = (93.576667419, 2.747477419)  # F = -AE - BE*S
_S1002_F = (8.834924130, 20.0, 58.558326413)  # F = AF + sqrt(BF^2 - (S + CF)^2)
_S1002_G = (16.0, 12.0, 55.0)
_S1002_H = (9.519259302, 20.5, 49.5)

# 60E1 rail head, EN 13674-1 (REFERENCE.md §3), upright, mm: (q_from, q_to, q_centre, h_centre, R)
# for the arcs on one side of the rail axis, then a straight 1:20 flank from (35.99981, -14.29996).
_RAIL_60E1_ARCS_MM = (
    (0.0, 10.228, 0.0, -300.0, 300.0),
    (10.228, 26.0265, 7.50053, -80.12790, 80.0),
    (26.0265, 35.99981, 23.01603, -14.94915, 13.0),
)
_RAIL_60E1_FLANK_START_MM = (35.99981, -14.29996)
_RAIL_60E1_DEPTH_MM = 36.0  # the head is described down to this depth below the crown


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class Profile:
    """A single-valued wheel or rail profile z(y), interpolated by a cubic spline.

    Parameters
    ----------
    y_m : array_like, shape (n,)
        Lateral coordinate [m], strictly increasing, positive toward the field side.
    z_m : array_like, shape (n,)
        Height [m], positive up. For a wheel, ``z(0) = 0`` on the tape circle.
    kind : {'wheel', 'rail'}
    name : str
        Where the profile came from (shown in error messages).
    """

    y_m: NDArray[np.float64]
    z_m: NDArray[np.float64]
    kind: ProfileKind
    name: str = 'profile'
    _spline: CubicSpline = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.kind not in ('wheel', 'rail'):
            raise ProfileError(f"kind must be 'wheel' or 'rail', got {self.kind!r}")
        y = _readonly(self.y_m)
        z = _readonly(self.z_m)
        if y.ndim != 1 or y.shape != z.shape or y.size < 4:
            raise ProfileError(
                f'{self.name}: y_m and z_m must be 1-D of equal length >= 4, '
                f'got shapes {y.shape} and {z.shape}'
            )
        bad = np.flatnonzero(~(np.isfinite(y) & np.isfinite(z)))
        if bad.size:
            raise ProfileError(
                f'{self.name}: point {bad[0]} is not finite ({y[bad[0]]}, {z[bad[0]]})'
            )
        step = np.diff(y)
        if np.any(step <= 0.0):
            i = int(np.flatnonzero(step <= 0.0)[0]) + 1
            raise ProfileError(
                f'{self.name}: profile is not single-valued in y: point {i} (y = {y[i]!r} m) '
                f'does not lie beyond point {i - 1} (y = {y[i - 1]!r} m)'
            )
        extent = float(y[-1] - y[0])
        if not _MIN_EXTENT_M <= extent <= _MAX_EXTENT_M:
            raise ProfileError(
                f'{self.name}: lateral extent must be between {_MIN_EXTENT_M} and '
                f'{_MAX_EXTENT_M} m, got {extent!r} m (wrong unit?)'
            )
        object.__setattr__(self, 'y_m', y)
        object.__setattr__(self, 'z_m', z)
        object.__setattr__(self, '_spline', CubicSpline(y, z, bc_type='natural'))

    def __repr__(self) -> str:
        return (
            f'Profile(kind={self.kind!r}, name={self.name!r}, n={self.y_m.size}, '
            f'y=[{self.y_m[0]:.4g}, {self.y_m[-1]:.4g}] m)'
        )

    def z(self, y_m: ArrayLike, nu: int = 0) -> NDArray[np.float64]:
        """Height z [m] (``nu=0``), slope dz/dy (``nu=1``) or dz²/dy² [1/m] (``nu=2``) at y_m."""
        return np.asarray(self._spline(np.asarray(y_m, dtype=np.float64), nu), dtype=np.float64)

    def curvature(self, y_m: ArrayLike) -> NDArray[np.float64]:
        """Signed curvature κ = z''/(1 + z'²)^1.5 [1/m] of the curve at y_m (> 0: bends upward)."""
        d1 = self.z(y_m, 1)
        return self.z(y_m, 2) / (1.0 + d1 * d1) ** 1.5

    def rotated(self, angle_rad: float) -> 'Profile':
        """The profile rotated by ``angle_rad`` about its origin (positive: field side up)."""
        c, s = math.cos(angle_rad), math.sin(angle_rad)
        y = c * self.y_m - s * self.z_m
        z = s * self.y_m + c * self.z_m
        return Profile(
            y_m=y, z_m=z, kind=self.kind, name=f'{self.name} rotated {angle_rad:.5g} rad'
        )


def _readonly(value: ArrayLike) -> NDArray[np.float64]:
    array = np.array(value, dtype=np.float64)
    array.flags.writeable = False
    return array


def _s1002_radius_offset_mm(s_mm: NDArray[np.float64]) -> NDArray[np.float64]:
    """S1002 F(S) [mm] on S [mm] (REFERENCE.md §2); NaN outside -70 <= S <= 60."""
    s = np.asarray(s_mm, dtype=np.float64)
    f = np.full_like(s, np.nan)
    b = _S1002_BREAKS_MM
    sections = [
        _S1002_A[0] - _S1002_A[1] * s,
        np.polynomial.polynomial.polyval(s, _S1002_B),
        np.polynomial.polynomial.polyval(s, _S1002_C),
        _S1002_D[0] - np.sqrt(np.maximum(_S1002_D[1] ** 2 - (s + _S1002_D[2]) ** 2, 0.0)),
        -_S1002_E[0] - _S1002_E[1] * s,
        _S1002_F[0] + np.sqrt(np.maximum(_S1002_F[1] ** 2 - (s + _S1002_F[2]) ** 2, 0.0)),
        _S1002_G[0] + np.sqrt(np.maximum(_S1002_G[1] ** 2 - (s + _S1002_G[2]) ** 2, 0.0)),
        _S1002_H[0] + np.sqrt(np.maximum(_S1002_H[1] ** 2 - (s + _S1002_H[2]) ** 2, 0.0)),
    ]
    for k, values in enumerate(sections):
        inside = (s <= b[k]) & (s >= b[k + 1])
        f = np.where(inside & np.isnan(f), values, f)
    return f


def wheel_s1002(*, spacing_m: float = 5e-5) -> Profile:
    """S1002 wheel profile (EN 13715), sampled every ``spacing_m`` over -70 <= S <= 60 mm.

    The flange back is at y = -70 mm, flange height 28 mm at y = -55 mm, tread slope 1:15 beyond
    y = 32.158 mm (REFERENCE.md §2).
    """
    if not 1e-6 <= spacing_m <= 1e-3:
        raise ProfileError(f'spacing_m must be between 1e-6 and 1e-3 m, got {spacing_m!r}')
    n = round(0.130 / spacing_m) + 1
    s_mm = np.linspace(-70.0, 60.0, n)
    return Profile(
        y_m=s_mm * 1e-3, z_m=-_s1002_radius_offset_mm(s_mm) * 1e-3, kind='wheel', name='S1002'
    )


def rail_60e1(*, cant_rad: float = CANT_1_IN_40, spacing_m: float = 5e-5) -> Profile:
    """60E1 (UIC60) rail head from its tangent arcs (EN 13674-1), canted toward the track centre.

    Parameters
    ----------
    cant_rad : float
        Rail inclination [rad]: :data:`CANT_1_IN_40`, :data:`CANT_1_IN_20` or 0 (upright). The
        head is rotated about the crown point so that the gauge side goes down.
    spacing_m : float
        Lateral sampling of the arcs [m].
    """
    if not -0.1 <= cant_rad <= 0.1:
        raise ProfileError(f'cant_rad must be between -0.1 and 0.1 rad, got {cant_rad!r}')
    if not 1e-6 <= spacing_m <= 1e-3:
        raise ProfileError(f'spacing_m must be between 1e-6 and 1e-3 m, got {spacing_m!r}')
    step_mm = spacing_m * 1e3
    q_parts, h_parts = [], []
    for q0, q1, qc, hc, radius in _RAIL_60E1_ARCS_MM:
        q = np.arange(q0, q1, step_mm)
        q_parts.append(q)
        h_parts.append(hc + np.sqrt(radius**2 - (q - qc) ** 2))
    qf, hf = _RAIL_60E1_FLANK_START_MM
    h_flank = np.linspace(hf, -_RAIL_60E1_DEPTH_MM, 80)
    q_parts.append(qf + (hf - h_flank) / 20.0)  # 1:20 from vertical, widening downward
    h_parts.append(h_flank)
    q_half = np.concatenate(q_parts)
    h_half = np.concatenate(h_parts)
    q_mm = np.concatenate([-q_half[:0:-1], q_half])
    h_mm = np.concatenate([h_half[:0:-1], h_half])
    upright = Profile(y_m=q_mm * 1e-3, z_m=h_mm * 1e-3, kind='rail', name='60E1')
    if cant_rad == 0.0:
        return upright
    c, s = math.cos(cant_rad), math.sin(cant_rad)
    y, z = c * upright.y_m - s * upright.z_m, s * upright.y_m + c * upright.z_m
    # At 1:20 the gauge-side 1:20 flank becomes vertical: keep the single-valued part only.
    top = int(np.argmax(z))
    rising = np.diff(y) > 1e-7
    first = top - int(np.argmin(rising[:top][::-1])) if not np.all(rising[:top]) else 0
    last = top + int(np.argmin(rising[top:])) if not np.all(rising[top:]) else y.size - 1
    name = f'60E1 cant {cant_rad:.5g} rad'
    return Profile(y_m=y[first : last + 1], z_m=z[first : last + 1], kind='rail', name=name)


def conical_wheel(*, conicity: float, y_min_m: float = -0.07, y_max_m: float = 0.06) -> Profile:
    """A cone of ``conicity`` = tan γ (radius r0 - conicity·y), without flange."""
    if not 0.0 < conicity < 1.0:
        raise ProfileError(f'conicity must be between 0 and 1, got {conicity!r}')
    y = np.linspace(y_min_m, y_max_m, 261)
    return Profile(y_m=y, z_m=conicity * y, kind='wheel', name=f'cone {conicity:g}')


def toroidal_wheel(
    *, radius_m: float, cone_angle_rad: float, y_min_m: float = -0.05, y_max_m: float = 0.05
) -> Profile:
    """A hollow (concave) tread: a circular arc of ``radius_m`` tangent on the tape circle to the
    cone of half-angle ``cone_angle_rad``; its centre is at (R sin α, -R cos α).
    """
    if not 0.05 <= radius_m <= 10.0:
        raise ProfileError(f'radius_m must be between 0.05 and 10 m, got {radius_m!r}')
    if not 0.0 <= cone_angle_rad < 0.5:
        raise ProfileError(f'cone_angle_rad must be in [0, 0.5), got {cone_angle_rad!r}')
    yc, zc = radius_m * math.sin(cone_angle_rad), -radius_m * math.cos(cone_angle_rad)
    y = np.linspace(y_min_m, y_max_m, 2001)
    z = zc + np.sqrt(radius_m**2 - (y - yc) ** 2)
    return Profile(y_m=y, z_m=z, kind='wheel', name=f'toroid R={radius_m:g} m')


def circular_rail(
    *, radius_m: float, cant_rad: float = 0.0, half_angle_rad: float = 1.2, depth_m: float = 0.03
) -> Profile:
    """A circular rail head of ``radius_m`` centred at (0, -R), over ±``half_angle_rad`` from the
    top, continued by tangent straight flanks down to ``depth_m``; canted by ``cant_rad``.
    """
    if not 1e-4 <= radius_m <= 2.0:
        raise ProfileError(f'radius_m must be between 1e-4 and 2 m, got {radius_m!r}')
    if not 0.1 <= half_angle_rad < 1.5:
        raise ProfileError(f'half_angle_rad must be in [0.1, 1.5), got {half_angle_rad!r}')
    theta = np.linspace(0.0, half_angle_rad, 801)
    yq, zq = radius_m * np.sin(theta), radius_m * (np.cos(theta) - 1.0)
    z_end = float(zq[-1])
    if depth_m <= -z_end:
        raise ProfileError(f'depth_m must exceed the arc depth {-z_end!r} m, got {depth_m!r}')
    z_flank = np.linspace(z_end, -depth_m, 41)[1:]
    y_flank = yq[-1] + (z_end - z_flank) / math.tan(half_angle_rad)
    y_half = np.concatenate([yq, y_flank])
    z_half = np.concatenate([zq, z_flank])
    profile = Profile(
        y_m=np.concatenate([-y_half[:0:-1], y_half]),
        z_m=np.concatenate([z_half[:0:-1], z_half]),
        kind='rail',
        name=f'circular head R={radius_m:g} m',
    )
    return profile if cant_rad == 0.0 else profile.rotated(cant_rad)


def knife_edge_rail(*, edge_radius_m: float = 2e-4) -> Profile:
    """A knife-edge rail: a circular head of tiny ``edge_radius_m`` (the limit ρ_r → 0)."""
    return circular_rail(radius_m=edge_radius_m, half_angle_rad=1.0, depth_m=0.025)
