"""Rigid contact geometry of a wheelset on a track, tabulated over the lateral displacement.

For a wheelset displaced by y (REP 103: y > 0 to the left) the roll angle φ and heave z are found
that put both wheels on their rails: for each side the minimum vertical gap between the rolled
wheel profile and the rail is computed, and φ is solved from gap_left(φ) = gap_right(φ); z then
closes both gaps. The minimum is located on a grid of wheel points and refined by Newton's method
on the profile splines, so tread contact is exact to rounding and a jump of the contact point to a
second (flange) region shows as a discontinuity. The right side is computed as the mirror image
of the left (y → -y, φ → -φ) by the same code, which makes the table of a symmetric profile pair
exactly mirror-symmetric: Δr odd, contact angles swapped.

Contact angles δ are measured in the track frame from the vertical, positive when the contact
normal on the wheel leans toward the track centre (tread and flange contact both give δ > 0).
Profile curvatures are lateral curvatures at the contact point, positive when convex.

References: Meijaard (2016), seed 000, Eqs. (3)-(4); REFERENCE.md §1.
"""

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from sim_core.contact.profiles import Profile
from sim_core.errors import ContactError, FlangeClimbError, ProfileError, WheelLiftError

__all__ = [
    'LOOKUP_FIELDS',
    'ContactGeometry',
    'TrackDimensions',
    'WheelsetDimensions',
    'build_contact_geometry',
]

Array = NDArray[np.float64]

# Order of the values returned by ContactGeometry.lookup (the vehicle right-hand side's fast path).
LOOKUP_FIELDS = (
    'delta_r_m',
    'r_left_m',
    'r_right_m',
    'contact_angle_left_rad',
    'contact_angle_right_rad',
    'roll_rad',
    'heave_m',
)

_SEARCH_STEP_M = 1e-4  # wheel points on which the minimum gap is first located
_JUMP_M = 1.5e-3  # a contact point moving further than this between table rows has jumped
_SECOND_CONTACT_SEPARATION_M = 3e-3  # a second local gap minimum must lie this far away
_FLANGE_ANGLE_RAD = 0.5  # contact angles above this are flange contact (S1002 tread: < 0.2)


def _check(name: str, value: float, low: float, high: float, hint: str = '') -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not low <= value <= high:
        raise ProfileError(f'{name} must be between {low} and {high}{hint}, got {value!r}')
    return float(value)


@dataclass(frozen=True, slots=True, kw_only=True)
class TrackDimensions:
    """Track gauge (between the gauge points ``gauge_depth_m`` below the rail tops) in metres."""

    gauge_m: float = 1.435
    gauge_depth_m: float = 0.014

    def __post_init__(self) -> None:
        _check('gauge_m', self.gauge_m, 0.5, 2.0, ' m (a value in mm?)')
        _check('gauge_depth_m', self.gauge_depth_m, 0.0, 0.03, ' m')


@dataclass(frozen=True, slots=True, kw_only=True)
class WheelsetDimensions:
    """Flange-back distance, tape circle position, nominal rolling radius and radius difference.

    The tape circles lie ``flange_back_distance_m / 2 + tape_offset_m`` either side of the centre
    (0.75 m for the defaults). ``radius_difference_m`` = r0_left - r0_right of the tape circles.
    """

    flange_back_distance_m: float = 1.360
    tape_offset_m: float = 0.070
    nominal_radius_m: float = 0.46
    radius_difference_m: float = 0.0

    def __post_init__(self) -> None:
        _check('flange_back_distance_m', self.flange_back_distance_m, 0.5, 2.0, ' m')
        _check('tape_offset_m', self.tape_offset_m, 0.0, 0.2, ' m')
        _check('nominal_radius_m', self.nominal_radius_m, 0.2, 0.7, ' m (a value in mm?)')
        _check('radius_difference_m', self.radius_difference_m, -0.02, 0.02, ' m')

    @property
    def tape_half_distance_m(self) -> float:
        """Lateral distance of each tape circle from the wheelset centre [m]."""
        return 0.5 * self.flange_back_distance_m + self.tape_offset_m


