"""Half car on a Cooperrider bogie (seed 002): parameters, contact table and reference equations.

Bodies and degrees of freedom (REP 103: x forward, y left, z up; small angles):

* two wheelsets i = 1 (leading, at x = +a) and 2 (trailing, x = -a): lateral y, vertical z, roll φ,
  yaw ψ and the spin deviation β = Ω - V/r0 (first order);
* the bogie frame: lateral, vertical, roll, yaw;
* half of the car body: lateral, roll (its vertical and yaw motions are suppressed).

That is 14 second-order plus 2 first-order equations, a state of 30 (:data:`STATE_NAMES`):
x = [q (14), q̇ (14), β1, β2]. The suspension is linear, so its generalised force is
Q_s = Q0 - K q - C q̇ with K, C assembled once from the spring and damper elements
(:func:`suspension_matrices`) and Q0 the preloads, which make the frame and car float in
equilibrium at q = 0 and press each wheelset down by (m_car + m_frame)/2 g.

Wheel–rail contact (after DYTSI, the Cooperrider-bogie code of the seed authors' group at DTU):
every wheel looks up its contact in a :class:`HalfCarContact` table at its displacement relative
to its own rail, u_L = y - y_left(s) and u_R = y - y_right(s) (the rails of any track with
``sample(s)``, such as :class:`~sim_core.track.sinusoidal.SinusoidalTrack`, shift the lookup, so a gauge
change moves each wheel's contact separately). The normal approach of wheel w is

    q_w = p_w(u) - (z - h_w(u) ± φ a_w(u)) cos δ_w(u),   N_w = N0_w (q_w / q0_w)^1.5  (q_w > 0),

with the contact angle δ, the lateral contact position a_w on the wheel, the rigid-contact height
h_w and the static penetration offset p_w of the table (Hertz: N ∝ q^1.5, calibrated to the static
load N0 and penetration q0 of the table row); the semi-axes scale as (N/N0)^(1/3). Creepages
(DYTSI, tangent track, rails at rest so slip velocities are absolute):

    ξx = [V + ψ ẏ + r (ψ φ̇ - Ω) ∓ a ψ̇] / V,   Ω = V/r0 + β,
    ξy = [(ẏ - V ψ + φ ż + r φ̇) cos δ ± (ż ± a φ̇ - φ ẏ) sin δ] / V,
    φs = [∓ (Ω - ψ φ̇) sin δ + ψ̇ cos δ] / V,

(upper sign left wheel). The creep force is Kalker's linear law Fx = -G ab C11 ξx,
Fy = -G ab (C22 ξy + √(ab) C23 φs) saturated by Shen–Hedrick–Elkins, or Polach's law
(:data:`CREEP_LAWS`). Contact forces and moments on the wheelset follow DYTSI, plus the roll
moment r Fy of the lateral forces and the gyroscopic moments ±I_y Ω ψ̇, ∓I_y Ω φ̇ of the spinning
wheelset. Gravity acts on wheelsets and frame; the geometric stiffness of the preloaded suspension
and the pendulum terms of frame and car are neglected. The car body has no vertical freedom, so
its secondary springs pass 2 k z_frame less (or more) than its weight to the frame when the frame
settles by z_frame (0.06 % of the weight for the 0.24 mm Hertz settlement on S1002/60E1).

References: True & Christiansen (seed 002); Bigoni, DYTSI, WheelSetComponent.cpp (LGPL-3,
equations only); Kalker (1990); Shen, Hedrick & Elkins (1983); Polach (1999); REFERENCE.md §4–§5.
"""

import math
from dataclasses import dataclass, field
from typing import ClassVar, Protocol

import numpy as np
from numpy.typing import NDArray

from sim_core.bogie_params import CREEP_LAWS, BogieParams
from sim_core.contact.creep import kalker_coefficients, saturate
from sim_core.contact.geometry import ContactGeometry
from sim_core.contact.hertz import contact_modulus, curvature_sums, hertz_contact
from sim_core.contact.table import RsgeoTable
from sim_core.errors import ParameterError
from sim_core.run import nadal_limit
from sim_core.track.sinusoidal import RailGeometry, SinusoidalTrack
from sim_core.validate import positive

__all__ = [
    'CONTACT_COLUMNS',
    'CREEP_LAWS',
    'DOF_NAMES',
    'N_DOF',
    'N_STATE',
    'STATE_NAMES',
    'STOP_REASONS',
    'HalfCarContact',
    'HalfCarModel',
    'HalfCarParams',
    'HalfCarRun',
    'RailTrack',
    'contact_from_geometry',
    'contact_from_rsgeo',
    'rail_positions_m',
    'reference_rhs',
    'simulate_reference',
    'speed_at',
    'state_atol',
    'static_equilibrium',
    'suspension_matrices',
    'validate_run',
    'wheel_forces',
    'wheel_loads',
]

