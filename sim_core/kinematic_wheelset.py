"""Exact kinematic (no-slip) motion of a rigid wheelset on tangent track or on a roller rig.

A rigid wheelset with two-point contact rolling without slip has one degree of freedom (seed 000
§1): its lateral displacement y and yaw ψ fix roll φ and heave z through the contact conditions,
and the no-slip conditions fix the rates. This module solves the *exact* rigid geometry of seed
000 Eqs. (3)-(4) for finite y and ψ by Newton's method and the exact velocity constraints Eq. (5)
by least squares, and integrates the resulting reversible system

    dy/ds = f_y(y, ψ),    dψ/ds = f_ψ(y, ψ)

in the distance s travelled (tangent track: by the wheelset; roller rig: by the rail surface at
radius R). Nothing is linearised: the linear wavelength follows from the numerical Jacobian of
(f_y, f_ψ) at the central position, the finite-amplitude wavelength from the closed orbits
(half a period between the two crossings of the symmetry line ψ = 0).

Frames (REP 103): x forward, y left, z up, centre of the wheelset at (0, y, z) with orientation
R_z(ψ) R_x(φ) (yaw, then roll about the yawed x axis; pitch about the axle is irrelevant for a
body of revolution). Each side is written in its own mirrored frame (the right side by y, ψ, φ →
-y, -ψ, -φ), with the outward profile coordinates u (wheel) and q (rail) measured from the
central contact point, as in seed 000 §2.1: wheel radius r(u), r(0) = r0, r'(0) = -tan α; rail
height h(q), h(0) = 0, h'(0) = tan α (on a roller rig the hoop radius is R + h(q)).

References: Meijaard (2016), seed 000, Eqs. (3)-(5), (20)-(23), Fig. 2; REFERENCE.md §6.
"""

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from sim_core.contact.kinematic_sides import (
    Derivatives,
    ProfileSide,
    SideGeometry,
    ToroidalSide,
    closed_form_equivalent_conicity,
    closed_form_linear_wavelength_m,
)
from sim_core.errors import ContactError, ParameterError

__all__ = [
    'KinematicWheelset',
    'ProfileSide',
    'SideGeometry',
    'ToroidalSide',
    'closed_form_equivalent_conicity',
    'closed_form_linear_wavelength_m',
]

Array = NDArray[np.float64]
_Derivs = Derivatives

_NEWTON_STEPS = 40
_NEWTON_TOL = 1e-14
_NEWTON_FLOOR = 1e-9
_JUMP_M = 5e-4  # a tabulated contact this far from the guess is another branch


def _mv(m: tuple[_Derivs, _Derivs, _Derivs], v: _Derivs) -> _Derivs:
    return (
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    )


