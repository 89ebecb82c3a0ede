"""Nonlinear dynamic single wheelset on tabulated contact: parameters and reference equations.

A wheelset (mass m, yaw inertia J) with lateral displacement y and yaw ψ (REP 103: y left, ψ
about z up) is tied by its primary suspension to a frame that moves at speed V along the design
centreline (y_frame = ψ_frame = 0): a lateral spring and damper k_y, c_y and a longitudinal
spring and damper k_x, c_x on each side at ±d (yaw stiffness k_ψ = 2 k_x d², damping
c_ψ = 2 c_x d²). The state is x = [y, ψ, ẏ, ψ̇] (:data:`STATE_NAMES`). The rails of any track
(``sample(s)``, :class:`~sim_core.half_car.RailTrack`) shift each wheel's lookup in the half car's
contact table (:class:`~sim_core.half_car.HalfCarContact`): u_L = y - y_left(s),
u_R = y - y_right(s) give r_w, the contact angle δ_w (track frame), the lateral contact
position a_w and the Hertz semi-axes and Kalker coefficients at the table's load N0_w.

Vertical displacement and roll follow the contact geometry (quasi-static: their inertia is
neglected) and each wheel carries half the axle load W vertically,

    s F_w sin δ_w + N_w cos δ_w = W/2,

solved for N_w without creep, then once more with the creep force F_w of that solution (one
fixed-point step); so the lateral force of the normal forces is the classical gravitational
stiffness W/2 (tan δ_R - tan δ_L) plus friction, and Y/Q follows Nadal's relation at a flange.
The load transfer by the roll moment of the lateral forces is not modelled: enforcing the rigid
wheelset's roll equilibrium about its centre instead (lateral reaction at axle height) tips it as
soon as a single-point flange contact is steeper than atan(a/r) ≈ 60°, and the tabulated static
normal forces (N0 of the RSGEO table falls to 23 kN at the flange) hold no flange at speed.

Creepages (no spin deviation: Ω = V/r0, rails at rest; the standard expressions with the table's
r, a, δ)

    ξx = 1 - r_w/r0 + (ψ ẏ ∓ a_w ψ̇)/V,   ξy = (ẏ - V ψ) cos δ_w / V,
    φs = (∓ (V/r0) sin δ_w + ψ̇ cos δ_w) / V,

with Kalker's linear law Fx = -G ab C11 ξx, Fy = -G ab (C22 ξy + √(ab) C23 φs) (semi-axes
scaled by (N/N0)^(1/3)), saturated by the half car's laws (Shen–Hedrick–Elkins or Polach,
:data:`~sim_core.half_car.CREEP_LAWS`). The equations of motion are

    m ÿ = Σ_w (Fx_w ψ + F_w cos δ_w - s N_w sin δ_w) - k_y y - c_y ẏ,
    J ψ̈ = -Σ_w s a_w (Fx_w - F_w ψ cos δ_w + Fy_w ψ) - k_ψ ψ - c_ψ ψ̇,

so the lateral components of the normal forces (gravitational stiffness) and the spin creep are
included, unlike the linear wheelset of seed 000 (:mod:`sim_core.linear_wheelset`); the
gyroscopic moment of the roll rate and the roll and vertical inertia are neglected.

References: Meijaard (seed 000) eqs. 27-30; True & Christiansen (seed 002) and DYTSI for the
creepages and forces; Wickens, Fundamentals of rail vehicle dynamics (2003) §2-3; REFERENCE.md §4-5.
"""

import math
from dataclasses import dataclass, field, fields

import numpy as np
from numpy.typing import NDArray

from sim_core.contact.creep import saturate
from sim_core.errors import ParameterError
from sim_core.half_car import (
    _A0,
    _ARM,
    _B0,
    _C11,
    _C22,
    _C23,
    _COSD,
    _N0,
    _R,
    _SIND,
    CREEP_LAWS,
    HalfCarContact,
    HalfCarParams,
    HalfCarRun,
    RailTrack,
    speed_at,
)
from sim_core.validate import finite, non_negative, positive