Array = NDArray[np.float64]

#: Generalised coordinates q (14); the state is [q, q̇, β1, β2].
DOF_NAMES = (
    'wheelset_1/lateral',
    'wheelset_1/vertical',
    'wheelset_1/roll',
    'wheelset_1/yaw',
    'wheelset_2/lateral',
    'wheelset_2/vertical',
    'wheelset_2/roll',
    'wheelset_2/yaw',
    'frame/lateral',
    'frame/vertical',
    'frame/roll',
    'frame/yaw',
    'car/lateral',
    'car/roll',
)
N_DOF = len(DOF_NAMES)
STATE_NAMES = (
    *DOF_NAMES,
    *(f'{name}_rate' for name in DOF_NAMES),
    'wheelset_1/spin_deviation',
    'wheelset_2/spin_deviation',
)
N_STATE = len(STATE_NAMES)

#: Columns of one wheel's contact table (:class:`HalfCarContact`), each over the wheel's
#: displacement relative to its rail: rolling radius, contact angle (track frame, > 0 leaning
#: toward the track centre), lateral contact position on the wheel from the wheelset centre
#: (> 0), rigid-contact height of the wheelset centre, penetration offset, static normal force,
#: static penetration, Hertz semi-axes at that force, Kalker C11, C22, C23, and cos δ, sin δ
#: (interpolated as columns: the right-hand side then needs no trigonometry of δ).
CONTACT_COLUMNS = (
    'r',
    'delta',
    'arm',
    'height',
    'offset',
    'n0',
    'q0',
    'a0',
    'b0',
    'c11',
    'c22',
    'c23',
    'cos_delta',
    'sin_delta',
)
(_R, _DELTA, _ARM, _HEIGHT, _OFFSET, _N0, _Q0, _A0, _B0, _C11, _C22, _C23, _COSD, _SIND) = range(
    14
)


@dataclass(frozen=True, slots=True, kw_only=True)
class HalfCarParams(BogieParams):
    """Parameters of the half car, SI units; defaults: the DYTSI Cooperrider set (REFERENCE.md §4).

    Masses and inertias: wheelset 1022 kg (roll and yaw 678, spin 80 kg m²), bogie frame
    2918.9 kg (6780 kg m²), half car body 22194 kg (roll 1.40e5 kg m², half of 44388 kg and
    2.80e5 kg m² — a proxy, not a published set). Geometry: half wheelbase 1.074 m, frame CoG
    0.0762 m above the axles, car CoG 1.5584 m above the frame CoG, secondary lateral springs and
    dampers 0.6584 m above the frame CoG (``secondary_height_m``, DYTSI's s2). Springs are per element: primary
    lateral 2 × 1.823e6 N/m per wheelset, primary longitudinal and vertical 2 × 3.646e6 N/m at
    ±0.62 m, secondary lateral 2 × 1.823e5 N/m, vertical 2 × 3.333e5 N/m at ±0.68 m, longitudinal
    (yaw) 2 × 9.0335e5 N/m at ±1.5 m (4.07e6 N m/rad); dampers: secondary vertical 2 × 2.0e4,
    lateral 2 × 2.92e4, yaw 2 × 1.66669e5 N s/m at ±1.5 m; no primary damping. Contact: μ = 0.15,
    G = 8.1e10 Pa, ν = 0.28; Shen–Hedrick–Elkins creep. Events of the compiled run: Nadal
    quotient above ``nadal_limit`` (default None: Nadal's limit at the table's steepest flange
    angle, :meth:`HalfCarContact.nadal_limit`) sustained over ``nadal_window_m`` (EN 14363's
    2 m), a wheel without load over
    ``wheel_lift_window_m`` (short unloadings at flange impacts are not a lift).
    """

    car_mass_kg: float = 22194.0
    car_roll_inertia_kg_m2: float = 1.40e5
    nadal_window_m: float = 2.0
    nadal_limit: float | None = None
    wheel_lift_window_m: float = 0.1

    _ZERO_ALLOWED: ClassVar[frozenset[str]] = BogieParams._ZERO_ALLOWED | {
        'nadal_window_m',
        'wheel_lift_window_m',
    }

    @property
    def static_wheel_load_n(self) -> float:
        """Static vertical load of one wheel, g (m_car + m_frame + 2 m_wheelset)/4 [N]."""
        mass = self.car_mass_kg + self.frame_mass_kg + 2.0 * self.wheelset_mass_kg
        return 0.25 * mass * self.gravity_m_s2


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class HalfCarContact:
    """Contact tables of the left and right wheel on one uniform grid of relative displacement.

    ``left`` and ``right`` have shape (n, 14) with the :data:`CONTACT_COLUMNS`; row k is at
    u = ``u0_m`` + k ``step_m``, u being the wheelset's displacement relative to that wheel's
    rail (left: y - y_left, right: y - y_right). The left flange climbs beyond
    ``climb_left_m`` (> 0), the right below ``climb_right_m`` (< 0); ``flange_angle_rad`` is the
    steepest contact angle, used for the Nadal limit.
    """

    u0_m: float
    step_m: float
    left: Array
    right: Array
    nominal_radius_m: float
    climb_left_m: float
    climb_right_m: float
    flange_angle_rad: float
    name: str = 'contact'
    _u_max_m: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for side in ('left', 'right'):
            table = np.array(getattr(self, side), dtype=np.float64)
            if table.ndim != 2 or table.shape[1] != len(CONTACT_COLUMNS) or table.shape[0] < 3:
                raise ParameterError(f'{side} must have shape (n >= 3, 14), got {table.shape}')
            if not np.all(np.isfinite(table)):
                raise ParameterError(f'{side} must be finite everywhere')
            for col in (_R, _N0, _Q0, _A0, _B0, _C11, _C22, _C23):
                if np.any(table[:, col] <= 0.0):
                    raise ParameterError(f'{side} column {CONTACT_COLUMNS[col]} must be > 0')
            table.flags.writeable = False
            object.__setattr__(self, side, table)
        if self.left.shape != self.right.shape:
            raise ParameterError('left and right tables must have the same shape')
        positive('step_m', self.step_m)
        positive('nominal_radius_m', self.nominal_radius_m)
        object.__setattr__(self, '_u_max_m', self.u0_m + self.step_m * (self.left.shape[0] - 1))
        if not self.u0_m < self.climb_right_m < 0.0 < self.climb_left_m <= self._u_max_m:
            raise ParameterError(
                f'climb limits must lie inside the table with climb_right_m < 0 < climb_left_m, '
                f'got {self.climb_right_m!r}, {self.climb_left_m!r}'
            )

    @property
    def u_range_m(self) -> tuple[float, float]:
        """Relative displacements covered by the table [m]."""
        return self.u0_m, self._u_max_m

    def nadal_limit(self, friction_coefficient: float) -> float:
        """Nadal's Y/Q limit at the table's steepest flange angle (:func:`sim_core.run.nadal_limit`)."""
        return nadal_limit(self.flange_angle_rad, friction_coefficient)

    def row(self, side: str, u_m: float) -> Array:
        """Linearly interpolated row of ``side`` at ``u_m`` (clamped to the table)."""
        table = self.left if side == 'left' else self.right
        x = (u_m - self.u0_m) / self.step_m
        k = min(max(math.floor(x), 0), table.shape[0] - 2)
        t = min(max(x - k, 0.0), 1.0)
        return np.asarray(table[k] + t * (table[k + 1] - table[k]), dtype=np.float64)


