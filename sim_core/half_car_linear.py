"""The half car linearised about its static equilibrium, with the track as input.

State equation (:func:`~sim_core.half_car.reference_rhs`): ẋ = f(x, r1, r2) with x the 30 states
and r_i = (y_left, y_right) the lateral positions of the rails under wheelset i at x = +a (i = 1)
and x = -a (i = 2). The rails enter only through each wheel's displacement relative to its rail,
u_L = y_i - y_left, u_R = y_i - y_right, in the table lookup (rolling radius, contact angle,
arm, Hertz and Kalker columns); the creepages use absolute slip velocities (the rail is at rest),
so neither a rail slope nor a rail velocity enters. Linearised at the equilibrium x_eq on straight
track at speed V (central differences, step 1e-7 as :func:`~sim_core.stability.linearise`):

    δẋ = A δx + B1 r1(s) + B2 r2(s),   A = ∂f/∂x (30 × 30),   B_i = ∂f/∂r_i (30 × 2).

The trailing wheelset meets the track 2a later, r2(s) = r1(s - 2a). A rail input of wavenumber Ω
[rad/m] in the distance domain, r(s) = R e^{iΩs}, is a harmonic of ω = VΩ in time, so the
steady-state response per unit input is

    X(Ω) = (iVΩ I - A)⁻¹ B(Ω),   B(Ω) = (B1 + B2 e^{-iΩ 2a}) P,

with P = [1, 1]ᵀ for the alignment (both rails shift) and [1/2, -1/2]ᵀ for the gauge
(y_left = a + g/2, y_right = a - g/2, sim_core/track/sinusoidal.py). The transfer functions of the leading
wheelset are H_y = X_{y1}, H_ψ = X_{ψ1}. For a left–right symmetric vehicle the gauge moves
the wheelset only vertically and in spin to first order: its H_y, H_ψ vanish (to rounding).

The equivalent conicity of the contact table (:func:`equivalent_conicity_curve`) is the EN 15302
tan γe(ŷ) of Δr(y) = r_L(y) - r_R(y), the table's rolling-radius difference at a centred track;
:func:`equivalent_linear_wheelset` reduces the half car to the single linear wheelset of
:mod:`sim_core.linear_wheelset` at one amplitude.

References: True & Christiansen (seed 002); Meijaard (2016, seed 000); EN 15302; REFERENCE.md §4–§6.
"""

import hashlib
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim_core.contact.conicity import equivalent_conicity
from sim_core.errors import ParameterError
from sim_core.half_car import (
    CONTACT_COLUMNS,
    N_STATE,
    STATE_NAMES,
    HalfCarContact,
    HalfCarModel,
    reference_rhs,
)
from sim_core.linear_wheelset import LinearWheelset
from sim_core.stability import linearise
from sim_core.track.sinusoidal import RailGeometry
from sim_core.validate import positive

__all__ = [
    'TRACK_COMPONENTS',
    'HalfCarLinearisation',
    'HalfCarResponse',
    'contact_semi_distance_m',
    'equivalent_conicity_curve',
    'equivalent_linear_wheelset',
    'linearise_track_input',
]

Array = NDArray[np.float64]

#: Track inputs of the transfer functions and their weights on (y_left, y_right).
TRACK_COMPONENTS = {'alignment': (1.0, 1.0), 'gauge': (0.5, -0.5)}
_Y1, _PSI1 = STATE_NAMES.index('wheelset_1/lateral'), STATE_NAMES.index('wheelset_1/yaw')
_R, _ARM, _A0, _B0, _C11, _C22, _N0 = (
    CONTACT_COLUMNS.index(name) for name in ('r', 'arm', 'a0', 'b0', 'c11', 'c22', 'n0')
)
_STEP = 1e-7
_CACHE: dict[tuple[object, ...], 'HalfCarLinearisation'] = {}
_CACHE_SIZE = 32