def _cross(a: _Derivs, b: _Derivs) -> _Derivs:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _side_equations(
    side: SideGeometry, roller_m: float, pose: _Derivs, phi: float, u: float, th: float
) -> tuple[list[float], list[list[float]], _Derivs]:
    """Contact conditions of one side in its own (left-form) frame, seed 000 Eqs. (3)-(4).

    ``pose`` = (y, ψ, z). Unknowns: wheel coordinate u, wheel angle θ (from the bottom, about
    the axle), heave z and roll φ. With the wheel point p = c + Q w(u, θ), its normal N = Q n and
    q = p_y - b, the three equations are (tangent track)

        N_x = 0,    N_y + h'(q) N_z = 0,    p_z - h(q) + r0 = 0,

    and on a roller rig (hoop axis at z = -r0 - R, P = p - axis, d = |P_xz|)

        N·e_t = 0,  N_y + h'(q) N·e_r = 0,  d - R - h(q) = 0.

    A knife-edge rail replaces the second equation by p_y = b. Returns the residuals, their
    Jacobian (3 × 4, columns u, θ, z, φ) and the contact point p.
    """
    y, psi, z = pose
    cps, sps, cph, sph = math.cos(psi), math.sin(psi), math.cos(phi), math.sin(phi)
    Q = ((cps, -sps * cph, sps * sph), (sps, cps * cph, -cps * sph), (0.0, sph, cph))
    Qf = ((0.0, sps * sph, sps * cph), (0.0, -cps * sph, -cps * cph), (0.0, cph, -sph))
    r, r1, r2 = side.wheel(u)
    b, r0 = side.contact_half_distance_m, side.rolling_radius_m
    ct, st = math.cos(th), math.sin(th)
    w = (r * st, b + u, -r * ct)
    n = (st, -r1, -ct)
    rho = _mv(Q, w)
    p = (rho[0], y + rho[1], z + rho[2])
    N = _mv(Q, n)
    dp = [
        _mv(Q, (r1 * st, 1.0, -r1 * ct)),
        _mv(Q, (r * ct, 0.0, r * st)),
        (0.0, 0.0, 1.0),
        _mv(Qf, w),
    ]
    dN = [_mv(Q, (0.0, -r2, 0.0)), _mv(Q, (ct, 0.0, st)), (0.0, 0.0, 0.0), _mv(Qf, n)]
    knife = side.knife_edge
    h, h1, h2 = (0.0, 0.0, 0.0) if knife else side.rail(p[1] - b)
    rows: list[list[float]] = [[], [], []]
    if math.isinf(roller_m):
        e = [N[0], p[1] - b if knife else N[1] + N[2] * h1, p[2] - h + r0]
        for a, g in zip(dp, dN, strict=True):
            rows[0].append(g[0])
            rows[1].append(a[1] if knife else g[1] + g[2] * h1 + N[2] * h2 * a[1])
            rows[2].append(a[2] - h1 * a[1])
        return e, rows, p
    px, pz = p[0], p[2] + r0 + roller_m
    d = math.hypot(px, pz)
    e1 = (N[0] * pz - N[2] * px) / d
    k = (N[0] * px + N[2] * pz) / d
    e = [e1, p[1] - b if knife else N[1] + h1 * k, d - roller_m - h]
    for a, g in zip(dp, dN, strict=True):
        dd = (px * a[0] + pz * a[2]) / d
        rows[0].append((g[0] * pz + N[0] * a[2] - g[2] * px - N[2] * a[0]) / d - e1 * dd / d)
        dk = (g[0] * px + N[0] * a[0] + g[2] * pz + N[2] * a[2]) / d - k * dd / d
        rows[1].append(a[1] if knife else g[1] + h2 * a[1] * k + h1 * dk)
        rows[2].append(dd - h1 * a[1])
    return e, rows, p


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class KinematicWheelset:
    """A rigid wheelset rolling without slip: exact contact geometry and kinematic motion.

    Parameters
    ----------
    left : SideGeometry
        Left wheel and rail about their central contact point (default: seed 000's example).
    right : SideGeometry or None
        Right side in its own mirrored frame; None: the mirror image of ``left``.
    roller_radius_m : float
        Radius R of the rails on a roller rig [m]; ``math.inf`` (default) for tangent track.

    Notes
    -----
    The state is (y, ψ); the unknowns of the geometry are X = (u_L, θ_L, u_R, θ_R, z, φ). The
    five rates (ẏ, ż, φ̇, ψ̇, χ̇) solve the six no-slip conditions of seed 000 Eq. (5),
    ċ + Ω × (p - c) = v_rail at both contacts, of which five are independent; they are linear
    in the speed, so the motion is written per unit distance s (v = 1).
    """

    left: SideGeometry = field(default_factory=ToroidalSide)
    right: SideGeometry | None = None
    roller_radius_m: float = math.inf

    def __post_init__(self) -> None:
        if not (self.roller_radius_m == math.inf or self.roller_radius_m > 0.0):
            raise ParameterError(
                f'roller_radius_m must be > 0 or math.inf (tangent track), got '
                f'{self.roller_radius_m!r}'
            )
        if self.right is not None and not math.isclose(
            self.left.rolling_radius_m, self.right.rolling_radius_m, rel_tol=0.0, abs_tol=1e-12
        ):
            raise ParameterError(
                'the central rolling radii r0 of both sides must be equal (seed 000 §2.1), got '
                f'{self.left.rolling_radius_m!r} and {self.right.rolling_radius_m!r}'
            )

    @property
    def _right(self) -> SideGeometry:
        return self.left if self.right is None else self.right

    def geometry(self, y_m: float, yaw_rad: float, guess: Array | None = None) -> Array:
        """Solve the contact conditions: X = (u_L, θ_L, u_R, θ_R, z, φ) for the pose (y, ψ).

        Newton's method from ``guess`` (default: the central position) to rounding; where a
        side's zero-yaw table (:meth:`SideGeometry.contact_guess_m`) puts the contact point on
        another branch (a jump through two-point contact), from that branch.

        Raises
        ------
        ContactError
            No two-point contact (a contact point left its profile) or no convergence.
        """
        x = np.zeros(6) if guess is None else np.array(guess, dtype=np.float64)
        for index, sign, side in ((0, 1.0, self.left), (2, -1.0, self._right)):
            jumped = side.contact_guess_m(sign * y_m)
            if jumped is not None and abs(jumped - x[index]) > _JUMP_M:
                x[index] = jumped  # the zero-yaw contact point has jumped: start from there
        previous = math.inf
        for _ in range(_NEWTON_STEPS):
            e, jac, _, _ = self._equations(y_m, yaw_rad, x)
            try:
                step = np.linalg.solve(jac, e)
            except np.linalg.LinAlgError as error:
                raise ContactError(
                    f'singular contact geometry at y_m = {y_m!r}, yaw_rad = {yaw_rad!r}'
                ) from error
            x -= step
            size = float(np.max(np.abs(step)))
            # converged, or at the rounding floor (a large roller radius R loses digits in d - R)
            if size < _NEWTON_TOL or (size < _NEWTON_FLOOR and size >= previous):
                return x
            previous = size
        raise ContactError(
            f'contact geometry did not converge at y_m = {y_m!r}, yaw_rad = {yaw_rad!r}'
        )

    def _equations(self, y: float, psi: float, x: Array) -> tuple[Array, Array, _Derivs, _Derivs]:
        u_l, th_l, u_r, th_r, z, phi = (float(v) for v in x)
        e_l, j_l, p_l = _side_equations(
            self.left, self.roller_radius_m, (y, psi, z), phi, u_l, th_l
        )
        e_r, j_r, p_r = _side_equations(
            self._right, self.roller_radius_m, (-y, -psi, z), -phi, u_r, th_r
        )
        jac = np.zeros((6, 6))
        jac[:3, [0, 1, 4, 5]] = j_l
        jac[3:, [2, 3, 4]] = np.asarray(j_r)[:, :3]
        jac[3:, 5] = -np.asarray(j_r)[:, 3]
        return np.array(e_l + e_r), jac, p_l, (p_r[0], -p_r[1], p_r[2])

    def velocities(self, y_m: float, yaw_rad: float, x: Array) -> Array:
        """(dy/ds, dz/ds, dφ/ds, dψ/ds, dχ/ds) at the solved geometry ``x`` (seed 000 Eq. 5).

        Tangent track: the wheelset advances at unit speed over fixed rails. Roller rig: the
        wheelset centre is fixed and the rail surface at radius R moves back at unit speed.
        """
        _, _, p_l, p_r = self._equations(y_m, yaw_rad, x)
        z, phi = float(x[4]), float(x[5])
        cps, sps, cph, sph = math.cos(yaw_rad), math.sin(yaw_rad), math.cos(phi), math.sin(phi)
        e1 = (cps, sps, 0.0)
        e2 = (-sps * cph, cps * cph, sph)
        ez = (0.0, 0.0, 1.0)
        big_r = self.roller_radius_m
        a = np.zeros((6, 5))
        rhs = np.zeros(6)
        for k, (p, side) in enumerate(((p_l, self.left), (p_r, self._right))):
            rho = (p[0], p[1] - y_m, p[2] - z)
            rows = slice(3 * k, 3 * k + 3)
            a[rows, 0] = (0.0, 1.0, 0.0)
            a[rows, 1] = ez
            a[rows, 2] = _cross(e1, rho)
            a[rows, 3] = _cross(ez, rho)
            a[rows, 4] = _cross(e2, rho)
            if math.isinf(big_r):
                rhs[3 * k] = -1.0
            else:
                pz = p[2] + side.rolling_radius_m + big_r
                rhs[rows] = (-pz / big_r, 0.0, p[0] / big_r)
        rates, *_ = np.linalg.lstsq(a, rhs, rcond=None)
        return np.asarray(rates, dtype=np.float64)

    def rates(self, y_m: float, yaw_rad: float, guess: Array | None = None) -> tuple[float, float]:
        """(dy/ds, dψ/ds) at the pose (y, ψ): the right-hand side of the kinematic motion."""
        x = self.geometry(y_m, yaw_rad, guess)
        v = self.velocities(y_m, yaw_rad, x)
        return float(v[0]), float(v[3])

    def central_position_m(self) -> float:
        """Lateral displacement of the central motion (ψ = 0, no yaw rate); 0 if symmetric."""
        if self.right is None:
            return 0.0
        from scipy.optimize import brentq

        return float(brentq(lambda y: self.rates(y, 0.0)[1], -0.02, 0.02, xtol=1e-15))

    def jacobian(self, *, step: float = 1e-6) -> Array:
        """Numerical linearisation ∂(dy/ds, dψ/ds)/∂(y, ψ) at the central motion (2 × 2 [1/m]).

        Central differences of the exact nonlinear right-hand side (error O(step²)).
        """
        y0 = self.central_position_m()
        jac = np.zeros((2, 2))
        for j, (dy, dpsi) in enumerate(((step, 0.0), (0.0, step))):
            plus = self.rates(y0 + dy, dpsi)
            minus = self.rates(y0 - dy, -dpsi)
            jac[:, j] = (np.array(plus) - np.array(minus)) / (2.0 * step)
        return jac

    def linear_wavelength_m(self) -> float:
        """λ0 = 2π/ω of the eigenvalues ±iω of :meth:`jacobian` (seed 000 Eq. 19, numerically).

        Raises
        ------
        ContactError
            The linearised motion is not oscillatory (unstable or degenerate geometry).
        """
        eig = np.linalg.eigvals(self.jacobian())
        omega = float(np.max(np.abs(eig.imag)))
        if omega <= 0.0 or float(np.max(np.abs(eig.real))) > 1e-6 * omega:
            raise ContactError(f'the linearised kinematic motion is not oscillatory: {eig!r}')
        return 2.0 * math.pi / omega

    def wavelength_m(self, amplitude_m: ArrayLike, *, rtol: float = 1e-11) -> Array:
        """Wavelength [m] of the closed kinematic orbit with lateral amplitude ``amplitude_m``.

        The orbit starts at its turning point y = y_c + ŷ, ψ = 0 and is integrated (DOP853) to
        the next crossing of ψ = 0; by reversibility (x → -x) that is half the period.

        Parameters
        ----------
        amplitude_m : array_like, shape (k,) or scalar
            ŷ = y_max - y_c [m], > 0.

        Raises
        ------
        ContactError
            The orbit leaves the profiles (no two-point contact) before closing.
        """
        amplitudes = np.atleast_1d(np.asarray(amplitude_m, dtype=np.float64))
        if not (np.all(np.isfinite(amplitudes)) and np.all(amplitudes > 0.0)):
            raise ParameterError(f'amplitude_m must be finite and > 0, got {amplitude_m!r}')
        y0 = self.central_position_m()
        out = np.empty_like(amplitudes)
        for i, amplitude in enumerate(amplitudes):
            out[i] = self._half_period(y0 + float(amplitude), rtol) * 2.0
        return out.reshape(np.shape(amplitude_m))

    def _half_period(self, y_start: float, rtol: float) -> float:
        last = [self.geometry(y_start, 0.0)]

        def rhs(_s: float, state: Array) -> Array:
            x = self.geometry(float(state[0]), float(state[1]), last[0])
            last[0] = x
            v = self.velocities(float(state[0]), float(state[1]), x)
            return np.array([v[0], v[3]])

        first = rhs(0.0, np.array([y_start, 0.0]))

        def crossing(_s: float, state: Array) -> float:
            return float(state[1])

        crossing.terminal = True  # type: ignore[attr-defined]
        crossing.direction = 1.0 if first[1] < 0.0 else -1.0  # type: ignore[attr-defined]
        scale = max(abs(y_start), 1e-6)
        sol = solve_ivp(
            rhs, (0.0, 1e3), [y_start, 0.0], method='DOP853', rtol=rtol,
            atol=rtol * scale, events=crossing,
        )  # fmt: skip
        if sol.status != 1 or not sol.t_events[0].size:
            raise ContactError(f'the kinematic orbit from y_m = {y_start!r} did not close')
        return float(sol.t_events[0][0])