def contact_from_rsgeo(table: RsgeoTable) -> HalfCarContact:
    """Half-car contact from a DTU RSGEO table (left wheel at y, the right at -y, as DYTSI does).

    The table gives the loaded configuration at each y, so z and φ are measured from it: the
    rigid-contact height is 0 and the penetration offset is the static penetration q0(y). The
    flange climbs beyond the row of steepest contact angle.
    """
    y = table.symmetric_y_m()
    steps = np.diff(y)
    step = float(np.mean(steps))
    if np.max(np.abs(steps - step)) > 1e-3 * step:
        raise ParameterError(f'{table.name}: the half car needs a uniform y grid')

    def columns(u: Array) -> Array:
        def get(name: str) -> Array:
            return np.asarray(np.interp(u, table.y_m, getattr(table, name)), dtype=np.float64)

        return np.column_stack(
            [
                get('rolling_radius_m'),
                get('contact_angle_rad'),
                get('wheel_contact_y_m'),
                np.zeros_like(u),
                get('penetration_m'),
                get('normal_force_n'),
                get('penetration_m'),
                get('a_m'),
                get('b_m'),
                get('c11'),
                get('c22'),
                get('c23'),
                np.cos(get('contact_angle_rad')),
                np.sin(get('contact_angle_rad')),
            ]
        )

    left, right = columns(y), columns(-y)
    k = int(np.argmax(table.contact_angle_rad))
    climb = float(abs(table.y_m[k]))
    radius = float(np.interp(0.0, table.y_m, table.rolling_radius_m))
    return HalfCarContact(
        u0_m=float(y[0]),
        step_m=step,
        left=left,
        right=right,
        nominal_radius_m=radius,
        climb_left_m=min(climb, float(y[-1])),
        climb_right_m=max(-climb, float(y[0])),
        flange_angle_rad=float(table.contact_angle_rad[k]),
        name=table.name,
    )