class _RailOffsets:
    """Straight track whose rails under each wheelset are moved by given offsets."""

    def __init__(self, offsets: Array, wheelbase_m: float) -> None:
        self.offsets, self.wheelbase_m = offsets, wheelbase_m

    def sample(self, s_m: Array) -> RailGeometry:
        # reference_rhs is called at s = 0: the leading wheelset at 0, the trailing at -2a
        i = 0 if float(s_m[0]) > -0.5 * self.wheelbase_m else 1
        left, right = self.offsets[2 * i], self.offsets[2 * i + 1]
        return RailGeometry(
            alignment_m=np.array([0.5 * (left + right)]),
            gauge_m=np.array([left - right]),
            level_m=np.zeros(1),
        )


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class HalfCarLinearisation:
    """The half car linearised at speed V: A (30, 30), rail input B (30, 4), equilibrium (30,).

    Columns of ``rail_input`` are ∂f/∂(y_left, y_right) under wheelset 1, then wheelset 2;
    ``wheelbase_m`` = 2a. See the module docstring.
    """

    speed_m_s: float
    state_matrix: Array
    rail_input: Array
    equilibrium: Array
    wheelbase_m: float

    def input_matrix(
        self, omega_rad_m: ArrayLike, component: str = 'alignment'
    ) -> NDArray[np.complex128]:
        """B(Ω) (n, 30) of a unit ``component`` ('alignment' or 'gauge') of wavenumber Ω."""
        if component not in TRACK_COMPONENTS:
            raise ParameterError(
                f'component must be one of {sorted(TRACK_COMPONENTS)}, got {component!r}'
            )
        weights = np.array(TRACK_COMPONENTS[component])
        omega = np.asarray(omega_rad_m, dtype=np.float64).reshape(-1)
        b1 = self.rail_input[:, :2] @ weights
        b2 = self.rail_input[:, 2:] @ weights
        delay = np.exp(-1j * omega * self.wheelbase_m)
        return np.asarray(b1[None, :] + delay[:, None] * b2[None, :], dtype=np.complex128)

    def state_response(
        self, omega_rad_m: ArrayLike, component: str = 'alignment'
    ) -> NDArray[np.complex128]:
        """X(Ω) = (iVΩ I - A)⁻¹ B(Ω), shape (n, 30), per unit input amplitude."""
        omega = np.asarray(omega_rad_m, dtype=np.float64).reshape(-1)
        B = self.input_matrix(omega, component)
        out = np.empty((omega.size, N_STATE), dtype=np.complex128)
        for first in range(0, omega.size, _SOLVE_BLOCK):  # a block of (30, 30) systems at a time
            block = slice(first, first + _SOLVE_BLOCK)
            M = (
                1j * self.speed_m_s * omega[block, None, None] * np.eye(N_STATE)
                - self.state_matrix
            )
            out[block] = np.linalg.solve(M, B[block, :, None])[..., 0]
        return out

    def transfer_functions(
        self, omega_rad_m: ArrayLike, component: str = 'alignment'
    ) -> NDArray[np.complex128]:
        """[H_y, H_ψ] (n, 2) of the leading wheelset; H_ψ in rad/m."""
        X = self.state_response(omega_rad_m, component)
        return np.asarray(X[:, [_Y1, _PSI1]], dtype=np.complex128)


#: Frequencies solved at once by :meth:`HalfCarLinearisation.state_response` (memory bound).
_SOLVE_BLOCK = 1024


def _model_key(model: HalfCarModel, speed_m_s: float) -> tuple[object, ...]:
    c = model.contact
    digest = hashlib.sha1(c.left.tobytes() + c.right.tobytes()).hexdigest()
    return (model.params, c.u0_m, c.step_m, c.nominal_radius_m, digest, float(speed_m_s))


def linearise_track_input(model: HalfCarModel, speed_m_s: float) -> HalfCarLinearisation:
    """Linearisation of ``model`` at ``speed_m_s`` with the rail input (cached per model and V).

    The cache key holds the parameters, the contact tables' digest and the speed, so a model
    rebuilt from the same scenario reuses it.
    """
    speed = positive('speed_m_s', speed_m_s)
    key = _model_key(model, speed)
    if key in _CACHE:
        return _CACHE[key]
    A, x_eq = linearise(model, speed)
    wheelbase = 2.0 * model.params.half_wheelbase_m
    B = np.zeros((N_STATE, 4))
    for j in range(4):
        offset = np.zeros(4)
        offset[j] = _STEP
        plus = reference_rhs(model, x_eq, 0.0, speed, 0.0, _RailOffsets(offset, wheelbase))
        minus = reference_rhs(model, x_eq, 0.0, speed, 0.0, _RailOffsets(-offset, wheelbase))
        B[:, j] = (plus - minus) / (2.0 * _STEP)
    for array in (A, B, x_eq):
        array.flags.writeable = False
    result = HalfCarLinearisation(
        speed_m_s=speed, state_matrix=A, rail_input=B, equilibrium=x_eq, wheelbase_m=wheelbase
    )
    if len(_CACHE) >= _CACHE_SIZE:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = result
    return result


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class HalfCarResponse:
    """The half car as a linear vehicle model for estimators: alignment → (y, ψ) of wheelset 1."""

    model: HalfCarModel

    def alignment_response(
        self, speed_m_s: float, omega_rad_m: ArrayLike
    ) -> NDArray[np.complex128]:
        """[H_y, H_ψ] (n, 2) at wavenumbers Ω [rad/m] for the run's speed."""
        return linearise_track_input(self.model, speed_m_s).transfer_functions(omega_rad_m)


