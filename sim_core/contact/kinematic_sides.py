"""Wheel and rail of one side of a wheelset about its central contact point (seed 000 §2.1).

The kinematic wheelset of :mod:`sim_core.kinematic_wheelset` sees each side through
:class:`SideGeometry`: the wheel radius r(u) and rail height h(q) with two derivatives, in
outward coordinates u (wheel) and q (rail) from the central contact point, r(0) = r0,
r'(0) = -tan α, h(0) = 0, h'(0) = tan α. :class:`ToroidalSide` is the analytic toroidal wheel on a
circular rail head of seed 000 §2.3 (and its cone and knife-edge limits), :class:`ProfileSide` a
tabulated :class:`~sim_core.contact.profiles.Profile` pair. The closed forms of seed 000 Eqs. (22)-(23)
are here for comparison with the numerical model.

References: Meijaard (2016), seed 000, Eqs. (3)-(4), (21)-(23).
"""

import bisect
import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from scipy.interpolate import CubicSpline

from sim_core.contact.geometry import (
    ContactGeometry,
    TrackDimensions,
    WheelsetDimensions,
    build_contact_geometry,
)
from sim_core.contact.profiles import Profile
from sim_core.errors import ContactError, ParameterError
from sim_core.validate import finite, positive

__all__ = [
    'Derivatives',
    'ProfileSide',
    'SideGeometry',
    'ToroidalSide',
    'closed_form_equivalent_conicity',
    'closed_form_linear_wavelength_m',
]

#: A function value with its first and second derivative.
Derivatives = tuple[float, float, float]


class SideGeometry(Protocol):
    """Wheel and rail of one side about their central contact point (seed 000 §2.1)."""

    @property
    def contact_half_distance_m(self) -> float:
        """b: lateral distance of the central contact point from the wheelset centre [m]."""
        ...

    @property
    def rolling_radius_m(self) -> float:
        """r0 = r(0): wheel radius at the central contact point [m]."""
        ...

    @property
    def knife_edge(self) -> bool:
        """True if the rail is a knife edge (ρr = 0): contact at its fixed edge q = 0."""
        ...

    def wheel(self, u_m: float) -> Derivatives:
        """r(u), r'(u), r''(u) at the outward wheel coordinate u [m]."""
        ...

    def rail(self, q_m: float) -> Derivatives:
        """h(q), h'(q), h''(q) at the outward rail coordinate q [m] (z up)."""
        ...

    def contact_guess_m(self, y_m: float) -> float | None:
        """u of the zero-yaw contact at the displacement y toward this side, if tabulated.

        Lets the Newton iteration follow a jump of the contact point (two-point contact) that
        a continuation from the previous solution would miss; None: continue smoothly.
        """
        ...


def _arc(radius: float, offset: float, x: float, sign: float) -> Derivatives:
    """sign·(√(ρ² - (x - offset)²)) with its first two derivatives; ContactError off the arc."""
    d = x - offset
    root2 = radius * radius - d * d
    if root2 <= 0.0:
        raise ContactError(f'the contact point left the circular profile of radius {radius!r} m')
    root = math.sqrt(root2)
    return sign * root, -sign * d / root, -sign * radius * radius / (root2 * root)


