"""Steady-state Kalman filter and RTS smoother on a vehicle's full linearised state space.

The vehicle is any linear time-invariant model with the track alignment as input, in time
(:class:`TrackInputVehicle`): the linear wheelset (4 states), or the half car linearised about
its equilibrium (30 states, :func:`sim_core.half_car_linear.linearise_track_input`), whose
trailing wheelset meets the track a wheelbase L later::

    ẋ = A x + b₁ a(s) + b₂ a(s - L),      s = V t,

measured at the leading wheelset, ỹ = y₁ + b_y + v_y, ψ̃ = ψ₁ + b_ψ + v_ψ (sensor biases as in
:mod:`inverse.kalman_model`), and, where the scenario enables them, by the extra sensors
(sim_core/sensor.py): the bogie frame's yaw rate, a state (a row of C), and the axle box's
lateral acceleration ÿ₁ = (A x + b₁ a(s) + b₂ a(s - L))_ẏ₁, the ẏ₁ row of A with the track
input's rows (a(s - L) from the delay register), each with the white noise of its sensor. The alignment a is the German shaping filter of
:mod:`inverse.shaping` in s, w = [a, a'], dw/ds = F_t w + G_t ξ(s). With Δs the sample spacing
and Δt = Δs/V, one step of the augmented state z = [x, w, d₁ … d_M, b_ψ, b_y] is exact for the
pair (x, w) — the matrix exponential of [[A, b₁ e₁ᵀ], [0, V F_t]] Δt and its Van Loan noise
integral, since in time the shaping noise has intensity V G_t G_tᵀ — while the register d_j =
a(s - jΔs) holds the past alignment for the trailing input, taken as a first-order hold between
its values at the two ends of the step (linear interpolation between register cells for an L that
is not a whole number of spacings; exact for an alignment linear over one spacing):

    x_{k+1} = Φ x_k + Γ_w w_k + (Θ₁ - Θ₂) a(s_k - L) + Θ₂ a(s_{k+1} - L)

with Θ₁ = ∫₀^Δt e^{A(Δt-τ)} b₂ dτ and Θ₂ = ∫₀^Δt e^{A(Δt-τ)} b₂ τ/Δt dτ (both from one exponential
of [[A, b₂, 0], [0, 0, 1/Δt], [0, 0, 0]] Δt). Model error enters as white noise of intensity
q_m² on the leading rail input (forces of the real vehicle the linear model does not have) and a
small white noise on the register (the hold's error).

The model is time invariant, so the filter runs with its steady-state gain (the discrete
Riccati equation solved by doubling, :mod:`inverse.steady_state`): the first samples after a start are filtered with the converged gain
rather than the transient one, which only matters within a correlation length of the start (a
report leaves out its run-in and transient). The Rauch–Tung–Striebel smoother runs with the
steady smoother gain J = P_f Φᵀ P_p⁺ (pseudo-inverse: states the track does not excite, such as
the half car's vertical motion, have no variance); the smoothed covariance follows the RTS
recursion P_s,k = P_f + J (P_s,k+1 - P_p) Jᵀ back from the end of the record until it settles. A
step then costs two matrix–vector products, and memory is the means only. NIS_k = νᵀ S⁻¹ ν with
the steady innovation covariance S of y and ψ.

A linearised vehicle that is unstable at the speed (above its linear critical speed) has no
stationary motion to filter about and is refused.

References: Van Loan (IEEE TAC 23, 1978); Särkkä, Bayesian Filtering and Smoothing (2013), ch. 4
and 8; Anderson & Moore, Optimal Filtering (1979), §4.4 (steady-state filter) and §7.2.
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

from inverse.errors import EstimatorError, measured_pair, require_positive
from inverse.kalman import discretise
from inverse.kalman_model import SensorBiasWalks
from inverse.shaping import GERMAN_LOW_A, shaping_filter
from inverse.steady_state import DiscreteModel, smoothed_std, steady_state
from inverse.wiener import modelled_noise
from sim_core.sensor import EXTRA_SENSORS, AxleSensor

__all__ = [
    'EXTRA_NOISE_FLOORS',
    'StateSpaceKalmanParams',
    'StateSpaceResult',
    'TrackInputVehicle',
    'modelled_extra_noise',
    'state_space_smooth',
]

Array = NDArray[np.float64]
#: Smallest noise std the filter models for each extra sensor (a perfect sensor's value is not
#: trusted beyond the model): 1e-6 rad/s of frame yaw rate, 1e-4 m/s² of lateral acceleration.
EXTRA_NOISE_FLOORS = {'frame_yaw_rate': 1e-6, 'axlebox_lateral_acceleration': 1e-4}


def modelled_extra_noise(sensor: AxleSensor, names: tuple[str, ...]) -> tuple[float, ...]:
    """The noise std the estimators model for the extra sensors ``names``: the sensor's white
    noise, raised to :data:`EXTRA_NOISE_FLOORS`."""
    noise = dict(zip(EXTRA_SENSORS, sensor.extra_noise_std.tolist(), strict=True))
    return tuple(max(noise[n], EXTRA_NOISE_FLOORS[n]) for n in names)


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class TrackInputVehicle:
    """A linear vehicle ẋ = A x + b₁ a(s) + b₂ a(s - L) in time, measured at two of its states.

    ``state_matrix`` (n, n) [1/s], ``lead_input`` and ``trail_input`` (n,) per metre of alignment
    under the leading and the trailing wheelset, ``trail_delay_m`` L (0: no trailing wheelset),
    ``lateral_index`` and ``yaw_index`` the states the sensor measures (leading wheelset y, ψ),
    ``lateral_rate_index`` its ẏ and ``frame_yaw_rate_index`` the bogie frame's yaw rate (None:
    not in the model, so the extra sensor cannot be used).
    """

    state_matrix: Array
    lead_input: Array
    trail_input: Array
    trail_delay_m: float
    lateral_index: int
    yaw_index: int
    speed_m_s: float
    lateral_rate_index: int | None = None
    frame_yaw_rate_index: int | None = None

    def __post_init__(self) -> None:
        A = np.asarray(self.state_matrix, dtype=np.float64)
        n = A.shape[0]
        if A.shape != (n, n) or n < 2 or not np.all(np.isfinite(A)):
            raise EstimatorError(f'state_matrix must be a finite square (n, n), got {A.shape}')
        for name in ('lead_input', 'trail_input'):
            b = np.asarray(getattr(self, name), dtype=np.float64)
            if b.shape != (n,) or not np.all(np.isfinite(b)):
                raise EstimatorError(f'{name} must be finite with shape ({n},), got {b.shape}')
        for name in ('lateral_index', 'yaw_index', 'lateral_rate_index', 'frame_yaw_rate_index'):
            index = getattr(self, name)
            if index is not None and not 0 <= index < n:
                raise EstimatorError(f'{name} must index a state (0…{n - 1})')
        require_positive(self, 'speed_m_s')
        if not (math.isfinite(self.trail_delay_m) and self.trail_delay_m >= 0.0):
            raise EstimatorError(f'trail_delay_m must be >= 0, got {self.trail_delay_m!r}')
        growth = float(np.max(np.linalg.eigvals(A).real))
        if growth >= 0.0:
            raise EstimatorError(
                f'the linearised vehicle is unstable at {self.speed_m_s:g} m/s (growth rate '
                f'{growth:.3g} 1/s): above its linear critical speed there is no stationary '
                'motion for a linear Kalman filter'
            )


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class StateSpaceKalmanParams:
    """Vehicle, grid, sensor noise, track prior, model noise and the sensor-bias random walks."""

    vehicle: TrackInputVehicle
    spacing_m: float
    lateral_noise_std_m: float
    yaw_noise_std_rad: float
    spectrum_a: float = GERMAN_LOW_A
    #: white noise on the leading rail input [m·√s]: the model's error as a force-like input
    model_noise_m_sqrt_s: float = 1e-5
    #: white noise of the delay register per √m of travel [√m]: the first-order hold's error
    register_noise_per_sqrt_m: float = 1e-6
    yaw_bias_walk_rad_per_sqrt_m: float = 1e-7
    lateral_bias_walk_m_per_sqrt_m: float | None = None  # None: no lateral bias state
    #: the extra sensors used (names of sim_core.sensor.EXTRA_SENSORS) and their noise std
    extra_sensors: tuple[str, ...] = ()
    extra_noise_std: tuple[float, ...] = ()

    @classmethod
    def from_parts(
        cls,
        *,
        vehicle: TrackInputVehicle,
        spacing_m: float,
        sensor: AxleSensor,
        extra_sensors: tuple[str, ...] = (),
    ) -> 'StateSpaceKalmanParams':
        """Parameters from the scenario's pieces: noise floors and bias walks as the Kalman
        filter's; ``extra_sensors`` the extra sensors to use, with the sensor's noise (raised to
        :data:`EXTRA_NOISE_FLOORS`)."""
        walks = SensorBiasWalks.from_sensor(sensor, vehicle.speed_m_s)
        lateral_noise_std_m, yaw_noise_std_rad = modelled_noise(sensor)
        return cls(
            extra_sensors=extra_sensors,
            extra_noise_std=modelled_extra_noise(sensor, extra_sensors),
            vehicle=vehicle,
            spacing_m=spacing_m,
            lateral_noise_std_m=lateral_noise_std_m,
            yaw_noise_std_rad=yaw_noise_std_rad,
            yaw_bias_walk_rad_per_sqrt_m=walks.yaw_walk_rad_per_sqrt_m,
            lateral_bias_walk_m_per_sqrt_m=(
                walks.lateral_walk_m_per_sqrt_m if walks.lateral_drifts else None
            ),
        )

    def __post_init__(self) -> None:
        require_positive(
            self,
            'spacing_m',
            'lateral_noise_std_m',
            'yaw_noise_std_rad',
            'spectrum_a',
            'model_noise_m_sqrt_s',
            'register_noise_per_sqrt_m',
            'yaw_bias_walk_rad_per_sqrt_m',
        )
        walk = self.lateral_bias_walk_m_per_sqrt_m
        if walk is not None and not (math.isfinite(walk) and walk > 0):
            raise EstimatorError(f'lateral_bias_walk_m_per_sqrt_m must be > 0, got {walk!r}')
        if len(self.extra_noise_std) != len(self.extra_sensors) or not all(
            math.isfinite(v) and v > 0 for v in self.extra_noise_std
        ):
            raise EstimatorError('extra_noise_std must hold one value > 0 per extra sensor')
        for name in self.extra_sensors:
            index = {
                'frame_yaw_rate': self.vehicle.frame_yaw_rate_index,
                'axlebox_lateral_acceleration': self.vehicle.lateral_rate_index,
            }.get(name, -1)
            if index is None or index < 0:
                raise EstimatorError(f'the vehicle model cannot predict the extra sensor {name}')
        if 0.0 < self.vehicle.trail_delay_m < self.spacing_m:
            raise EstimatorError(
                f'the wheelbase ({self.vehicle.trail_delay_m} m) must be at least one spacing '
                f'({self.spacing_m} m)'
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class StateSpaceResult:
    """Smoothed alignment [m] with its std, filtered alignment and NIS, (n,) each."""

    alignment_m: Array
    alignment_std_m: Array
    filtered_alignment_m: Array
    nis: Array


def _discrete_model(params: StateSpaceKalmanParams) -> DiscreteModel:
    vehicle, ds = params.vehicle, params.spacing_m
    A = np.asarray(vehicle.state_matrix, dtype=np.float64)
    b1 = np.asarray(vehicle.lead_input, dtype=np.float64)
    b2 = np.asarray(vehicle.trail_input, dtype=np.float64)
    n, v = A.shape[0], vehicle.speed_m_s
    dt = ds / v
    F_t, G_t = shaping_filter(params.spectrum_a)
    # continuous (x, w) in time, noise inputs: shaping noise, model noise on the rail input
    core = np.zeros((n + 2, n + 2))
    core[:n, :n] = A
    core[:n, n] = b1
    core[n:, n:] = v * F_t
    G = np.zeros((n + 2, 2))
    G[n:, 0] = math.sqrt(v) * G_t
    G[:n, 1] = b1 * params.model_noise_m_sqrt_s
    Phi_core, Q_core = discretise(core, G, dt)
    lag = vehicle.trail_delay_m / ds
    cells = 0 if lag == 0.0 else math.floor(lag) + 1  # d_1 … d_M, M ≥ a(s_k - L)'s far cell
    biases = 1 + int(params.lateral_bias_walk_m_per_sqrt_m is not None)
    m = n + 2 + cells + biases
    Phi, Q = np.zeros((m, m)), np.zeros((m, m))
    Phi[: n + 2, : n + 2], Q[: n + 2, : n + 2] = Phi_core, Q_core
    a_index = n
    if cells:
        # register: d_1 ← a_k, d_j ← d_{j-1}; cell 0 is a_k itself
        register = n + 2 + np.arange(cells)
        Phi[register[0], a_index] = 1.0
        for j in range(1, cells):
            Phi[register[j], register[j - 1]] = 1.0
        Q[register, register] = params.register_noise_per_sqrt_m**2 * ds

        def cell(j: int) -> int:
            return a_index if j == 0 else int(register[j - 1])

        j0, frac = math.floor(lag), lag - math.floor(lag)
        M = np.zeros((n + 2, n + 2))
        M[:n, :n] = A * dt
        M[:n, n] = b2 * dt
        M[n, n + 1] = 1.0
        E = expm(M)
        theta1, theta2 = E[:n, n], E[:n, n + 1]
        # a(s_k - L) and a(s_{k+1} - L) = a(s_k - (L - Δs)) from the register at step k
        for weight, far in (((theta1 - theta2), j0), (theta2, j0 - 1)):
            Phi[:n, cell(far)] += (1.0 - frac) * weight
            Phi[:n, cell(far + 1)] += frac * weight
    bias = m - biases
    Phi[bias:, bias:] = np.eye(biases)
    Q[bias, bias] = params.yaw_bias_walk_rad_per_sqrt_m**2 * ds
    H = np.zeros((2 + len(params.extra_sensors), m))
    H[0, vehicle.lateral_index] = H[1, vehicle.yaw_index] = 1.0
    H[1, bias] = 1.0
    if params.lateral_bias_walk_m_per_sqrt_m is not None:
        Q[bias + 1, bias + 1] = params.lateral_bias_walk_m_per_sqrt_m**2 * ds
        H[0, bias + 1] = 1.0
    for row, name in enumerate(params.extra_sensors, start=2):
        if name == 'frame_yaw_rate':
            H[row, vehicle.frame_yaw_rate_index] = 1.0
            continue
        rate = vehicle.lateral_rate_index  # ÿ₁ = A_ẏ x + b₁,ẏ a(s) + b₂,ẏ a(s - L)
        assert rate is not None  # checked by the parameters
        H[row, :n] = A[rate]
        H[row, a_index] += b1[rate]
        if cells:
            H[row, cell(j0)] += (1.0 - frac) * b2[rate]
            H[row, cell(j0 + 1)] += frac * b2[rate]
    R = np.diag(
        [
            params.lateral_noise_std_m**2,
            params.yaw_noise_std_rad**2,
            *(std**2 for std in params.extra_noise_std),
        ]
    )
    return DiscreteModel(Phi=Phi, Q=0.5 * (Q + Q.T), H=H, R=R, alignment=a_index)


def state_space_smooth(
    params: StateSpaceKalmanParams,
    lateral_m: ArrayLike,
    yaw_rad: ArrayLike,
    extra: Mapping[str, ArrayLike] | None = None,
) -> StateSpaceResult:
    """Steady-state filter and RTS smoother over a whole record on the uniform grid.

    Parameters
    ----------
    lateral_m, yaw_rad : (n,) measured y [m] and ψ [rad] of the leading wheelset, one per spacing
    extra : the measured extra sensors by name, (n,) each: those of ``params.extra_sensors``
        (frame yaw rate [rad/s], lateral acceleration [m/s²])

    The NIS is that of y and ψ (2 degrees of freedom, with or without extra sensors).
    """
    y, psi = measured_pair(lateral_m, yaw_rad)
    columns = [y, psi]
    for name in params.extra_sensors:
        values = np.asarray((extra or {}).get(name, np.full(y.size, np.nan)), dtype=np.float64)
        if values.shape != y.shape or not np.all(np.isfinite(values)):
            raise EstimatorError(f'the measured {name} must be finite with shape {y.shape}')
        columns.append(values)
    model = _discrete_model(params)
    steady = steady_state(model)
    Phi, H, K = model.Phi, model.H, steady.K
    n, m = y.size, Phi.shape[0]
    measured = np.stack(columns, axis=1)
    x_p = np.zeros(m)
    filtered = np.empty((n, m))
    nis = np.empty(n)
    for k in range(n):
        innovation = measured[k] - H @ x_p
        nis[k] = innovation[:2] @ steady.S_inv @ innovation[:2]
        filtered[k] = x_p + K @ innovation
        x_p = Phi @ filtered[k]
    smoothed = filtered[-1].copy()
    alignment = np.empty(n)
    alignment[-1] = smoothed[model.alignment]
    J = steady.J
    for k in range(n - 2, -1, -1):
        smoothed = filtered[k] + J @ (smoothed - Phi @ filtered[k])
        alignment[k] = smoothed[model.alignment]
    return StateSpaceResult(
        alignment_m=alignment,
        alignment_std_m=smoothed_std(steady, model.alignment, n),
        filtered_alignment_m=filtered[:, model.alignment].copy(),
        nis=nis,
    )
