"""Full car on two Cooperrider bogies (DYTSI's configuration): parameters and reference equations.

Bodies and degrees of freedom (REP 103: x forward, y left, z up; small angles):

* four wheelsets, i = 1 (leading wheelset of the leading bogie) … 4 (trailing wheelset of the
  trailing bogie), at x = u1 + a, u1 - a, -u1 + a, -u1 - a from the car centre: lateral y,
  vertical z, roll φ, yaw ψ and the spin deviation β = Ω - V/r0 (first order);
* two bogie frames at x = ±u1: lateral, vertical, roll, pitch χ, yaw;
* the car body: lateral, vertical, roll, pitch, yaw.

That is 31 second-order plus 4 first-order equations, a state of 66 (:data:`STATE_NAMES`), the
66 states of DTU's DYTSI Cooperrider model (``CooperriderOrthogonalModel``). Each bogie with its
two wheelsets is the bogie of :mod:`sim_core.half_car` (same primary suspension, same wheel–rail
contact: every wheel's forces come from :func:`sim_core.half_car.wheel_forces`, i.e. the same
tabulated contact, Hertz law and creep laws); the frame gains pitch, and the car body carries
both bogies through the secondary suspension at x = ±u1. A body point at (x, y, z) from its CoG
moves by (-ψ y + χ z, ψ x - φ z, φ y - χ x); each linear element adds k JᵀJ to K and c JᵀJ to C
(J maps q onto the element's deflection). The element positions are DYTSI's:

* primary lateral springs: frame point at axle height (z = -h1), wheelset centre;
* primary longitudinal springs at y = ±s1, frame point at z = -h1 (frame pitch enters);
* primary vertical springs at y = ±s1, frame point at x = ±a (frame pitch enters);
* secondary lateral springs and dampers: car point at z = -(h2 - s2), frame point at z = s2;
* secondary vertical springs and dampers at y = ±s3 (car pitch enters through x = ±u1);
* secondary longitudinal (yaw) springs and dampers at y = ±w, car point at z = -h2 (car pitch
  enters), frame point at its CoG height.

Q0 holds gravity and the preloads: frames and car balance at q = 0 and each wheelset carries
(m_car/4 + m_frame/2 + m_wheelset) g, the static wheel load of the half car. Unlike the half car,
the full car keeps the pendulum terms of the preloaded vertical springs (as DYTSI does): a
vertical preload F_z at a body point at height z above the CoG turns with the body, so a roll φ
(pitch χ) adds the moment -z F_z φ (-z F_z χ), i.e. K gains z F_z on the roll (pitch) diagonal.
The car rests on its secondary springs at v4 below its CoG (-m_car g v4, destabilising); the frame
carries them at v1 + v2 above its CoG and rests on its primary springs at v1 above it.

References: Bigoni, DYTSI, CooperriderOrthogonalModel.cpp (LGPL-3; element positions only);
True & Christiansen (seed 002); REFERENCE.md §4; PEERS.md.
"""

import math
from dataclasses import dataclass, fields
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from sim_core.bogie_params import BogieParams
from sim_core.errors import ParameterError, SimulationError
from sim_core.half_car import (
    CREEP_LAWS,
    HalfCarContact,
    HalfCarParams,
    HalfCarRun,
    RailTrack,
    rail_positions_m,
    speed_at,
    wheel_forces,
)
from sim_core.track.sinusoidal import SinusoidalTrack
from sim_core.validate import positive

__all__ = [
    'DOF_NAMES',
    'DYTSI_SHEAR_MODULUS_PA',
    'N_DOF',
    'N_STATE',
    'N_WHEELSETS',
    'STATE_NAMES',
    'FullCarModel',
    'FullCarParams',
    'gyroscopic_coefficients',
    'reference_rhs',
    'simulate_reference',
    'state_atol',
    'static_equilibrium',
    'suspension_matrices',
    'validate_run',
]

Array = NDArray[np.float64]

#: DYTSI's shear modulus, ``G = 2.1e11/(2*(1-0.27))`` in WheelSetComponent (PEERS.md): 1.74 times
#: the textbook E/(2(1+ν)); the value the comparison with DYTSI uses.
DYTSI_SHEAR_MODULUS_PA = 2.1e11 / (2.0 * (1.0 - 0.27))