__all__ = [
    'STATE_NAMES',
    'NonlinearWheelset',
    'NonlinearWheelsetParams',
    'RailSamples',
    'output_times_s',
    'reference_rhs',
    'run_duration_s',
    'simulate_reference',
    'wheel_loads',
]

Array = NDArray[np.float64]

#: Order of the state vector x = [y, ψ, ẏ, ψ̇] (``track`` frame, absolute).
STATE_NAMES = ('lateral', 'yaw', 'lateral_rate', 'yaw_rate')


def _default_axle_load_n() -> float:
    return 2.0 * HalfCarParams().static_wheel_load_n


@dataclass(frozen=True, slots=True, kw_only=True)
class NonlinearWheelsetParams:
    """Parameters of the nonlinear wheelset, SI units; defaults: the DYTSI leading wheelset.

    Wheelset 1022 kg, 678 kg m² (REFERENCE.md §4, :class:`~sim_core.half_car.HalfCarParams`);
    primary lateral springs 2 × 1.823e6 N/m, longitudinal springs 3.646e6 N/m per side at
    ±0.62 m (k_ψ = 2.80e6 N m/rad), no primary damping (as DYTSI); axle load of the half car's
    wheelset, 2 × g (m_car + m_frame + 2 m_wheelset)/4 = 133.2 kN; μ = 0.15, G = 8.1e10 Pa,
    Shen–Hedrick–Elkins creep. ``creep_factor`` scales the shear modulus of the tangential
    problem (1: Kalker; large: the kinematic limit). Nadal's quotient above ``nadal_limit``
    (None: the table's limit at its steepest flange angle) over ``nadal_window_m`` stops the
    compiled run as a derailment.
    """

    mass_kg: float = 1022.0
    yaw_inertia_kg_m2: float = 678.0
    lateral_stiffness_n_per_m: float = 2.0 * 1.823e6
    lateral_damping_n_s_per_m: float = 0.0
    longitudinal_stiffness_n_per_m: float = 3.646e6
    longitudinal_damping_n_s_per_m: float = 0.0
    longitudinal_semi_spacing_m: float = 0.62
    axle_load_n: float = field(default_factory=_default_axle_load_n)
    friction_coefficient: float = 0.15
    shear_modulus_pa: float = 8.1e10
    creep_factor: float = 1.0
    creep_law: str = 'shen_hedrick_elkins'
    nadal_limit: float | None = None
    nadal_window_m: float = 2.0

    def __post_init__(self) -> None:
        zero_allowed = {
            'lateral_stiffness_n_per_m',
            'lateral_damping_n_s_per_m',
            'longitudinal_stiffness_n_per_m',
            'longitudinal_damping_n_s_per_m',
            'nadal_window_m',
        }
        for spec in fields(self):
            value = getattr(self, spec.name)
            if spec.name == 'creep_law' or (spec.name == 'nadal_limit' and value is None):
                continue
            check = non_negative if spec.name in zero_allowed else positive
            check(spec.name, value)
        if self.creep_law not in CREEP_LAWS:
            raise ParameterError(
                f'creep_law must be one of {sorted(CREEP_LAWS)}, got {self.creep_law!r}'
            )
        if self.friction_coefficient > 1.0:
            raise ParameterError(
                f'friction_coefficient must be <= 1, got {self.friction_coefficient!r}'
            )
        if self.longitudinal_semi_spacing_m > 3.0:
            raise ParameterError(
                'longitudinal_semi_spacing_m must be in metres (<= 3), got '
                f'{self.longitudinal_semi_spacing_m!r}'
            )

    @classmethod
    def from_half_car(cls, half_car: HalfCarParams) -> 'NonlinearWheelsetParams':
        """The leading wheelset of ``half_car``: its masses, primary springs, contact and load."""
        return cls(
            mass_kg=half_car.wheelset_mass_kg,
            yaw_inertia_kg_m2=half_car.wheelset_yaw_inertia_kg_m2,
            lateral_stiffness_n_per_m=2.0 * half_car.primary_lateral_stiffness_n_per_m,
            longitudinal_stiffness_n_per_m=half_car.primary_longitudinal_stiffness_n_per_m,
            longitudinal_semi_spacing_m=half_car.primary_semi_spacing_m,
            axle_load_n=2.0 * half_car.static_wheel_load_n,
            friction_coefficient=half_car.friction_coefficient,
            shear_modulus_pa=half_car.shear_modulus_pa,
            creep_law=half_car.creep_law,
            nadal_limit=half_car.nadal_limit,
            nadal_window_m=half_car.nadal_window_m,
        )

    @property
    def yaw_stiffness_n_m_per_rad(self) -> float:
        """k_ψ = 2 k_x d² [N m/rad]."""
        return 2.0 * self.longitudinal_stiffness_n_per_m * self.longitudinal_semi_spacing_m**2

    @property
    def yaw_damping_n_m_s_per_rad(self) -> float:
        """c_ψ = 2 c_x d² [N m s/rad]."""
        return 2.0 * self.longitudinal_damping_n_s_per_m * self.longitudinal_semi_spacing_m**2


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class NonlinearWheelset:
    """The wheelset's parameters on a contact table (``contact``), ready for the equations."""

    params: NonlinearWheelsetParams
    contact: HalfCarContact

    @property
    def nadal_limit(self) -> float:
        """Nadal's Y/Q limit used by the derailment event."""
        if self.params.nadal_limit is not None:
            return self.params.nadal_limit
        return self.contact.nadal_limit(self.params.friction_coefficient)


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class RailSamples:
    """Both rails on a uniform grid, s_k = ``s0_m`` + k ``step_m``, interpolated linearly.

    Both implementations read the track through this grid, so they see the same input.
    ``rails`` has shape (n, 2): (y_left, y_right) [m].
    """

    s0_m: float
    step_m: float
    rails: Array

    @classmethod
    def of(cls, track: RailTrack, end_m: float, step_m: float = 0.05) -> 'RailSamples':
        """Sample ``track`` from -1 m to ``end_m`` + 1 m every ``step_m``."""
        step = positive('track_spacing_m', step_m)
        n = math.ceil((finite('end_m', end_m) + 2.0) / step) + 1
        geometry = track.sample(np.asarray(-1.0 + step * np.arange(n), dtype=np.float64))
        rails = np.column_stack([geometry.left_m, geometry.right_m]).astype(np.float64)
        if not np.all(np.isfinite(rails)):
            raise ParameterError('track: the rail geometry must be finite over the run')
        rails.flags.writeable = False
        return cls(s0_m=-1.0, step_m=step, rails=rails)

    def at(self, s_m: float) -> tuple[float, float]:
        """(y_left, y_right) at ``s_m`` [m] (clamped to the grid)."""
        x = (s_m - self.s0_m) / self.step_m
        k = min(max(math.floor(x), 0), self.rails.shape[0] - 2)
        t = min(max(x - k, 0.0), 1.0)
        left, right = self.rails[k] + t * (self.rails[k + 1] - self.rails[k])
        return float(left), float(right)