def contact_from_geometry(
    geometry: ContactGeometry, params: HalfCarParams | None = None
) -> HalfCarContact:
    """Half-car contact from a rigid :class:`~sim_core.contact.geometry.ContactGeometry`.

    The rigid-contact heights h_L = z_c + φ_c a_L, h_R = z_c - φ_c a_R come from the table's roll
    and heave; Hertz (:func:`~sim_core.contact.hertz.hertz_contact`) gives the semi-axes and the
    penetration at the static wheel load from the profile curvatures (the lateral curvature sum
    is floored at 0.5 1/m where the profiles are nearly conformal) and Kalker's table the
    coefficients; the penetration offset is 0 (z is the axle height over the rigid contact).
    """
    params = params if params is not None else HalfCarParams()
    low, high = geometry.valid_range_m
    y = np.asarray(geometry.y_m, dtype=np.float64)
    load = params.static_wheel_load_n
    modulus = contact_modulus(2.0 * (1.0 + params.poisson_ratio) * params.shear_modulus_pa)

    def columns(side: str, sign: float) -> Array:
        radius = getattr(geometry, f'r_{side}_m')
        angle = getattr(geometry, f'contact_angle_{side}_rad')
        arm = geometry.tape_half_distance_m + getattr(geometry, f'wheel_contact_{side}_m')
        height = geometry.heave_m + sign * geometry.roll_rad * arm
        a_sum, b_sum = curvature_sums(
            rolling_radius_m=radius,
            contact_angle_rad=angle,
            wheel_curvature_per_m=getattr(geometry, f'wheel_curvature_{side}_per_m'),
            rail_curvature_per_m=getattr(geometry, f'rail_curvature_{side}_per_m'),
        )
        hertz = hertz_contact(
            normal_force_n=np.full_like(y, load),
            curvature_a_per_m=a_sum,
            curvature_b_per_m=np.maximum(b_sum, 0.5),
            contact_modulus_pa=modulus,
        )
        ratio = np.clip(hertz.a_m / hertz.b_m, 0.1, 10.0)
        coefficients = np.array(
            [kalker_coefficients(float(v), params.poisson_ratio) for v in ratio]
        )
        return np.column_stack(
            [
                radius,
                angle,
                arm,
                height,
                np.zeros_like(y),
                np.full_like(y, load),
                hertz.penetration_m,
                hertz.a_m,
                hertz.b_m,
                coefficients,
                np.cos(angle),
                np.sin(angle),
            ]
        )

    left = columns('left', 1.0)
    right = columns('right', -1.0)
    inside = (y >= low) & (y <= high)
    angles = np.concatenate([geometry.contact_angle_left_rad[inside]])
    step = float(y[1] - y[0])
    return HalfCarContact(
        u0_m=float(y[0]),
        step_m=step,
        left=left,
        right=right,
        # V/r0 with r0 the centred rolling radius, so that the centred wheelset rolls without slip
        nominal_radius_m=0.5
        * float(np.interp(0.0, y, left[:, _R]) + np.interp(0.0, y, right[:, _R])),
        climb_left_m=min(high, float(y[-1]) - step),
        climb_right_m=max(low, float(y[0]) + step),
        flange_angle_rad=float(np.max(angles)),
        name='contact geometry',
    )