N_WHEELSETS = 4
_WHEELSET_DOF = ('lateral', 'vertical', 'roll', 'yaw')
_BODY_DOF = ('lateral', 'vertical', 'roll', 'pitch', 'yaw')
#: Generalised coordinates q (31); the state is [q, q̇, β1 … β4].
DOF_NAMES = (
    *(f'wheelset_{i}/{d}' for i in range(1, N_WHEELSETS + 1) for d in _WHEELSET_DOF),
    *(f'frame_{b}/{d}' for b in (1, 2) for d in _BODY_DOF),
    *(f'car/{d}' for d in _BODY_DOF),
)
N_DOF = len(DOF_NAMES)
STATE_NAMES = (
    *DOF_NAMES,
    *(f'{name}_rate' for name in DOF_NAMES),
    *(f'wheelset_{i}/spin_deviation' for i in range(1, N_WHEELSETS + 1)),
)
N_STATE = len(STATE_NAMES)
_FRAME0 = 4 * N_WHEELSETS  # index of frame_1/lateral
_CAR0 = _FRAME0 + 10  # index of car/lateral


@dataclass(frozen=True, slots=True, kw_only=True)
class FullCarParams(BogieParams):
    """Parameters of the full car, SI units; defaults: DYTSI's Cooperrider case (REFERENCE.md §4).

    Bogie and contact parameters mean what they mean in
    :class:`~sim_core.half_car.HalfCarParams` and default to the same values, except the shear
    modulus, DYTSI's 1.44e11 Pa (:data:`DYTSI_SHEAR_MODULUS_PA`). Car body 44 388 kg, roll
    2.80e5, pitch and yaw 5.0e5 kg m² (DYTSI's CooperriderOrthogonalModel); frame pitch 6780 kg m²;
    bogie centres at ±7.5 m (DYTSI's u1). Seats of the preloaded vertical springs (pendulum terms,
    module docstring): the car's secondary seats ``car_spring_seat_depth_m`` below the car CoG
    (DYTSI's v4), the frame's ``frame_secondary_seat_height_m`` (v1 + v2) and
    ``frame_primary_seat_height_m`` (v1) above the frame CoG.

    ``dytsi_wheelset_moments`` reproduces two choices of DYTSI's WheelSetComponent, for the
    comparison only: no roll moment r F_y of the lateral contact forces, and the gyroscopic
    moments of Euler's equations in body axes, (I_y - I_z) Ω ψ̇ in roll and (I_x - I_y) Ω φ̇ in
    yaw, instead of those of the non-spinning frame, +I_y Ω ψ̇ and -I_y Ω φ̇ (the half car's).
    ``measuring_wheelset`` (1 … 4, leading first) is the wheelset the axle sensor of a pipeline
    run sits on (sim_core/vehicles/full_car.py).
    """

    frame_pitch_inertia_kg_m2: float = 6780.0
    car_mass_kg: float = 44388.0
    car_roll_inertia_kg_m2: float = 2.80e5
    car_pitch_inertia_kg_m2: float = 5.0e5
    car_yaw_inertia_kg_m2: float = 5.0e5
    bogie_semi_spacing_m: float = 7.5
    car_spring_seat_depth_m: float = 0.3096
    frame_secondary_seat_height_m: float = 0.9488
    frame_primary_seat_height_m: float = 0.6488
    shear_modulus_pa: float = DYTSI_SHEAR_MODULUS_PA
    dytsi_wheelset_moments: bool = False
    measuring_wheelset: int = 1

    _ZERO_ALLOWED: ClassVar[frozenset[str]] = BogieParams._ZERO_ALLOWED | {
        'secondary_height_m',
        'car_spring_seat_depth_m',
        'frame_secondary_seat_height_m',
        'frame_primary_seat_height_m',
    }
    _NOT_NUMBERS: ClassVar[frozenset[str]] = BogieParams._NOT_NUMBERS | {
        'dytsi_wheelset_moments',
        'measuring_wheelset',
    }

    def __post_init__(self) -> None:
        BogieParams.__post_init__(self)
        if self.measuring_wheelset not in range(1, N_WHEELSETS + 1) or isinstance(
            self.measuring_wheelset, bool
        ):
            raise ParameterError(
                f'measuring_wheelset must be 1, 2, 3 or 4, got {self.measuring_wheelset!r}'
            )
        if not isinstance(self.dytsi_wheelset_moments, bool):
            raise ParameterError(
                f'dytsi_wheelset_moments must be true or false, got {self.dytsi_wheelset_moments!r}'
            )
        if self.half_wheelbase_m >= self.bogie_semi_spacing_m:
            raise ParameterError(
                f'bogie_semi_spacing_m must exceed half_wheelbase_m, got '
                f'{self.bogie_semi_spacing_m!r} <= {self.half_wheelbase_m!r}'
            )

    @property
    def half_car_params(self) -> HalfCarParams:
        """One bogie under half the car body as :class:`~sim_core.half_car.HalfCarParams`: the
        half car this full car corresponds to (same bogie, contact and wheel loads; half the car
        mass and roll inertia). The full car's wheel law reads its contact fields."""
        names = {spec.name for spec in fields(HalfCarParams)}
        shared = {name: getattr(self, name) for name in names if hasattr(self, name)}
        shared['car_mass_kg'] = 0.5 * self.car_mass_kg
        shared['car_roll_inertia_kg_m2'] = 0.5 * self.car_roll_inertia_kg_m2
        return HalfCarParams(**shared)

    @property
    def static_wheel_load_n(self) -> float:
        """Static vertical load of one wheel, g (m_car/4 + m_frame/2 + m_wheelset)/2 [N]."""
        per_wheelset = 0.25 * self.car_mass_kg + 0.5 * self.frame_mass_kg + self.wheelset_mass_kg
        return 0.5 * per_wheelset * self.gravity_m_s2

    @property
    def wheelset_x_m(self) -> tuple[float, float, float, float]:
        """Longitudinal positions of the four wheelsets from the car centre [m]."""
        u, a = self.bogie_semi_spacing_m, self.half_wheelbase_m
        return u + a, u - a, -u + a, -u - a