@dataclass(frozen=True, slots=True)
class _Side:
    """One side in its own mirrored frame: Y toward this side's field side, Z up (track frame)."""

    wheel: Profile
    rail: Profile
    tape_m: float
    r0_m: float
    rail_shift_m: float  # side-local track Y = rail y + rail_shift_m
    rail_top_m: float  # rail z of the top; track Z = rail z - rail_top_m
    search_u_m: Array
    search_zw_m: Array
    max_flange_u_m: float  # wheel point of steepest flange slope: contact beyond it climbs

    def gaps(self, y: Array, s: Array, c: Array) -> Array:
        """Vertical gaps (n, m) between the rolled wheel's search points and the rail."""
        yw = self.tape_m + self.search_u_m
        zw = self.search_zw_m - self.r0_m
        big_y = y[:, None] + c[:, None] * yw - s[:, None] * zw
        big_z = s[:, None] * yw + c[:, None] * zw
        q = big_y - self.rail_shift_m
        inside = (q > self.rail.y_m[0]) & (q < self.rail.y_m[-1])
        gap = big_z - (
            self.rail.z(np.clip(q, self.rail.y_m[0], self.rail.y_m[-1])) - self.rail_top_m
        )
        return np.where(inside, gap, np.inf)

    def contact(self, y: Array, s: Array, c: Array, u: Array) -> dict[str, Array]:
        """Refine the minimum gap from wheel points ``u`` by Newton's method on dg/du = 0."""
        step_limit = 2.0 * _SEARCH_STEP_M
        for _ in range(6):
            zw, zw1, zw2 = (self.wheel.z(u, k) for k in range(3))
            yw, zwt = self.tape_m + u, zw - self.r0_m
            q = y + c * yw - s * zwt - self.rail_shift_m
            h1, h2 = self.rail.z(q, 1), self.rail.z(q, 2)
            dy, dz = c - s * zw1, s + c * zw1
            g1 = dz - h1 * dy
            g2 = c * zw2 - h2 * dy * dy + h1 * s * zw2
            du = np.where(g2 > 0.0, -g1 / np.where(g2 > 0.0, g2, 1.0), 0.0)
            u = np.clip(
                u + np.clip(du, -step_limit, step_limit), self.wheel.y_m[0], self.wheel.y_m[-1]
            )
        zw, zw1, zw2 = (self.wheel.z(u, k) for k in range(3))
        yw, zwt = self.tape_m + u, zw - self.r0_m
        q = y + c * yw - s * zwt - self.rail_shift_m
        h, h1, h2 = (self.rail.z(q, k) for k in range(3))
        gap = s * yw + c * zwt - (h - self.rail_top_m)
        # Envelope theorem: d(gap)/dφ at the contact point, the wheel point held fixed.
        dgap = (c * yw - s * zwt) - h1 * (-s * yw - c * zwt)
        return {
            'gap': gap,
            'dgap': dgap,
            'u': u,
            'q': q,
            'radius': self.r0_m - zw,
            'angle': np.arctan(h1),
            'wheel_curvature': zw2 / (1.0 + zw1 * zw1) ** 1.5,
            'rail_curvature': -h2 / (1.0 + h1 * h1) ** 1.5,
        }


def _rail_reference(rail: Profile, depth_m: float) -> tuple[float, float]:
    """Rail top height and the gauge point (lateral y ``depth_m`` below the top, gauge side)."""
    y = np.linspace(rail.y_m[0], rail.y_m[-1], 20001)
    z = rail.z(y)
    k = int(np.argmax(z))
    top = float(np.max(rail.z(np.linspace(y[max(k - 1, 0)], y[min(k + 1, y.size - 1)], 2001))))
    below = np.flatnonzero(z[:k] < top - depth_m)
    if below.size == 0:
        raise ProfileError(
            f'{rail.name}: rail does not reach {depth_m} m below its top on the gauge side'
        )
    j = int(below[-1])
    gauge = brentq(lambda v: float(rail.z(v)) - (top - depth_m), y[j], y[j + 1], xtol=1e-13)
    return top, float(gauge)