def suspension_matrices(params: HalfCarParams) -> tuple[Array, Array, Array, Array]:
    """Mass (14,), stiffness K (14, 14), damping C (14, 14) and the static load Q0 (14,).

    Each element adds k JᵀJ to K (c JᵀJ to C), J being the row that maps q onto the element's
    deflection (small rotations: a body point at (x, y, z) from the CoG moves laterally by
    ψ x - φ z and vertically by φ y). Q0 holds gravity and the suspension preloads: frame and car
    balance at q = 0 and each wheelset carries (m_car + m_frame)/2 g + m_wheelset g.
    """
    p = params
    K = np.zeros((N_DOF, N_DOF))
    C = np.zeros((N_DOF, N_DOF))

    def add(k: float, c: float, *terms: tuple[int, float]) -> None:
        J = np.zeros(N_DOF)
        for index, value in terms:
            J[index] += value
        K[:] += k * np.outer(J, J)
        C[:] += c * np.outer(J, J)

    yf, zf, phif, psif, yc, phic = 8, 9, 10, 11, 12, 13
    hf, d = p.frame_cog_height_m, p.primary_semi_spacing_m
    for i, x in ((0, p.half_wheelbase_m), (1, -p.half_wheelbase_m)):
        y, z, phi, psi = 4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3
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
                p.primary_longitudinal_stiffness_n_per_m, 0.0, (psi, -sigma * d), (psif, sigma * d)
            )
            add(
                p.primary_vertical_stiffness_n_per_m,
                p.primary_vertical_damping_n_s_per_m,
                (z, 1.0),
                (zf, -1.0),
                (phi, sigma * d),
                (phif, -sigma * d),
            )
    hs, hc, e, w = (
        p.secondary_height_m,
        p.car_cog_height_m,
        p.secondary_semi_spacing_m,
        p.secondary_yaw_semi_spacing_m,
    )
    for sigma in (1.0, -1.0):
        add(
            p.secondary_lateral_stiffness_n_per_m,
            p.secondary_lateral_damping_n_s_per_m,
            (yc, 1.0),
            (phic, hc - hs),
            (yf, -1.0),
            (phif, hs),
        )
        add(
            p.secondary_vertical_stiffness_n_per_m,
            p.secondary_vertical_damping_n_s_per_m,
            (phic, sigma * e),
            (zf, -1.0),
            (phif, -sigma * e),
        )
        add(
            p.secondary_longitudinal_stiffness_n_per_m,
            p.secondary_yaw_damping_n_s_per_m,
            (psif, sigma * w),
        )
    mass = np.array(
        [
            *(
                [
                    p.wheelset_mass_kg,
                    p.wheelset_mass_kg,
                    p.wheelset_roll_inertia_kg_m2,
                    p.wheelset_yaw_inertia_kg_m2,
                ]
                * 2
            ),
            p.frame_mass_kg,
            p.frame_mass_kg,
            p.frame_roll_inertia_kg_m2,
            p.frame_yaw_inertia_kg_m2,
            p.car_mass_kg,
            p.car_roll_inertia_kg_m2,
        ]
    )
    Q0 = np.zeros(N_DOF)
    Q0[[1, 5]] = -(0.5 * (p.car_mass_kg + p.frame_mass_kg) + p.wheelset_mass_kg) * p.gravity_m_s2
    return mass, K, C, Q0


class RailTrack(Protocol):
    """Any track model with rail geometry at given distances (sinusoidal, random, measured...)."""

    def sample(self, s_m: NDArray[np.float64]) -> RailGeometry: ...


def rail_positions_m(track: RailTrack, s_m: float) -> tuple[float, float]:
    """Lateral deviations (y_left, y_right) of the two rails at distance ``s_m`` [m]."""
    geometry = track.sample(np.array([s_m], dtype=np.float64))
    return float(geometry.left_m[0]), float(geometry.right_m[0])


def wheel_forces(
    p: HalfCarParams,
    contact: HalfCarContact,
    side: str,
    u_m: float,
    z: float,
    phi: float,
    psi: float,
    rates: tuple[float, float, float, float],
    omega: float,
    speed: float,
) -> tuple[float, float, float, float, float, float, float]:
    """Forces on one wheel: (Fx, Fy_total, Fz_total, roll, yaw and spin moments, normal force).

    ``rates`` = (ẏ, ż, φ̇, ψ̇). Forces are in the track frame and include the normal force;
    moments are about the wheelset centre. See the module docstring for the equations.
    """
    row = contact.row(side, u_m)
    ydot, zdot, phidot, psidot = rates
    s = 1.0 if side == 'left' else -1.0
    r, arm = row[_R], row[_ARM]
    cosd, sind = row[_COSD], row[_SIND]
    approach = row[_OFFSET] - (z - row[_HEIGHT] + s * phi * arm) * cosd
    if approach <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    n = row[_N0] * (approach / row[_Q0]) ** 1.5
    scale = (n / row[_N0]) ** (1.0 / 3.0)
    a, b = row[_A0] * scale, row[_B0] * scale
    xi_x = (speed + psi * ydot + r * (psi * phidot - omega) - s * arm * psidot) / speed
    xi_y = (
        (ydot - speed * psi + phi * zdot + r * phidot) * cosd
        + s * (zdot + s * arm * phidot - phi * ydot) * sind
    ) / speed
    spin = (-s * (omega - psi * phidot) * sind + psidot * cosd) / speed
    gab = p.shear_modulus_pa * a * b
    fx_lin = -gab * row[_C11] * xi_x
    fy_lin = -gab * (row[_C22] * xi_y + math.sqrt(a * b) * row[_C23] * spin)
    fx, fy = saturate(
        CREEP_LAWS[p.creep_law], fx_lin, fy_lin, xi_x, xi_y, spin, row[_C11], row[_C22],
        row[_C23], a, b, p.friction_coefficient * n, p.shear_modulus_pa,
    )  # fmt: skip
    cos_ang = cosd * math.cos(phi) - s * sind * math.sin(phi)  # cos(δ ± φ)
    sin_ang = sind * math.cos(phi) + s * cosd * math.sin(phi)  # sin(δ ± φ)
    force_x = fx - fy * psi * cosd
    force_y = fx * psi + fy * cos_ang - s * n * sin_ang
    force_z = s * fy * sin_ang + n * cos_ang
    roll = s * arm * force_z + r * force_y
    yaw = -s * arm * (force_x + force_y * psi)
    spin_moment = -r * (force_x + force_y * psi)
    return force_x, force_y, force_z, roll, yaw, spin_moment, n


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class HalfCarModel:
    """The half car assembled: parameters, contact and the suspension matrices.

    Build with :meth:`build`; the arrays are read-only. ``mass`` (14,), ``stiffness`` and
    ``damping`` (14, 14), ``static_load`` (14,) as returned by :func:`suspension_matrices`.
    """

    params: HalfCarParams
    contact: HalfCarContact
    mass: Array
    stiffness: Array
    damping: Array
    static_load: Array

    @classmethod
    def build(cls, params: HalfCarParams, contact: HalfCarContact) -> 'HalfCarModel':
        """Assemble the model of ``params`` on ``contact``."""
        arrays = suspension_matrices(params)
        for array in arrays:
            array.flags.writeable = False
        mass, K, C, Q0 = arrays
        return cls(
            params=params, contact=contact, mass=mass, stiffness=K, damping=C, static_load=Q0
        )

    @property
    def nadal_limit(self) -> float:
        """The Y/Q the compiled run stops at: ``params.nadal_limit``, or Nadal's at the table's
        steepest flange angle."""
        if self.params.nadal_limit is not None:
            return self.params.nadal_limit
        return self.contact.nadal_limit(self.params.friction_coefficient)

    @property
    def wheelset_offsets_m(self) -> tuple[float, float]:
        """Distance of each wheelset behind the leading one (0 and the wheelbase) [m]."""
        return 0.0, 2.0 * self.params.half_wheelbase_m

    def contact_state(self, x: Array, s_m: float, track: RailTrack) -> list[tuple[float, float]]:
        """Relative displacements (u_L, u_R) of each wheelset at leading-wheelset distance s."""
        out = []
        for i, offset in enumerate(self.wheelset_offsets_m):
            left, right = rail_positions_m(track, s_m - offset)
            out.append((x[4 * i] - left, x[4 * i] - right))
        return out