def suspension_matrices(params: FullCarParams) -> tuple[Array, Array, Array, Array]:
    """Mass (31,), stiffness K (31, 31), damping C (31, 31) and the static load Q0 (31,)."""
    p = params
    K = np.zeros((N_DOF, N_DOF))
    C = np.zeros((N_DOF, N_DOF))

    def add(k: float, c: float, *terms: tuple[int, float]) -> None:
        J = np.zeros(N_DOF)
        for index, value in terms:
            J[index] += value
        K[:] += k * np.outer(J, J)
        C[:] += c * np.outer(J, J)

    hf, d = p.frame_cog_height_m, p.primary_semi_spacing_m
    hs, hc = p.secondary_height_m, p.car_cog_height_m
    e, w = p.secondary_semi_spacing_m, p.secondary_yaw_semi_spacing_m
    yc, zc, phic, chic, psic = range(_CAR0, _CAR0 + 5)
    for b, xb in ((0, p.bogie_semi_spacing_m), (1, -p.bogie_semi_spacing_m)):
        yf, zf, phif, chif, psif = range(_FRAME0 + 5 * b, _FRAME0 + 5 * b + 5)
        for i, x in ((2 * b, p.half_wheelbase_m), (2 * b + 1, -p.half_wheelbase_m)):
            y, z, phi, psi = range(4 * i, 4 * i + 4)
            for sigma in (1.0, -1.0):
                add(
                    p.primary_lateral_stiffness_n_per_m,
                    0.0,
                    (y, 1.0),
                    (yf, -1.0),
                    (psif, -x),
                    (phif, -hf),
                )
                add(
                    p.primary_longitudinal_stiffness_n_per_m,
                    0.0,
                    (psi, -sigma * d),
                    (psif, sigma * d),
                    (chif, hf),
                )
                add(
                    p.primary_vertical_stiffness_n_per_m,
                    p.primary_vertical_damping_n_s_per_m,
                    (z, 1.0),
                    (zf, -1.0),
                    (phi, sigma * d),
                    (phif, -sigma * d),
                    (chif, x),
                )
        for sigma in (1.0, -1.0):
            add(
                p.secondary_lateral_stiffness_n_per_m,
                p.secondary_lateral_damping_n_s_per_m,
                (yc, 1.0),
                (psic, xb),
                (phic, hc - hs),
                (yf, -1.0),
                (phif, hs),
            )
            add(
                p.secondary_vertical_stiffness_n_per_m,
                p.secondary_vertical_damping_n_s_per_m,
                (zc, 1.0),
                (phic, sigma * e),
                (chic, -xb),
                (zf, -1.0),
                (phif, -sigma * e),
            )
            add(
                p.secondary_longitudinal_stiffness_n_per_m,
                p.secondary_yaw_damping_n_s_per_m,
                (psic, -sigma * w),
                (chic, -hc),
                (psif, sigma * w),
            )
    wheelset = [
        p.wheelset_mass_kg,
        p.wheelset_mass_kg,
        p.wheelset_roll_inertia_kg_m2,
        p.wheelset_yaw_inertia_kg_m2,
    ]
    frame = [
        p.frame_mass_kg,
        p.frame_mass_kg,
        p.frame_roll_inertia_kg_m2,
        p.frame_pitch_inertia_kg_m2,
        p.frame_yaw_inertia_kg_m2,
    ]
    car = [
        p.car_mass_kg,
        p.car_mass_kg,
        p.car_roll_inertia_kg_m2,
        p.car_pitch_inertia_kg_m2,
        p.car_yaw_inertia_kg_m2,
    ]
    g = p.gravity_m_s2
    secondary_load = 0.5 * p.car_mass_kg * g  # per bogie
    primary_load = secondary_load + p.frame_mass_kg * g
    pendulum = -p.car_spring_seat_depth_m * 2.0 * secondary_load
    K[phic, phic] += pendulum
    K[chic, chic] += pendulum
    for b in range(2):
        frame_term = (
            p.frame_primary_seat_height_m * primary_load
            - p.frame_secondary_seat_height_m * secondary_load
        )
        K[_FRAME0 + 5 * b + 2, _FRAME0 + 5 * b + 2] += frame_term
        K[_FRAME0 + 5 * b + 3, _FRAME0 + 5 * b + 3] += frame_term
    mass = np.array(wheelset * N_WHEELSETS + frame * 2 + car)
    Q0 = np.zeros(N_DOF)
    Q0[1 : 4 * N_WHEELSETS : 4] = -2.0 * p.static_wheel_load_n
    return mass, K, C, Q0


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class FullCarModel:
    """The full car assembled: parameters, contact (:class:`~sim_core.half_car.HalfCarContact`),
    the read-only suspension matrices of :func:`suspension_matrices` and the corresponding half
    car's parameters (:attr:`FullCarParams.half_car_params`, whose contact fields the wheel law
    reads)."""

    params: FullCarParams
    contact: HalfCarContact
    mass: Array
    stiffness: Array
    damping: Array
    static_load: Array
    half_car_params: HalfCarParams

    @classmethod
    def build(cls, params: FullCarParams, contact: HalfCarContact) -> 'FullCarModel':
        """Assemble the model of ``params`` on ``contact``."""
        arrays = suspension_matrices(params)
        for array in arrays:
            array.flags.writeable = False
        mass, K, C, Q0 = arrays
        return cls(
            params=params, contact=contact, mass=mass, stiffness=K, damping=C, static_load=Q0,
            half_car_params=params.half_car_params,
        )  # fmt: skip

    @property
    def wheelset_offsets_m(self) -> tuple[float, ...]:
        """Distance of each wheelset behind the leading one [m]."""
        x = self.params.wheelset_x_m
        return tuple(x[0] - xi for xi in x)

    def contact_state(self, x: Array, s_m: float, track: RailTrack) -> list[tuple[float, float]]:
        """Relative displacements (u_L, u_R) of each wheelset at leading-wheelset distance s."""
        out = []
        for i, offset in enumerate(self.wheelset_offsets_m):
            left, right = rail_positions_m(track, s_m - offset)
            out.append((x[4 * i] - left, x[4 * i] - right))
        return out