def _make_side(
    wheel: Profile,
    rail: Profile,
    track: TrackDimensions,
    wheelset: WheelsetDimensions,
    sign: float,
) -> _Side:
    if wheel.kind != 'wheel':
        raise ProfileError(f'wheel profile {wheel.name} is a {wheel.kind} profile')
    if rail.kind != 'rail':
        raise ProfileError(f'rail profile {rail.name} is a {rail.kind} profile')
    top, gauge = _rail_reference(rail, track.gauge_depth_m)
    shift = 0.5 * track.gauge_m - gauge
    tape = wheelset.tape_half_distance_m
    if wheel.y_m[-1] + tape < rail.y_m[0] + shift or wheel.y_m[0] + tape > rail.y_m[-1] + shift:
        raise ProfileError(
            f'wheel {wheel.name} spans {tape + wheel.y_m[0]:.4f}..{tape + wheel.y_m[-1]:.4f} m '
            f'and does not overlap rail {rail.name} at {shift + rail.y_m[0]:.4f}..'
            f'{shift + rail.y_m[-1]:.4f} m: check gauge_m and flange_back_distance_m'
        )
    n = int((wheel.y_m[-1] - wheel.y_m[0]) / _SEARCH_STEP_M) + 1
    u = np.linspace(wheel.y_m[0], wheel.y_m[-1], n)
    slope = wheel.z(u, 1)
    flange = u < 0.0
    max_flange_u = float(u[flange][np.argmax(slope[flange])]) if np.any(flange) else -np.inf
    r0 = wheelset.nominal_radius_m + sign * 0.5 * wheelset.radius_difference_m
    return _Side(wheel, rail, tape, r0, shift, top, u, wheel.z(u), max_flange_u)


def _solve(
    left: _Side, right: _Side, y: Array
) -> tuple[Array, dict[str, Array], dict[str, Array], tuple[Array, Array]]:
    """Roll angle and the two contacts for each y; the right side is mirrored (y, φ → -y, -φ)."""
    phi = np.zeros_like(y)
    lo, hi = np.full_like(y, -0.2), np.full_like(y, 0.2)
    for _ in range(60):
        s, c = np.sin(phi), np.cos(phi)
        gl = left.gaps(y, s, c)
        gr = right.gaps(-y, -s, c)
        if not (np.all(np.isfinite(gl.min(axis=1))) and np.all(np.isfinite(gr.min(axis=1)))):
            raise ContactError('a wheel is beyond its rail laterally: no contact possible')
        cl = left.contact(y, s, c, left.search_u_m[np.argmin(gl, axis=1)])
        cr = right.contact(-y, -s, c, right.search_u_m[np.argmin(gr, axis=1)])
        f = cl['gap'] - cr['gap']
        if np.max(np.abs(f)) < 1e-13:
            return phi, cl, cr, (gl, gr)
        lo = np.where(f < 0.0, phi, lo)
        hi = np.where(f > 0.0, phi, hi)
        newton = phi - f / (cl['dgap'] + cr['dgap'])
        phi = np.where((newton > lo) & (newton < hi), newton, 0.5 * (lo + hi))
    raise ContactError('roll angle did not converge: is the wheel profile on the rail?')


def _second_gap(side: _Side, gaps: Array, u: Array) -> Array:
    """Gap at the lowest local minimum at least the separation away from the contact point."""
    local = np.zeros_like(gaps, dtype=bool)
    local[:, 1:-1] = (gaps[:, 1:-1] <= gaps[:, :-2]) & (gaps[:, 1:-1] <= gaps[:, 2:])
    far = np.abs(side.search_u_m[None, :] - u[:, None]) > _SECOND_CONTACT_SEPARATION_M
    candidates = np.where(local & far, gaps, np.inf)
    return np.asarray(candidates.min(axis=1) - gaps.min(axis=1), dtype=np.float64)