def reference_rhs(
    model: HalfCarModel,
    x: Array,
    s_m: float,
    speed_m_s: float,
    accel_m_s2: float,
    track: RailTrack,
    wheel_out: Array | None = None,
) -> Array:
    """dx/dt of the half car (numpy reference implementation), shape (30,).

    ``s_m`` is the distance of the leading wheelset, ``speed_m_s`` the speed at that instant and
    ``accel_m_s2`` its rate (a speed ramp changes V/r0, so β̇ gains -V̇/r0). ``wheel_out``, if
    given with shape (2, 2, 3), receives (Y, Q, N) of each wheel [N]: the lateral force of the
    rail on the wheel toward the track centre (Y > 0 presses the flange on the rail), the vertical
    force and the normal force.
    """
    p, c = model.params, model.contact
    q, qd, beta = x[:N_DOF], x[N_DOF : 2 * N_DOF], x[2 * N_DOF :]
    Q = model.static_load - model.stiffness @ q - model.damping @ qd
    dbeta = np.zeros(2)
    for i, (u_left, u_right) in enumerate(model.contact_state(x, s_m, track)):
        _, z, phi, psi = q[4 * i : 4 * i + 4]
        rates = (qd[4 * i], qd[4 * i + 1], qd[4 * i + 2], qd[4 * i + 3])
        omega = speed_m_s / c.nominal_radius_m + beta[i]
        total = np.zeros(6)
        for j, (side, u) in enumerate((('left', u_left), ('right', u_right))):
            fx, fy, fz, roll, yaw, spin, n = wheel_forces(
                p, c, side, u, z, phi, psi, rates, omega, speed_m_s
            )
            total += (fx, fy, fz, roll, yaw, spin)
            if wheel_out is not None:
                wheel_out[i, j] = ((-fy if side == 'left' else fy), fz, n)
        gyro = p.wheelset_spin_inertia_kg_m2 * omega
        Q[4 * i] += total[1]
        Q[4 * i + 1] += total[2]
        Q[4 * i + 2] += total[3] + gyro * rates[3]
        Q[4 * i + 3] += total[4] - gyro * rates[2]
        dbeta[i] = total[5] / p.wheelset_spin_inertia_kg_m2 - accel_m_s2 / c.nominal_radius_m
    return np.concatenate([qd, Q / model.mass, dbeta])


# --- static equilibrium and the solve_ivp reference run -------------------------------------