@dataclass(frozen=True, slots=True, kw_only=True)
class ToroidalSide:
    """Toroidal wheel (profile radius ρw, concave) on a circular rail head (radius ρr), seed 000 §2.3.

    r(u) = r0 + ρw cos α - √(ρw² - (u - ρw sin α)²) and h(q) = √(ρr² - (q - ρr sin α)²) - ρr cos α,
    so that both touch at u = q = 0 with slope tan α (Eq. 21 radii ρw, ρr). ``math.inf`` for
    ``wheel_profile_radius_m`` is a cone, 0 for ``rail_profile_radius_m`` a knife-edge rail.
    Defaults: the example of seed 000 (b = 0.75 m, r0 = 0.45 m, α = 5°, ρr = 0.3 m, ρw = 0.7 m).
    """

    contact_half_distance_m: float = 0.75
    rolling_radius_m: float = 0.45
    cone_angle_rad: float = math.radians(5.0)
    wheel_profile_radius_m: float = 0.7
    rail_profile_radius_m: float = 0.3

    def __post_init__(self) -> None:
        positive('contact_half_distance_m', self.contact_half_distance_m)
        positive('rolling_radius_m', self.rolling_radius_m)
        if not 0.0 < finite('cone_angle_rad', self.cone_angle_rad) < 0.5:
            raise ParameterError(
                f'cone_angle_rad must be in (0, 0.5), got {self.cone_angle_rad!r}'
            )
        rho_w, rho_r = self.wheel_profile_radius_m, self.rail_profile_radius_m
        if isinstance(rho_w, bool) or not isinstance(rho_w, (int, float)) or math.isnan(rho_w):
            raise ParameterError(f'wheel_profile_radius_m must be a real number, got {rho_w!r}')
        if finite('rail_profile_radius_m', rho_r) < 0.0:
            raise ParameterError(f'rail_profile_radius_m must be >= 0, got {rho_r!r}')
        if not rho_w > rho_r:
            raise ParameterError(
                'wheel_profile_radius_m must exceed rail_profile_radius_m (a concave tread wider '
                f'than the rail head, or math.inf for a cone), got {rho_w!r} <= {rho_r!r}'
            )

    @property
    def knife_edge(self) -> bool:
        """True for ρr = 0."""
        return self.rail_profile_radius_m == 0.0

    def wheel(self, u_m: float) -> Derivatives:
        """r, r', r'' of the toroid (of the cone for ρw = inf)."""
        a, rho = self.cone_angle_rad, self.wheel_profile_radius_m
        if math.isinf(rho):
            return self.rolling_radius_m - math.tan(a) * u_m, -math.tan(a), 0.0
        r, r1, r2 = _arc(rho, rho * math.sin(a), u_m, -1.0)
        return self.rolling_radius_m + rho * math.cos(a) + r, r1, r2

    def rail(self, q_m: float) -> Derivatives:
        """h, h', h'' of the circular head (0 for the knife edge)."""
        a, rho = self.cone_angle_rad, self.rail_profile_radius_m
        if rho == 0.0:
            return 0.0, 0.0, 0.0
        h, h1, h2 = _arc(rho, rho * math.sin(a), q_m, 1.0)
        return h - rho * math.cos(a), h1, h2

    def contact_guess_m(self, y_m: float) -> float | None:
        """None: the analytic contact point moves smoothly."""
        return None