def gyroscopic_coefficients(p: FullCarParams) -> tuple[float, float]:
    """Coefficients (roll per Ω ψ̇, yaw per Ω φ̇) of the wheelset's gyroscopic moments [kg m²]."""
    if p.dytsi_wheelset_moments:
        return (
            p.wheelset_spin_inertia_kg_m2 - p.wheelset_yaw_inertia_kg_m2,
            p.wheelset_roll_inertia_kg_m2 - p.wheelset_spin_inertia_kg_m2,
        )
    return p.wheelset_spin_inertia_kg_m2, -p.wheelset_spin_inertia_kg_m2


def reference_rhs(
    model: FullCarModel,
    x: Array,
    s_m: float,
    speed_m_s: float,
    accel_m_s2: float,
    track: RailTrack,
    wheel_out: Array | None = None,
) -> Array:
    """dx/dt of the full car (numpy reference), shape (66,); arguments as
    :func:`sim_core.half_car.reference_rhs`, ``wheel_out`` of shape (4, 2, 3)."""
    p, c = model.params, model.contact
    contact_params = model.half_car_params
    q, qd, beta = x[:N_DOF], x[N_DOF : 2 * N_DOF], x[2 * N_DOF :]
    Q = model.static_load - model.stiffness @ q - model.damping @ qd
    dbeta = np.zeros(N_WHEELSETS)
    for i, (u_left, u_right) in enumerate(model.contact_state(x, s_m, track)):
        _, z, phi, psi = q[4 * i : 4 * i + 4]
        rates = (qd[4 * i], qd[4 * i + 1], qd[4 * i + 2], qd[4 * i + 3])
        omega = speed_m_s / c.nominal_radius_m + beta[i]
        total = np.zeros(6)
        for j, (side, u) in enumerate((('left', u_left), ('right', u_right))):
            fx, fy, fz, roll, yaw, spin, n = wheel_forces(
                contact_params, c, side, u, z, phi, psi, rates, omega, speed_m_s
            )
            if p.dytsi_wheelset_moments:
                roll -= float(c.row(side, u)[0]) * fy  # column 0: rolling radius
            total += (fx, fy, fz, roll, yaw, spin)
            if wheel_out is not None:
                wheel_out[i, j] = ((-fy if side == 'left' else fy), fz, n)
        gyro_roll, gyro_yaw = gyroscopic_coefficients(p)
        Q[4 * i] += total[1]
        Q[4 * i + 1] += total[2]
        Q[4 * i + 2] += total[3] + gyro_roll * omega * rates[3]
        Q[4 * i + 3] += total[4] + gyro_yaw * omega * rates[2]
        dbeta[i] = total[5] / p.wheelset_spin_inertia_kg_m2 - accel_m_s2 / c.nominal_radius_m
    return np.concatenate([qd, Q / model.mass, dbeta])