#: Reasons a run ends (the compiled kernel returns the index).
STOP_REASONS = ('completed', 'flange_climb', 'wheel_lift', 'derailment', 'non_finite', 'step_size')


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class HalfCarRun:
    """States of a run resampled at a fixed distance spacing, and why and where it stopped.

    ``s_m`` (n,) distance of the leading wheelset, ``t_s`` (n,) time, ``states`` (n, 30) in
    :data:`STATE_NAMES` order (``track`` frame, absolute), ``speed_m_s`` (n,). ``stop_reason`` is
    one of :data:`STOP_REASONS`; ``stop_s_m``, ``stop_t_s`` where it stopped; ``steps`` accepted
    integrator steps and ``evaluations`` right-hand-side calls. ``loads`` (n, 2, 2, 3), when the
    integrator provides them, are the (Y, Q, N) of :func:`wheel_loads` at each row (the compiled
    run gives those of the step ending just after the row); None otherwise.
    """

    s_m: Array
    t_s: Array
    states: Array
    speed_m_s: Array
    stop_reason: str
    stop_s_m: float
    stop_t_s: float
    message: str
    steps: int
    evaluations: int
    loads: Array | None = None

    @property
    def completed(self) -> bool:
        """True if the run reached its distance without an event."""
        return self.stop_reason == 'completed'


def static_equilibrium(
    model: HalfCarModel, speed_m_s: float = 30.0, track: SinusoidalTrack | None = None
) -> Array:
    """State (30,) at rest relative to the track: q̈ = 0 and β̇ = 0 with q̇ = 0 on a straight track.

    Solved by Newton's method (scipy ``root``) from the rigid-contact heights lowered by the
    static penetration; raises SimulationError if it does not converge.
    """
    from scipy.optimize import root

    from sim_core.errors import SimulationError

    speed = positive('speed_m_s', speed_m_s)
    straight = track if track is not None else SinusoidalTrack(alignment_amplitude_m=0.0)
    c = model.contact
    row = c.row('left', 0.0)
    z0 = row[_HEIGHT] - (row[_Q0] - row[_OFFSET]) / math.cos(row[_DELTA])
    guess = np.zeros(N_DOF + 2)
    guess[[1, 5, 9]] = z0

    scale = 1e-4  # unknowns in units of 0.1 mm (rad/s for β: 1e-4 rad/s)
    weights = np.concatenate([model.mass, np.full(2, model.params.wheelset_spin_inertia_kg_m2)])

    def residual(v: Array) -> Array:
        x = np.concatenate([v[:N_DOF] * scale, np.zeros(N_DOF), v[N_DOF:] * scale])
        f = reference_rhs(model, x, 0.0, speed, 0.0, straight)
        out = np.concatenate([f[N_DOF : 2 * N_DOF], f[2 * N_DOF :]]) * weights * 1e-3
        return np.asarray(out, dtype=np.float64)

    solution = root(residual, guess / scale, method='hybr', options={'xtol': 1e-12})
    if np.max(np.abs(residual(solution.x))) > 1e-6:  # accelerations below 1e-9 g
        raise SimulationError(f'static equilibrium not found: {solution.message}')
    v = solution.x * scale
    return np.concatenate([v[:N_DOF], np.zeros(N_DOF), v[N_DOF:]])


def state_atol(position: float = 1e-9, rate: float = 1e-6) -> Array:
    """Absolute tolerances (30,): ``position`` for q [m, rad], ``rate`` for q̇ and β [m/s, rad/s].

    Velocities need no 1e-9 m/s: with that, the integrator resolves the tiny (≈ 1e-7 m) undamped
    266 Hz Hertz vibration of the wheelsets to full accuracy and its steps halve; with 1e-6 m/s
    the steps stay at the stability limit (≈ 1 ms) and positions still agree to ≈ 1e-7 m.
    """
    return np.concatenate(
        [
            np.full(N_DOF, positive('position', position)),
            np.full(N_DOF + 2, positive('rate', rate)),
        ]
    )


def speed_at(t_s: float, speed_m_s: float, accel_m_s2: float) -> tuple[float, float]:
    """(distance, speed) at time t of a run starting at s = 0 with the given speed and ramp."""
    return speed_m_s * t_s + 0.5 * accel_m_s2 * t_s * t_s, speed_m_s + accel_m_s2 * t_s


def validate_run(
    model: HalfCarModel,
    x0: Array,
    speed_m_s: float,
    distance_m: float,
    spacing_m: float,
    accel_m_s2: float,
) -> tuple[Array, float]:
    """Check the run arguments at the door; returns (x0 as float array, duration [s])."""
    from sim_core.errors import SimulationError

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
    if accel_m_s2 >= 0.0:
        duration = (
            distance_m / speed_m_s
            if accel_m_s2 == 0.0
            else (-speed_m_s + math.sqrt(speed_m_s**2 + 2 * accel_m_s2 * distance_m)) / accel_m_s2
        )
    else:
        disc = speed_m_s**2 + 2.0 * accel_m_s2 * distance_m
        end_speed = math.sqrt(max(disc, 0.0))
        if end_speed < 1.0:
            raise ParameterError(
                f'accel_m_s2 = {accel_m_s2!r} stops the vehicle before distance_m = {distance_m!r}'
            )
        duration = (end_speed - speed_m_s) / accel_m_s2
    return x, duration