class _Cubic:
    """The natural cubic spline of a :class:`Profile` evaluated in pure Python (~1 µs a call).

    Same construction as the profile's own spline; scalar calls through scipy cost ~20 µs,
    which dominates the kinematic right-hand side.
    """

    __slots__ = ('breaks', 'coefficients', 'name')

    def __init__(self, profile: Profile) -> None:
        spline = CubicSpline(profile.y_m, profile.z_m, bc_type='natural')
        self.breaks = [float(v) for v in spline.x]
        self.coefficients = [tuple(float(v) for v in row) for row in spline.c.T]
        self.name = profile.name

    def __call__(self, y: float) -> Derivatives:
        breaks = self.breaks
        if not breaks[0] <= y <= breaks[-1]:
            raise ContactError(f'the contact point left the profile {self.name} at {y!r} m')
        i = min(bisect.bisect_right(breaks, y) - 1, len(breaks) - 2)
        d = y - breaks[i]
        c3, c2, c1, c0 = self.coefficients[i]
        return (
            ((c3 * d + c2) * d + c1) * d + c0,
            (3.0 * c3 * d + 2.0 * c2) * d + c1,
            (6.0 * c3 * d + 2.0 * c2),
        )


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class ProfileSide:
    """A tabulated wheel/rail :class:`~sim_core.contact.profiles.Profile` pair about its central contact.

    Build it with :meth:`from_profiles`, which finds the central contact point by the rigid
    contact geometry of :mod:`sim_core.contact.geometry` at y = 0 and keeps its zero-yaw table
    (``table``) to locate jumps of the contact point; with yaw the jump is taken where it is at
    zero yaw, an approximation of the order of the yaw angle.
    """

    wheel_profile: Profile
    rail_profile: Profile
    wheel_origin_m: float
    rail_origin_m: float
    contact_half_distance_m: float
    rolling_radius_m: float
    nominal_radius_m: float
    table: ContactGeometry | None = None
    knife_edge: bool = field(default=False, init=False)
    _wheel: '_Cubic' = field(init=False, repr=False)
    _rail: '_Cubic' = field(init=False, repr=False)
    _rail_top: float = field(init=False, repr=False)

    @classmethod
    def from_profiles(
        cls,
        wheel: Profile,
        rail: Profile,
        *,
        track: TrackDimensions | None = None,
        wheelset: WheelsetDimensions | None = None,
        y_max_m: float = 0.012,
    ) -> 'ProfileSide':
        """The left side of a symmetric wheelset (wheel and rail profiles, gauge, flange back).

        ``y_max_m`` is the half range of the zero-yaw contact table kept for jumps.
        """
        wheelset = wheelset if wheelset is not None else WheelsetDimensions()
        table = build_contact_geometry(
            wheel, rail, track=track, wheelset=wheelset, y_max_m=y_max_m, step_m=5e-5
        )
        k = int(np.argmin(np.abs(table.y_m)))
        u0 = float(table.wheel_contact_left_m[k])
        return cls(
            wheel_profile=wheel,
            rail_profile=rail,
            wheel_origin_m=u0,
            rail_origin_m=float(table.rail_contact_left_m[k]),
            contact_half_distance_m=table.tape_half_distance_m + u0,
            rolling_radius_m=float(table.r_left_m[k]),
            nominal_radius_m=wheelset.nominal_radius_m,
            table=table,
        )

    def contact_guess_m(self, y_m: float) -> float | None:
        """u at the nearest row of the zero-yaw table (None outside it)."""
        table = self.table
        if table is None or not table.y_m[0] <= y_m <= table.y_m[-1]:
            return None
        k = int(np.argmin(np.abs(table.y_m - y_m)))
        return float(table.wheel_contact_left_m[k]) - self.wheel_origin_m

    def __post_init__(self) -> None:
        object.__setattr__(self, '_wheel', _Cubic(self.wheel_profile))
        object.__setattr__(self, '_rail', _Cubic(self.rail_profile))
        object.__setattr__(self, '_rail_top', self._rail(self.rail_origin_m)[0])

    def wheel(self, u_m: float) -> Derivatives:
        """r = r_nominal - z_w(u0 + u) and its derivatives."""
        z0, z1, z2 = self._wheel(self.wheel_origin_m + u_m)
        return self.nominal_radius_m - z0, -z1, -z2

    def rail(self, q_m: float) -> Derivatives:
        """h = z_r(q0 + q) - z_r(q0) and its derivatives."""
        z0, z1, z2 = self._rail(self.rail_origin_m + q_m)
        return z0 - self._rail_top, z1, z2


def closed_form_equivalent_conicity(
    side: ToroidalSide, *, roller_radius_m: float = math.inf
) -> float:
    """γeq of a symmetric wheelset on symmetric rails, seed 000 Eq. (22) (Eq. 23 for R = inf).

    γeq = γ [(ρw + ρr r0/R)/(ρw - ρr) + ρw ρr (1 + r0/R) γ / ((ρw - ρr) b √(1 + γ²))].
    The paper's formula, for comparison with the numerical model only.
    """
    g = math.tan(side.cone_angle_rad)
    rho_w, rho_r = side.wheel_profile_radius_m, side.rail_profile_radius_m
    b, ratio = side.contact_half_distance_m, side.rolling_radius_m / roller_radius_m
    if math.isinf(rho_w):  # cone: the limit ρw → inf
        return g * (1.0 + rho_r * (1.0 + ratio) * g / (b * math.sqrt(1.0 + g * g)))
    first = (rho_w + rho_r * ratio) / (rho_w - rho_r)
    second = rho_w * rho_r * (1.0 + ratio) * g / ((rho_w - rho_r) * b * math.sqrt(1.0 + g * g))
    return g * (first + second)


def closed_form_linear_wavelength_m(
    side: ToroidalSide, *, roller_radius_m: float = math.inf
) -> float:
    """λ0 = 2π v/ω0 = 2π √(b r0/γeq), seed 000 Eq. (22) (9.170246982 m for its example)."""
    gamma_eq = closed_form_equivalent_conicity(side, roller_radius_m=roller_radius_m)
    return (
        2.0 * math.pi * math.sqrt(side.contact_half_distance_m * side.rolling_radius_m / gamma_eq)
    )