def static_equilibrium(model: FullCarModel, speed_m_s: float = 30.0) -> Array:
    """State (66,) at rest on straight track (q̈ = 0, β̇ = 0, q̇ = 0), by Newton's method
    (scipy's ``root``, as :func:`sim_core.half_car.static_equilibrium`); SimulationError if it
    does not converge."""
    from scipy.optimize import root

    speed = positive('speed_m_s', speed_m_s)
    straight = SinusoidalTrack(alignment_amplitude_m=0.0)
    n_unknown = N_DOF + N_WHEELSETS
    scale = 1e-4
    weights = np.concatenate(
        [model.mass, np.full(N_WHEELSETS, model.params.wheelset_spin_inertia_kg_m2)]
    )

    def residual(v: Array) -> Array:
        x = np.concatenate([v[:N_DOF] * scale, np.zeros(N_DOF), v[N_DOF:] * scale])
        f = reference_rhs(model, x, 0.0, speed, 0.0, straight)
        out = np.concatenate([f[N_DOF : 2 * N_DOF], f[2 * N_DOF :]]) * weights * 1e-3
        return np.asarray(out, dtype=np.float64)

    # start from the rigid-contact height lowered by the static approach (0 on an RSGEO table,
    # whose z is measured from the loaded configuration), every body moved down with it
    row = model.contact.row('left', 0.0)
    z0 = row[3] - (row[6] - row[4]) / row[12]  # height, q0, offset, cos δ (CONTACT_COLUMNS)
    guess = np.zeros(n_unknown)
    guess[[k for k, name in enumerate(DOF_NAMES) if name.endswith('/vertical')]] = z0 / scale
    solution = root(residual, guess, method='hybr', options={'xtol': 1e-12})
    if np.max(np.abs(residual(solution.x))) > 1e-6:
        raise SimulationError(f'static equilibrium not found: {solution.message}')
    v = solution.x * scale
    return np.concatenate([v[:N_DOF], np.zeros(N_DOF), v[N_DOF:]])


def state_atol(position: float = 1e-9, rate: float = 1e-6) -> Array:
    """Absolute tolerances (66,): ``position`` for q, ``rate`` for q̇ and β (as the half car)."""
    return np.concatenate(
        [
            np.full(N_DOF, positive('position', position)),
            np.full(N_DOF + N_WHEELSETS, positive('rate', rate)),
        ]
    )