def reference_rhs(
    model: NonlinearWheelset,
    x: Array,
    s_m: float,
    speed_m_s: float,
    rails: RailSamples | tuple[float, float],
    wheel_out: Array | None = None,
) -> Array:
    """dx/dt (4,) of the wheelset (numpy reference; equations in the module docstring).

    ``rails`` is the rail grid, or (y_left, y_right) at the wheelset directly. ``wheel_out``, if
    given with shape (2, 4), receives per wheel (left, right): u [m], N [N], Y [N] (lateral force
    of the rail toward the track centre, > 0 presses the flange) and Q [N] (vertical force).
    """
    p, c = model.params, model.contact
    y, psi, ydot, psidot = (float(v) for v in x)
    y_left, y_right = rails.at(s_m) if isinstance(rails, RailSamples) else rails
    v, r0 = speed_m_s, c.nominal_radius_m
    rows, creepages = [], []
    for side, sign, u in (('left', 1.0, y - y_left), ('right', -1.0, y - y_right)):
        row = c.row(side, u)
        r, arm, cosd, sind = row[_R], row[_ARM], row[_COSD], row[_SIND]
        xi_x = 1.0 - r / r0 + (psi * ydot - sign * arm * psidot) / v
        xi_y = (ydot - v * psi) * cosd / v
        spin = (-sign * (v / r0) * sind + psidot * cosd) / v
        rows.append(row)
        creepages.append((xi_x, xi_y, spin))
    creep = np.zeros((2, 2))
    normal = np.zeros(2)
    for _ in range(2):  # normal forces without creep, then with the creep of that solution
        for w, (row, sign) in enumerate(zip(rows, (1.0, -1.0), strict=True)):
            normal[w] = (0.5 * p.axle_load_n - sign * creep[w, 1] * row[_SIND]) / row[_COSD]
        for w, (row, (xi_x, xi_y, spin)) in enumerate(zip(rows, creepages, strict=True)):
            if normal[w] <= 0.0:
                creep[w] = 0.0
                continue
            scale = (normal[w] / row[_N0]) ** (1.0 / 3.0)
            a, b = row[_A0] * scale, row[_B0] * scale
            g_mod = p.shear_modulus_pa * p.creep_factor
            gab = g_mod * a * b
            fx_lin = -gab * row[_C11] * xi_x
            fy_lin = -gab * (row[_C22] * xi_y + math.sqrt(a * b) * row[_C23] * spin)
            creep[w] = saturate(
                CREEP_LAWS[p.creep_law], fx_lin, fy_lin, xi_x, xi_y, spin, row[_C11], row[_C22],
                row[_C23], a, b, p.friction_coefficient * normal[w], g_mod,
            )  # fmt: skip
    lateral = yaw = 0.0
    for w, (row, sign) in enumerate(zip(rows, (1.0, -1.0), strict=True)):
        fx, fy = creep[w]
        n = max(normal[w], 0.0)
        arm, cosd, sind = row[_ARM], row[_COSD], row[_SIND]
        force_y = fx * psi + fy * cosd - sign * n * sind
        lateral += force_y
        yaw -= sign * arm * (fx - fy * psi * cosd + force_y * psi)
        if wheel_out is not None:
            u = y - (y_left if sign > 0 else y_right)
            wheel_out[w] = (u, normal[w], -sign * force_y, sign * fy * sind + n * cosd)
    lateral -= p.lateral_stiffness_n_per_m * y + p.lateral_damping_n_s_per_m * ydot
    yaw -= p.yaw_stiffness_n_m_per_rad * psi + p.yaw_damping_n_m_s_per_rad * psidot
    return np.array([ydot, psidot, lateral / p.mass_kg, yaw / p.yaw_inertia_kg_m2])