def _centre_row(contact: HalfCarContact, side: str) -> Array:
    return contact.row(side, 0.0)


def contact_semi_distance_m(contact: HalfCarContact) -> float:
    """Half the distance between the centred wheelset's contact points, (a_L + a_R)/2 [m]."""
    return 0.5 * float(_centre_row(contact, 'left')[_ARM] + _centre_row(contact, 'right')[_ARM])


def equivalent_conicity_curve(
    contact: HalfCarContact, amplitudes_m: ArrayLike | None = None
) -> tuple[Array, Array]:
    """(ŷ (k,), tan γe(ŷ) (k,)) of the table's Δr(y) = r_L(y) - r_R(y) (EN 15302).

    Default amplitudes: 0.1 mm to the largest amplitude whose turning points lie inside the flange
    clearance, in steps of 0.1 mm.
    """
    u = contact.u0_m + contact.step_m * np.arange(contact.left.shape[0])
    dr = contact.left[:, _R] - contact.right[:, _R]
    if amplitudes_m is None:
        top = 0.95 * min(contact.climb_left_m, -contact.climb_right_m)
        amplitudes = np.arange(1e-4, top, 1e-4)
    else:
        amplitudes = np.asarray(amplitudes_m, dtype=np.float64).reshape(-1)
    conicity = equivalent_conicity(
        u,
        dr,
        amplitudes,
        r0_m=contact.nominal_radius_m,
        contact_half_distance_m=contact_semi_distance_m(contact),
    )
    return amplitudes, np.asarray(conicity, dtype=np.float64)


def equivalent_linear_wheelset(model: HalfCarModel, amplitude_m: float = 1e-3) -> LinearWheelset:
    """The single linear wheelset closest to the half car's leading wheelset.

    Mass and yaw inertia of the half car's wheelset; contact semi-distance and rolling radius of
    the centred contact; conicity tan γe at ``amplitude_m``; primary lateral stiffness 2 k_y and
    yaw stiffness 2 k_x d² (the frame held straight); Hertz semi-axes, Kalker C11, C22 and
    wheel load of the table's centred row (the static load); G and μ of the parameters.
    Neglected: frame and car motion, gravitational stiffness, spin creep, gyroscopic terms.
    """
    p, c = model.params, model.contact
    left, right = _centre_row(c, 'left'), _centre_row(c, 'right')
    _, conicity = equivalent_conicity_curve(c, [positive('amplitude_m', amplitude_m)])
    mean = 0.5 * (left + right)
    return LinearWheelset(
        mass_kg=p.wheelset_mass_kg,
        yaw_inertia_kg_m2=p.wheelset_yaw_inertia_kg_m2,
        contact_semi_distance_m=contact_semi_distance_m(c),
        rolling_radius_m=c.nominal_radius_m,
        conicity=float(conicity[0]),
        lateral_stiffness_n_per_m=2.0 * p.primary_lateral_stiffness_n_per_m,
        yaw_stiffness_n_m_per_rad=2.0
        * p.primary_longitudinal_stiffness_n_per_m
        * p.primary_semi_spacing_m**2,
        shear_modulus_pa=p.shear_modulus_pa,
        contact_semi_axis_a_m=float(mean[_A0]),
        contact_semi_axis_b_m=float(mean[_B0]),
        kalker_c11=float(mean[_C11]),
        kalker_c22=float(mean[_C22]),
        wheel_load_n=float(mean[_N0]),
        friction_coefficient=p.friction_coefficient,
    )