def _readonly(a: Array) -> Array:
    a = np.array(a, dtype=np.float64)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class ContactGeometry:
    """Tabulated rigid contact geometry over the wheelset lateral displacement ``y_m``.

    All arrays have shape (n,) over the uniform grid ``y_m`` [m]. ``*_left``/``*_right`` refer to
    the two wheels; wheel/rail contact positions are lateral coordinates in each profile's own
    frame (toward its field side). ``heave_m`` is the height of the axle centre above the plane
    of the rail tops minus the nominal radius. ``second_gap_*_m`` is the vertical gap at the
    next-lowest separate point of the profiles (→ 0 before a jump to two-point contact); a
    wheel's contact point jumps at the displacements ``jump_y_m``. Rows with |y| beyond
    ``flange_climb_*_y_m`` are the geometric continuation past the steepest flange point (flange
    climb); :meth:`lookup` and :meth:`interpolate` refuse them.
    """

    y_m: Array
    delta_r_m: Array
    r_left_m: Array
    r_right_m: Array
    contact_angle_left_rad: Array
    contact_angle_right_rad: Array
    roll_rad: Array
    heave_m: Array
    wheel_contact_left_m: Array
    wheel_contact_right_m: Array
    rail_contact_left_m: Array
    rail_contact_right_m: Array
    wheel_curvature_left_per_m: Array
    wheel_curvature_right_per_m: Array
    rail_curvature_left_per_m: Array
    rail_curvature_right_per_m: Array
    second_gap_left_m: Array
    second_gap_right_m: Array
    nominal_radius_m: float
    tape_half_distance_m: float
    jump_y_m: tuple[float, ...]
    flange_contact_left_y_m: float
    flange_contact_right_y_m: float
    flange_climb_left_y_m: float
    flange_climb_right_y_m: float
    _packed: list[tuple[float, ...]] = field(init=False, repr=False)
    _y0: float = field(init=False, repr=False)
    _inv_dy: float = field(init=False, repr=False)
    _low: float = field(init=False, repr=False)
    _high: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name, spec in self.__dataclass_fields__.items():
            value = getattr(self, name) if spec.init else None
            if isinstance(value, np.ndarray):
                object.__setattr__(self, name, _readonly(value))
        # Row i holds (value, slope) pairs of every lookup field on [y_i, y_i+1]; the last row
        # (slope 0) serves y = y_max exactly. One tuple unpack per lookup keeps it near 1 µs.
        table = np.column_stack([getattr(self, name) for name in LOOKUP_FIELDS])
        slopes = np.vstack([np.diff(table, axis=0), np.zeros((1, table.shape[1]))])
        packed = np.stack([table, slopes], axis=2).reshape(table.shape[0], -1)
        object.__setattr__(self, '_packed', [tuple(row) for row in packed.tolist()])
        object.__setattr__(self, '_y0', float(self.y_m[0]))
        object.__setattr__(
            self, '_inv_dy', (self.y_m.size - 1) / float(self.y_m[-1] - self.y_m[0])
        )
        low, high = self.valid_range_m
        object.__setattr__(self, '_low', low)
        object.__setattr__(self, '_high', high)

    def __repr__(self) -> str:
        return (
            f'ContactGeometry(n={self.y_m.size}, y=[{self.y_m[0]:.4g}, {self.y_m[-1]:.4g}] m, '
            f'flange contact at {self.flange_contact_left_y_m:.4g} / '
            f'{self.flange_contact_right_y_m:.4g} m)'
        )

    @property
    def valid_range_m(self) -> tuple[float, float]:
        """Lateral displacements between which the contact is valid (short of flange climb)."""
        low = max(float(self.y_m[0]), self.flange_climb_right_y_m)
        high = min(float(self.y_m[-1]), self.flange_climb_left_y_m)
        return low, high

    def _check_y(self, y_min: float, y_max: float) -> None:
        low, high = self.valid_range_m
        if not (math.isfinite(y_min) and math.isfinite(y_max)):
            raise ContactError(f'y_m must be finite, got {y_min!r}..{y_max!r}')
        if y_max > high or y_min < low:
            bad = y_max if y_max > high else y_min
            climb = (bad > 0 and high < self.y_m[-1]) or (bad < 0 and low > self.y_m[0])
            kind = FlangeClimbError if climb else ContactError
            what = 'beyond flange climb' if climb else 'outside the table'
            raise kind(f'y_m = {bad!r} is {what}: valid range is {low:.6g}..{high:.6g} m')

    def lookup(self, y_m: float) -> tuple[float, ...]:
        """Linearly interpolated :data:`LOOKUP_FIELDS` at one ``y_m`` (pure Python, ~1 µs)."""
        if not self._low <= y_m <= self._high:
            self._check_y(y_m, y_m)
        x = (y_m - self._y0) * self._inv_dy
        i = int(x)
        t = x - i
        r0, d0, r1, d1, r2, d2, r3, d3, r4, d4, r5, d5, r6, d6 = self._packed[i]
        return (
            r0 + t * d0,
            r1 + t * d1,
            r2 + t * d2,
            r3 + t * d3,
            r4 + t * d4,
            r5 + t * d5,
            r6 + t * d6,
        )

    def penetration_m(self, y_m: float, roll_rad: float, heave_m: float) -> tuple[float, float]:
        """Normal approach (left, right) [m] of a wheelset at (y, φ, heave) off the rigid contact.

        First order in the deviation from the tabulated rigid-contact roll φc(y) and heave zc(y):
        the vertical gap at a wheel is (z - zc) ± (φ - φc) Y with Y the lateral arm of its
        contact point, and the normal approach is -gap cos δ. Feed it to
        :func:`~sim_core.contact.hertz.hertz_normal_force`.

        Raises
        ------
        WheelLiftError
            A wheel is off its rail (negative approach).
        FlangeClimbError, ContactError
            ``y_m`` is beyond flange climb or outside the table.
        """
        _, _, _, angle_left, angle_right, roll, heave = self.lookup(y_m)
        arm_left = self.tape_half_distance_m + float(
            np.interp(y_m, self.y_m, self.wheel_contact_left_m)
        )
        arm_right = self.tape_half_distance_m + float(
            np.interp(y_m, self.y_m, self.wheel_contact_right_m)
        )
        dz, droll = heave_m - heave, roll_rad - roll
        left = -(dz + droll * arm_left) * math.cos(angle_left)
        right = -(dz - droll * arm_right) * math.cos(angle_right)
        if left < 0.0 or right < 0.0:
            side = 'left' if left < right else 'right'
            raise WheelLiftError(
                f'the {side} wheel is lifted at y_m = {y_m!r}, roll_rad = {roll_rad!r}, '
                f'heave_m = {heave_m!r}: approach {min(left, right)!r} m'
            )
        return left, right

    def interpolate(self, y_m: NDArray[np.float64], name: str) -> Array:
        """Linear interpolation of the table column ``name`` at the displacements ``y_m``."""
        y = np.asarray(y_m, dtype=np.float64)
        self._check_y(float(np.min(y)), float(np.max(y)))
        return np.asarray(np.interp(y, self.y_m, getattr(self, name)), dtype=np.float64)