def run_duration_s(speed_m_s: float, distance_m: float, accel_m_s2: float) -> float:
    """Time to cover ``distance_m`` from ``speed_m_s`` at constant ``accel_m_s2`` [s]."""
    v0, distance = positive('speed_m_s', speed_m_s), positive('distance_m', distance_m)
    accel = finite('accel_m_s2', accel_m_s2)
    end_squared = v0 * v0 + 2.0 * accel * distance
    if end_squared < 1.0:
        raise ParameterError(
            f'accel_m_s2 = {accel!r} stops the vehicle before distance_m = {distance!r}'
        )
    return distance / v0 if accel == 0.0 else (math.sqrt(end_squared) - v0) / accel


def output_times_s(s_m: Array, speed_m_s: float, accel_m_s2: float) -> Array:
    """Times at which the wheelset passes the distances ``s_m`` (constant acceleration) [s]."""
    if accel_m_s2 == 0.0:
        return np.asarray(s_m / speed_m_s, dtype=np.float64)
    root = np.sqrt(speed_m_s**2 + 2.0 * accel_m_s2 * s_m)
    return np.asarray((root - speed_m_s) / accel_m_s2, dtype=np.float64)


def simulate_reference(
    model: NonlinearWheelset,
    track: RailTrack,
    *,
    speed_m_s: float,
    distance_m: float,
    x0: Array,
    spacing_m: float = 0.25,
    accel_m_s2: float = 0.0,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    track_spacing_m: float = 0.05,
) -> HalfCarRun:
    """Reference run: :func:`reference_rhs` with scipy's RK45, rows every ``spacing_m``.

    Terminal events: flange climb (a wheel beyond its table's climb limit) and wheel lift (a
    normal force reaching zero); Nadal's quotient is checked by the compiled run only. The
    result's ``states`` have shape (n, 4) in :data:`STATE_NAMES` order.
    """
    from scipy.integrate import solve_ivp

    duration = run_duration_s(speed_m_s, distance_m, accel_m_s2)
    positive('spacing_m', spacing_m)
    x = np.array(x0, dtype=np.float64)
    if x.shape != (4,) or not np.all(np.isfinite(x)):
        raise ParameterError(f'x0 must be 4 finite numbers, got {x0!r}')
    rails = RailSamples.of(track, distance_m, track_spacing_m)
    c = model.contact

    def rhs(t: float, state: Array) -> Array:
        s, v = speed_at(t, speed_m_s, accel_m_s2)
        return reference_rhs(model, state, s, v, rails)

    def climb(t: float, state: Array) -> float:
        left, right = rails.at(speed_at(t, speed_m_s, accel_m_s2)[0])
        return float(min(c.climb_left_m - (state[0] - left), (state[0] - right) - c.climb_right_m))

    wheels = np.zeros((2, 4))

    def lift(t: float, state: Array) -> float:
        s, v = speed_at(t, speed_m_s, accel_m_s2)
        reference_rhs(model, state, s, v, rails, wheels)
        return float(np.min(wheels[:, 1]))

    for event in (climb, lift):
        event.terminal = True  # type: ignore[attr-defined]
    s_out = np.arange(math.floor(distance_m / spacing_m + 1e-9) + 1, dtype=np.float64) * spacing_m
    t_out = np.minimum(output_times_s(s_out, speed_m_s, accel_m_s2), duration)
    solution = solve_ivp(
        rhs, (0.0, duration), x, method='RK45', t_eval=t_out, rtol=rtol, atol=atol,
        events=(climb, lift),
    )  # fmt: skip
    reason, stop_t = 'completed', duration
    if solution.status == 1:
        for name, times in zip(('flange_climb', 'wheel_lift'), solution.t_events, strict=True):
            if times.size:
                reason, stop_t = name, float(times[0])
                break
    elif solution.status < 0:
        reason, stop_t = 'step_size', float(solution.t[-1]) if solution.t.size else 0.0
    t_s = np.asarray(solution.t, dtype=np.float64)
    stop_s = speed_at(stop_t, speed_m_s, accel_m_s2)[0]
    return HalfCarRun(
        s_m=np.array([speed_at(t, speed_m_s, accel_m_s2)[0] for t in t_s]), t_s=t_s,
        states=np.asarray(solution.y.T, dtype=np.float64),
        speed_m_s=speed_m_s + accel_m_s2 * t_s, stop_reason=reason, stop_s_m=stop_s,
        stop_t_s=stop_t, message=f'{reason.replace("_", " ")} at s = {stop_s:.3f} m, '
        f't = {stop_t:.4f} s', steps=int(t_s.size), evaluations=int(solution.nfev),
    )  # fmt: skip


def wheel_loads(
    model: NonlinearWheelset, track: RailTrack, run: HalfCarRun, track_spacing_m: float = 0.05
) -> Array:
    """(u, N, Y, Q) of both wheels at every row of ``run``, shape (n, 2, 4) (:func:`reference_rhs`)."""
    rails = RailSamples.of(track, float(run.s_m[-1]) if run.s_m.size else 1.0, track_spacing_m)
    out = np.zeros((run.s_m.size, 2, 4))
    for k in range(run.s_m.size):
        reference_rhs(
            model, run.states[k], float(run.s_m[k]), float(run.speed_m_s[k]), rails, out[k]
        )
    return out