def simulate_reference(
    model: HalfCarModel,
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
    """Reference run: :func:`reference_rhs` with scipy's RK45, output every ``spacing_m``.

    ``atol`` is a float or one value per state (default :func:`state_atol`). Terminal events:
    flange climb (a wheel beyond its table's climb limit) and wheel lift
    (zero normal approach, at once: no ``wheel_lift_window_m``). The Nadal quotient is checked by
    the compiled integrator only.
    """
    from scipy.integrate import solve_ivp

    x, duration = validate_run(model, x0, speed_m_s, distance_m, spacing_m, accel_m_s2)
    c = model.contact

    def rhs(t: float, state: Array) -> Array:
        s, v = speed_at(t, speed_m_s, accel_m_s2)
        return reference_rhs(model, state, s, v, accel_m_s2, track)

    def climb(t: float, state: Array) -> float:
        s, _ = speed_at(t, speed_m_s, accel_m_s2)
        pairs = model.contact_state(state, s, track)
        return min(min(c.climb_left_m - ul, ur - c.climb_right_m) for ul, ur in pairs)

    def lift(t: float, state: Array) -> float:
        s, _ = speed_at(t, speed_m_s, accel_m_s2)
        margins = []
        for i, (ul, ur) in enumerate(model.contact_state(state, s, track)):
            z, phi = state[4 * i + 1], state[4 * i + 2]
            for side, u, sign in (('left', ul, 1.0), ('right', ur, -1.0)):
                row = c.row(side, u)
                margins.append(
                    float(row[_OFFSET])
                    - float(z - row[_HEIGHT] + sign * phi * row[_ARM]) * float(row[_COSD])
                )
        return min(margins)

    for event in (climb, lift):
        event.terminal = True  # type: ignore[attr-defined]
    n_out = math.floor(distance_m / spacing_m + 1e-9) + 1
    s_out = np.arange(n_out) * spacing_m
    if accel_m_s2 == 0.0:
        t_out = s_out / speed_m_s
    else:
        t_out = (-speed_m_s + np.sqrt(speed_m_s**2 + 2 * accel_m_s2 * s_out)) / accel_m_s2
    t_out = np.minimum(t_out, duration)
    solution = solve_ivp(
        rhs,
        (0.0, duration),
        x,
        method='RK45',
        t_eval=t_out,
        rtol=rtol,
        atol=state_atol() if atol is None else atol,
        max_step=max_step_s,
        events=(climb, lift),
    )
    reason, message = 'completed', 'reached the end of the run'
    stop_t = float(solution.t[-1]) if solution.t.size else 0.0
    if solution.status == 1:
        for name, times in zip(('flange_climb', 'wheel_lift'), solution.t_events, strict=True):
            if times.size:
                reason, stop_t = name, float(times[0])
                message = f'{name.replace("_", " ")} detected'
                break
    elif solution.status < 0:
        reason, message = 'step_size', str(solution.message)
    states = np.asarray(solution.y.T, dtype=np.float64)
    good = np.all(np.isfinite(states), axis=1)
    states, t_s = states[good], np.asarray(solution.t[good], dtype=np.float64)
    s_m = np.array([speed_at(t, speed_m_s, accel_m_s2)[0] for t in t_s])
    speed = speed_m_s + accel_m_s2 * t_s
    stop_s = speed_at(stop_t, speed_m_s, accel_m_s2)[0]
    return HalfCarRun(
        s_m=s_m,
        t_s=t_s,
        states=states,
        speed_m_s=speed,
        stop_reason=reason,
        stop_s_m=stop_s,
        stop_t_s=stop_t,
        message=message,
        steps=int(solution.t.size),
        evaluations=int(solution.nfev),
    )


def wheel_loads(model: HalfCarModel, track: RailTrack, run: HalfCarRun) -> Array:
    """(Y, Q, N) of every wheel at every row of ``run`` [N], shape (n, 2, 2, 3).

    Axis 1 is the wheelset (leading first), axis 2 the wheel (left, right); Y is the lateral
    force of the rail toward the track centre (flange pressing), Q the vertical force, N the
    normal force (see :func:`reference_rhs`). Y/Q is the derailment quotient of Nadal.
    """
    out = np.zeros((run.s_m.size, 2, 2, 3))
    accel = 0.0
    if run.t_s.size > 1 and run.t_s[-1] > run.t_s[0]:
        accel = float((run.speed_m_s[-1] - run.speed_m_s[0]) / (run.t_s[-1] - run.t_s[0]))
    for k in range(run.s_m.size):
        reference_rhs(
            model, run.states[k], float(run.s_m[k]), float(run.speed_m_s[k]), accel, track, out[k]
        )
    return out