def validate_run(
    x0: Array, speed_m_s: float, distance_m: float, spacing_m: float, accel_m_s2: float
) -> tuple[Array, float]:
    """Check the run arguments at the door; returns (x0 as float array, duration [s])."""
    positive('speed_m_s', speed_m_s)
    positive('distance_m', distance_m)
    positive('spacing_m', spacing_m)
    x = np.array(x0, dtype=np.float64)
    if x.shape != (N_STATE,):
        raise ParameterError(f'x0 must have shape ({N_STATE},), got {x.shape}')
    if not np.all(np.isfinite(x)):
        raise SimulationError('x0 must be finite')
    if not math.isfinite(accel_m_s2):
        raise ParameterError(f'accel_m_s2 must be finite, got {accel_m_s2!r}')
    end_speed_sq = speed_m_s**2 + 2.0 * accel_m_s2 * distance_m
    if end_speed_sq < 1.0:
        raise ParameterError(
            f'accel_m_s2 = {accel_m_s2!r} stops the vehicle before distance_m = {distance_m!r}'
        )
    duration = (
        distance_m / speed_m_s
        if accel_m_s2 == 0.0
        else (math.sqrt(end_speed_sq) - speed_m_s) / accel_m_s2
    )
    return x, duration


def simulate_reference(
    model: FullCarModel,
    track: RailTrack,
    *,
    speed_m_s: float,
    distance_m: float,
    x0: Array,
    spacing_m: float = 0.25,
    accel_m_s2: float = 0.0,
    rtol: float = 1e-6,
    atol: float | Array | None = None,
    max_step_s: float = 2e-3,
) -> HalfCarRun:
    """Reference run: :func:`reference_rhs` with scipy's RK45, rows every ``spacing_m``.

    The result is a :class:`~sim_core.half_car.HalfCarRun` with (n, 66) states; the run stops at
    a flange climb (a wheel beyond its table's climb limit).
    """
    from scipy.integrate import solve_ivp

    x, duration = validate_run(x0, speed_m_s, distance_m, spacing_m, accel_m_s2)
    c = model.contact
    if model.params.creep_law not in CREEP_LAWS:  # pragma: no cover - checked by the params
        raise ParameterError(f'unknown creep law {model.params.creep_law!r}')

    def rhs(t: float, state: Array) -> Array:
        s, v = speed_at(t, speed_m_s, accel_m_s2)
        return reference_rhs(model, state, s, v, accel_m_s2, track)

    def climb(t: float, state: Array) -> float:
        s, _ = speed_at(t, speed_m_s, accel_m_s2)
        pairs = model.contact_state(state, s, track)
        return min(min(c.climb_left_m - ul, ur - c.climb_right_m) for ul, ur in pairs)

    climb.terminal = True  # type: ignore[attr-defined]
    n_out = math.floor(distance_m / spacing_m + 1e-9) + 1
    s_out = np.arange(n_out) * spacing_m
    if accel_m_s2 == 0.0:
        t_out = s_out / speed_m_s
    else:
        t_out = (-speed_m_s + np.sqrt(speed_m_s**2 + 2 * accel_m_s2 * s_out)) / accel_m_s2
    solution = solve_ivp(
        rhs,
        (0.0, duration),
        x,
        method='RK45',
        t_eval=np.minimum(t_out, duration),
        rtol=rtol,
        atol=state_atol() if atol is None else atol,
        max_step=max_step_s,
        events=(climb,),
    )
    reason, message = 'completed', 'reached the end of the run'
    stop_t = float(solution.t[-1]) if solution.t.size else 0.0
    if solution.status == 1 and solution.t_events[0].size:
        reason, stop_t, message = 'flange_climb', float(solution.t_events[0][0]), 'flange climb'
    elif solution.status < 0:
        reason, message = 'step_size', str(solution.message)
    t_s = np.asarray(solution.t, dtype=np.float64)
    return HalfCarRun(
        s_m=np.array([speed_at(t, speed_m_s, accel_m_s2)[0] for t in t_s]),
        t_s=t_s,
        states=np.asarray(solution.y.T, dtype=np.float64),
        speed_m_s=speed_m_s + accel_m_s2 * t_s,
        stop_reason=reason,
        stop_s_m=speed_at(stop_t, speed_m_s, accel_m_s2)[0],
        stop_t_s=stop_t,
        message=message,
        steps=int(solution.t.size),
        evaluations=int(solution.nfev),
    )