def build_contact_geometry(
    wheel: Profile,
    rail: Profile,
    *,
    track: TrackDimensions | None = None,
    wheelset: WheelsetDimensions | None = None,
    y_max_m: float = 0.012,
    step_m: float = 5e-5,
    wheel_right: Profile | None = None,
    rail_right: Profile | None = None,
) -> ContactGeometry:
    """Tabulate the rigid contact geometry for -y_max_m <= y <= y_max_m in steps of ``step_m``.

    Parameters
    ----------
    wheel, rail : Profile
        Left wheel and rail profiles (each in its own frame, field side positive); the right
        side uses their mirror image unless ``wheel_right``/``rail_right`` are given.
    track, wheelset : TrackDimensions, WheelsetDimensions
        Gauge and wheelset dimensions (defaults: 1435 mm at 14 mm, 1360 mm, r0 = 0.46 m).
    y_max_m, step_m : float
        Half range and step of the uniform grid [m]; the grid is symmetric about y = 0.

    Returns
    -------
    ContactGeometry
        Δr = r_left - r_right > 0 for y > 0 on a conical tread.

    Raises
    ------
    ProfileError
        Wrong profile kind, wheel not over the rail, non-physical dimensions.
    ContactError
        No contact on a side at some y (wheel off the rail) or no convergence.
    """
    track = track if track is not None else TrackDimensions()
    wheelset = wheelset if wheelset is not None else WheelsetDimensions()
    _check('y_max_m', y_max_m, 1e-4, 0.05, ' m')
    _check('step_m', step_m, 1e-6, 1e-3, ' m')
    n = round(y_max_m / step_m)
    y = np.arange(-n, n + 1, dtype=np.float64) * step_m
    left = _make_side(wheel, rail, track, wheelset, 1.0)
    right = _make_side(wheel_right or wheel, rail_right or rail, track, wheelset, -1.0)
    phi, cl, cr, (gl, gr) = _solve(left, right, y)
    for name, side, found in (('left', left, cl), ('right', right, cr)):
        wheel_y, rail_y = side.wheel.y_m, side.rail.y_m
        edge = (found['u'] <= wheel_y[0] + 1e-9) | (found['u'] >= wheel_y[-1] - 1e-9)
        edge |= (found['q'] <= rail_y[0] + 1e-9) | (found['q'] >= rail_y[-1] - 1e-9)
        if np.any(edge):
            raise ContactError(
                f'the {name} contact reaches the end of the wheel or rail profile at y = '
                f'{y[np.argmax(edge)]:.6g} m: the profiles do not cover the contact there'
            )
    mid = 0.5 * (y[1:] + y[:-1])
    jump = (np.abs(np.diff(cl['u'])) > _JUMP_M) | (np.abs(np.diff(cr['u'])) > _JUMP_M)

    def first(mask: NDArray[np.bool_], values: Array, default: float) -> float:
        hits = values[mask]
        return float(hits[np.argmin(np.abs(hits))]) if hits.size else default

    return ContactGeometry(
        y_m=y,
        delta_r_m=cl['radius'] - cr['radius'],
        r_left_m=cl['radius'],
        r_right_m=cr['radius'],
        contact_angle_left_rad=cl['angle'],
        contact_angle_right_rad=cr['angle'],
        roll_rad=phi,
        heave_m=-0.5 * (cl['gap'] + cr['gap']) - wheelset.nominal_radius_m,
        wheel_contact_left_m=cl['u'],
        wheel_contact_right_m=cr['u'],
        rail_contact_left_m=cl['q'],
        rail_contact_right_m=cr['q'],
        wheel_curvature_left_per_m=cl['wheel_curvature'],
        wheel_curvature_right_per_m=cr['wheel_curvature'],
        rail_curvature_left_per_m=cl['rail_curvature'],
        rail_curvature_right_per_m=cr['rail_curvature'],
        second_gap_left_m=_second_gap(left, gl, cl['u']),
        second_gap_right_m=_second_gap(right, gr, cr['u']),
        nominal_radius_m=wheelset.nominal_radius_m,
        tape_half_distance_m=wheelset.tape_half_distance_m,
        jump_y_m=tuple(float(v) for v in mid[jump]),
        flange_contact_left_y_m=first((cl['angle'] > _FLANGE_ANGLE_RAD) & (y > 0), y, math.inf),
        flange_contact_right_y_m=first((cr['angle'] > _FLANGE_ANGLE_RAD) & (y < 0), y, -math.inf),
        flange_climb_left_y_m=first((cl['u'] < left.max_flange_u_m) & (y > 0), y, math.inf),
        flange_climb_right_y_m=first((cr['u'] < right.max_flange_u_m) & (y < 0), y, -math.inf),
    )
