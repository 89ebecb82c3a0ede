"""Unscented Kalman filter and Rauch–Tung–Striebel smoother on the nonlinear half car.

The vehicle is the reduced nonlinear lateral half car of :mod:`inverse.half_car_lateral` (the
simulator's contact table and creep law, quasi-static vertical contact), the track the German
shaping filter of :mod:`inverse.shaping` as augmented state, as in
:mod:`inverse.kalman_state_space`: z = [x (18), a, a', d₁ … d_M, b_ψ, (b_y)] with the delay
register d_j = a(s − jΔs) feeding the trailing wheelset a wheelbase L later (linear
interpolation between cells), the biases random walks. One step moves every sigma point's
vehicle over Δt = Δs/V with the alignment under each wheelset linear in time over the step
(:func:`inverse.half_car_lateral.propagate`), the track by its exact discrete shaping filter, and
adds the process noise: the shaping noise, white noise on the wheelsets' lateral and yaw rates
(the reduced model's error against the simulator, measured: see :class:`UnscentedParams`) and on
the register. The measurement (leading wheelset y, ψ plus biases, and the bogie frame's yaw rate,
a state, where the scenario has that gyro) is linear, so the update is the Kalman update. The smoother is the unscented RTS smoother (Särkkä, IEEE TAC 53, 2008): gain
G_k = C_{k+1} P⁻_{k+1}⁻¹ from the cross-covariance of the sigma points before and after the step.

Why this method (measured on the seed-002 cases, S1002/60E1 and the DTU table): the measurement
y, ψ is precise (0.1 mm, 0.05 mrad) and the posterior of the wheelset's displacement relative to
the rails is narrow (a fraction of a millimetre), so the posterior is close to Gaussian and a
sigma-point filter captures the contact's nonlinearity over that width. The scaled unscented
transform (Julier 2002; 2n + 1 points at ±α√n σ, weights W₀ = 1 − 1/α², Wᵢ = 1/(2α²n), β = 2)
with α = 0.5 is used: measured D1 NRMSE (3–8 m band) on ``german_low_30_half_car_s1002`` 0.217
(0.516) with the cubature rule (α = 1: points at ±5.5 σ for n = 30, where the contact's
curvature over that width blurs the estimate), 0.181 (0.454) at α = 0.5, 0.183 (0.452) at 0.3
and 0.238 (0.557) at 0.15 (a large negative W₀); on ``german_low_30_half_car`` (DTU table)
0.364 at α = 1 and 0.302 at 0.5. A particle smoother would need far more than 2n + 1 = 61
vehicles to cover a 30-dimensional state, and moving-horizon estimation a nonlinear solve per
sample; at 61 reduced vehicles a kilometre costs seconds (``bench/estimators.py``).

Bad input: a contact table the state leaves (the posterior mean of a wheelset's displacement
relative to the rails beyond the table) or a non-finite state ends the estimate; the result then
holds the samples before it, with the reason and the distance (:attr:`UnscentedResult.stop_reason`).
Memory: the smoother keeps, per sample, its gain G_k and D_k = P_k − G_k P⁻_{k+1} G_kᵀ (the
smoothed covariance is then P^s_k = D_k + G_k P^s_{k+1} G_kᵀ), 2 (n × n) doubles (≈ 15 kB at
n = 30: 115 MB for 2 km at 0.25 m, 58 MB per km).
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import solve_continuous_lyapunov

from inverse.errors import EstimatorError, measured_pair, require_positive
from inverse.half_car_lateral import LATERAL_DOFS, N_LATERAL_STATE, LateralHalfCar, propagate
from inverse.kalman import discretise
from inverse.shaping import GERMAN_LOW_A, shaping_filter

__all__ = ['UnscentedFilter', 'UnscentedParams', 'UnscentedResult', 'unscented_smooth']

Array = NDArray[np.float64]
_HALF = N_LATERAL_STATE // 2
# indices in x of the wheelsets' lateral and yaw rates, and of every body's lateral position
_RATES = np.array([_HALF + 0, _HALF + 1, _HALF + 2, _HALF + 3])
_LATERAL_POSITIONS = (0, 2, 4, 7)
#: Prior std of the vehicle's positions [m, rad] and rates [m/s, rad/s] at the record's start
#: (rates: 1e-4 left the table within a metre on a record starting mid-run on seed 002's 10 m,
#: 2.5 mm sinusoid; 5e-2 left it at 54 m on the S1002 German-low track of seed 5).
_START_POSITION_STD = 3e-3
_START_RATE_STD = 1e-2


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class UnscentedParams:
    """Vehicle, grid, sensor noise, track prior, model noise and sensor-bias walks.

    ``lateral_rate_noise_m_s`` and ``yaw_rate_noise_rad_s`` are the std of the white noise added
    to each wheelset's lateral and yaw rate per step: five times the reduced model's one-step
    error against the simulator (1.6e-3 m/s and 4.5e-3 rad/s on S1002 at 30 m/s and 0.25 m),
    since that error is correlated over many steps, not white. Measured on
    ``german_low_30_half_car_s1002``: ±2σ coverage 0.77 at 1×, 0.80 at 2×, 0.90 at 4× with
    D1 NRMSE 0.209-0.214 throughout (cubature rule).
    """

    vehicle: LateralHalfCar
    spacing_m: float
    lateral_noise_std_m: float
    yaw_noise_std_rad: float
    spectrum_a: float = GERMAN_LOW_A
    lateral_rate_noise_m_s: float = 8e-3
    yaw_rate_noise_rad_s: float = 2.25e-2
    register_noise_per_sqrt_m: float = 1e-6
    #: the unscented transform's spread α (sigma points at ±α√n σ; module docstring)
    spread_alpha: float = 0.5
    yaw_bias_walk_rad_per_sqrt_m: float = 1e-7
    yaw_bias_std_rad: float = 1e-4
    lateral_bias_walk_m_per_sqrt_m: float | None = None
    lateral_bias_std_m: float = 1e-4
    substeps: int = 4
    #: extra sensors used (sim_core.sensor.EXTRA_SENSORS; the frame yaw rate only) and noise std
    extra_sensors: tuple[str, ...] = ()
    extra_noise_std: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        require_positive(
            self,
            'spacing_m',
            'lateral_noise_std_m',
            'yaw_noise_std_rad',
            'spectrum_a',
            'lateral_rate_noise_m_s',
            'yaw_rate_noise_rad_s',
            'register_noise_per_sqrt_m',
            'spread_alpha',
            'yaw_bias_walk_rad_per_sqrt_m',
            'yaw_bias_std_rad',
            'lateral_bias_std_m',
        )
        if self.substeps < 1:
            raise EstimatorError(f'substeps must be >= 1, got {self.substeps!r}')
        if set(self.extra_sensors) - {'frame_yaw_rate'}:
            raise EstimatorError(
                f'the unscented smoother uses the frame yaw rate only, got {self.extra_sensors}'
            )
        if len(self.extra_noise_std) != len(self.extra_sensors) or not all(
            math.isfinite(v) and v > 0 for v in self.extra_noise_std
        ):
            raise EstimatorError('extra_noise_std must hold one value > 0 per extra sensor')
        if self.vehicle.wheelbase_m < self.spacing_m:
            raise EstimatorError(
                f'the wheelbase ({self.vehicle.wheelbase_m} m) must be at least one spacing '
                f'({self.spacing_m} m)'
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class UnscentedResult:
    """Smoothed alignment [m], its std, the filtered alignment, NIS, and the smoothed mean and std
    of the leading wheelset's displacement relative to the track (its contact's position), each
    (n,) with n the samples before a stop; ``stop_reason`` '' for a complete record, else why the
    estimate ended at ``stop_s_m``."""

    alignment_m: Array
    alignment_std_m: Array
    filtered_alignment_m: Array
    nis: Array
    relative_m: Array
    relative_std_m: Array
    stop_reason: str
    stop_s_m: float


@dataclass(frozen=True, slots=True)
class _Layout:
    n: int  # state dimension
    a: int  # index of a
    cells: int  # register length
    lag: float  # L / Δs
    bias: int  # index of b_ψ (b_y follows when modelled)


def _layout(params: UnscentedParams) -> _Layout:
    lag = params.vehicle.wheelbase_m / params.spacing_m
    cells = math.floor(lag) + 1
    biases = 1 + int(params.lateral_bias_walk_m_per_sqrt_m is not None)
    a = N_LATERAL_STATE
    return _Layout(n=a + 2 + cells + biases, a=a, cells=cells, lag=lag, bias=a + 2 + cells)


def _track_matrices(params: UnscentedParams) -> tuple[Array, Array, Array]:
    """Discrete shaping filter (Φ_w, Q_w) over one spacing and its stationary covariance."""
    F_t, G_t = shaping_filter(params.spectrum_a)
    Phi, Q = discretise(F_t, G_t[:, None], params.spacing_m)
    stationary = solve_continuous_lyapunov(F_t, -np.outer(G_t, G_t))
    return Phi, Q, stationary


def _prior(
    params: UnscentedParams, layout: _Layout, stationary: Array, y0_m: float, psi0_rad: float
) -> tuple[Array, Array]:
    """Initial mean and covariance: the vehicle where the first measurement puts the leading
    wheelset (every body and the track under it at its lateral position, its yaw as measured) in
    motion of unknown rates, since a record may start anywhere on a run."""
    P = np.zeros((layout.n, layout.n))
    vehicle = np.concatenate(
        [np.full(_HALF, _START_POSITION_STD**2), np.full(_HALF, _START_RATE_STD**2)]
    )
    P[:N_LATERAL_STATE, :N_LATERAL_STATE] = np.diag(vehicle)
    a = layout.a
    P[a : a + 2, a : a + 2] = stationary
    register = a + 2 + np.arange(layout.cells)
    P[np.ix_(register, register)] = stationary[0, 0]  # a start on a straight piece of track
    P[register, a] = P[a, register] = stationary[0, 0]
    P[layout.bias, layout.bias] = params.yaw_bias_std_rad**2
    if params.lateral_bias_walk_m_per_sqrt_m is not None:
        P[layout.bias + 1, layout.bias + 1] = params.lateral_bias_std_m**2
    mean = np.zeros(layout.n)
    mean[list(_LATERAL_POSITIONS)] = y0_m
    mean[[a, *register]] = y0_m
    mean[1] = psi0_rad
    return mean, P


def _process_noise(params: UnscentedParams, layout: _Layout, Q_w: Array) -> Array:
    Q = np.zeros((layout.n, layout.n))
    rates = np.array([params.lateral_rate_noise_m_s, params.yaw_rate_noise_rad_s] * 2)
    Q[_RATES, _RATES] = rates**2
    a = layout.a
    Q[a : a + 2, a : a + 2] = Q_w
    register = a + 2 + np.arange(layout.cells)
    Q[register, register] = params.register_noise_per_sqrt_m**2 * params.spacing_m
    Q[layout.bias, layout.bias] = params.yaw_bias_walk_rad_per_sqrt_m**2 * params.spacing_m
    if params.lateral_bias_walk_m_per_sqrt_m is not None:
        Q[layout.bias + 1, layout.bias + 1] = (
            params.lateral_bias_walk_m_per_sqrt_m**2 * params.spacing_m
        )
    return Q


def _step(points: Array, params: UnscentedParams, layout: _Layout, Phi_w: Array) -> Array:
    """Move sigma points (p, n) over one spacing (a copy)."""
    a, cells, lag = layout.a, layout.cells, layout.lag
    out = points.copy()
    track_next = points[:, a : a + 2] @ Phi_w.T

    def at(j: int) -> Array:  # a(s_k - jΔs): cell 0 is a_k itself, cell j the register's d_j
        return np.asarray(points[:, a if j == 0 else a + 1 + j])

    j0, frac = math.floor(lag), lag - math.floor(lag)
    trail_now = (1.0 - frac) * at(j0) + frac * at(j0 + 1) if j0 + 1 <= cells else at(j0)
    trail_next = (1.0 - frac) * at(j0 - 1) + frac * at(j0)
    lead = np.ascontiguousarray(np.stack([points[:, a], track_next[:, 0]], axis=1))
    trail = np.ascontiguousarray(np.stack([trail_now, trail_next], axis=1))
    vehicle = np.ascontiguousarray(points[:, :N_LATERAL_STATE])
    v = params.vehicle
    propagate(
        vehicle, lead, trail, params.spacing_m / v.par[0], params.substeps, v.mass,
        v.stiffness, v.damping, v.tables, v.u0_m, 1.0 / v.step_m, v.par,
    )  # fmt: skip
    out[:, :N_LATERAL_STATE] = vehicle
    out[:, a : a + 2] = track_next
    register = a + 2
    out[:, register + 1 : register + cells] = points[:, register : register + cells - 1]
    out[:, register] = points[:, a]
    return out


def _weights(n: int, alpha: float) -> tuple[Array, Array]:
    """Mean and covariance weights (2n + 1,) of the scaled unscented transform (β = 2)."""
    mean = np.full(2 * n + 1, 1.0 / (2.0 * alpha * alpha * n))
    mean[0] = 1.0 - 1.0 / (alpha * alpha)
    covariance = mean.copy()
    covariance[0] += 3.0 - alpha * alpha
    return mean, covariance


def _sigma_points(mean: Array, P: Array, alpha: float) -> Array:
    """The points mean and mean ± α√n columns of chol(P), (2n + 1, n)."""
    n = mean.size
    try:
        S = np.linalg.cholesky(P)
    except np.linalg.LinAlgError:  # rounding: lift the spectrum's negative tail
        w, V = np.linalg.eigh(0.5 * (P + P.T))
        S = V * np.sqrt(np.maximum(w, 0.0))
    spread = alpha * math.sqrt(n) * S.T
    return np.concatenate([mean[None, :], mean + spread, mean - spread])


class UnscentedFilter:
    """The unscented filter's state on one record: :meth:`update` with a sample, :meth:`failure`
    to check it, :meth:`predict` to the next (what the batch smoother and the fixed-lag one of
    :mod:`inverse.unscented_lag` share).

    After :meth:`update`: ``innovation`` (2,), ``S_inv`` (2, 2) and ``gain`` K (n, 2) of that
    sample; after :meth:`predict`: ``cross`` C = cov(z_k, z_{k+1}) (n, n) of the step.
    """

    def __init__(self, params: UnscentedParams, y0_m: float, psi0_rad: float) -> None:
        self.params = params
        self.layout = layout = _layout(params)
        n = layout.n
        self._Phi_w, Q_w, stationary = _track_matrices(params)
        self._Q = _process_noise(params, layout, Q_w)
        H = np.zeros((2 + len(params.extra_sensors), n))
        H[0, 0] = H[1, 1] = H[1, layout.bias] = 1.0
        if params.lateral_bias_walk_m_per_sqrt_m is not None:
            H[0, layout.bias + 1] = 1.0
        if params.extra_sensors:
            H[2, _HALF + LATERAL_DOFS.index(11)] = 1.0  # the frame's yaw rate (DOF 11: frame/yaw)
        self.H = H
        self._R = np.diag(
            [
                params.lateral_noise_std_m**2,
                params.yaw_noise_std_rad**2,
                *(std**2 for std in params.extra_noise_std),
            ]
        )
        self.mean, self.P = _prior(params, layout, stationary, y0_m, psi0_rad)
        self._w_mean, self._w_cov = _weights(n, params.spread_alpha)
        self.innovation: Array = np.zeros(2)
        self.S_inv: Array = np.zeros((2, 2))
        self.gain: Array = np.zeros((n, 2))
        self.cross: Array = np.zeros((n, n))

    def update(self, lateral_m: float, yaw_rad: float, *extra: float) -> float:
        """The Kalman update with one measured y, ψ (and the values of the extra sensors of
        ``params.extra_sensors``); returns the NIS of y and ψ (2 degrees of freedom)."""
        H, mean, P = self.H, self.mean, self.P
        innovation = np.array([lateral_m, yaw_rad, *extra]) - H @ mean
        S = H @ P @ H.T + self._R
        K = np.linalg.solve(S, H @ P).T
        nis = float(innovation[:2] @ np.linalg.solve(S[:2, :2], innovation[:2]))
        self.mean = mean + K @ innovation
        P = P - K @ S @ K.T
        self.P = 0.5 * (P + P.T)
        self.innovation, self.gain = innovation, np.asarray(K, dtype=np.float64)
        self.S_inv = np.asarray(np.linalg.inv(S), dtype=np.float64)
        return nis

    def failure(self) -> str:
        """Why the state cannot go on ('' while it is finite and both wheelsets on the table)."""
        mean, layout = self.mean, self.layout
        if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(self.P))):
            return 'the state became non-finite'
        contact = (
            mean[0] - mean[layout.a],
            mean[2] - mean[layout.a + 2 + math.floor(layout.lag)],
        )
        low, high = self.params.vehicle.u_range_m
        if all(low < u < high for u in contact):
            return ''
        return (
            f'a wheelset left the contact table (relative displacement '
            f'{max(contact, key=abs) * 1e3:.2f} mm, table {low * 1e3:.1f}…{high * 1e3:.1f} mm)'
        )

    def predict(self) -> None:
        """Move mean and covariance over one spacing by the unscented transform."""
        points = _sigma_points(self.mean, self.P, self.params.spread_alpha)
        moved = _step(points, self.params, self.layout, self._Phi_w)
        w_mean, w_cov = self._w_mean, self._w_cov
        mean_next = w_mean @ moved
        d_before, d_after = points - self.mean, moved - mean_next
        self.cross = (d_before * w_cov[:, None]).T @ d_after
        self.P = (d_after * w_cov[:, None]).T @ d_after + self._Q
        self.mean = mean_next


def unscented_smooth(
    params: UnscentedParams,
    lateral_m: ArrayLike,
    yaw_rad: ArrayLike,
    frame_yaw_rate_rad_s: ArrayLike | None = None,
) -> UnscentedResult:
    """Unscented filter and RTS smoother over a whole record on the uniform grid.

    Parameters
    ----------
    lateral_m, yaw_rad : (n,) measured y [m] and ψ [rad] of the leading wheelset, one per spacing
    frame_yaw_rate_rad_s : (n,) the measured bogie-frame yaw rate, needed when
        ``params.extra_sensors`` holds it

    The NIS is that of y and ψ (2 degrees of freedom).
    """
    y, psi = measured_pair(lateral_m, yaw_rad)
    extra = np.empty((y.size, 0))
    if params.extra_sensors:
        rate = np.asarray(frame_yaw_rate_rad_s, dtype=np.float64)
        if rate.shape != y.shape or not np.all(np.isfinite(rate)):
            raise EstimatorError(f'the measured frame_yaw_rate must be finite with shape {y.shape}')
        extra = rate[:, None]
    f = UnscentedFilter(params, float(y[0]), float(psi[0]))
    layout = f.layout
    n = layout.n
    samples = y.size
    m_f, m_p = np.empty((samples, n)), np.empty((samples, n))
    D, gain = np.empty((samples, n, n)), np.empty((samples, n, n))
    accepted = np.zeros((n, n))  # the filtered covariance of the last sample kept
    nis = np.empty(samples)
    stop_reason, stop = '', samples
    for k in range(samples):
        m_p[k] = f.mean
        nis[k] = f.update(float(y[k]), float(psi[k]), *extra[k])
        m_f[k] = f.mean
        stop_reason = f.failure()
        if stop_reason:
            stop = k
            break
        accepted = P = f.P
        if k == samples - 1:
            break
        f.predict()
        try:
            gain[k] = np.linalg.solve(f.P, f.cross.T).T
        except np.linalg.LinAlgError:
            stop_reason, stop = 'the predicted covariance became singular', k + 1
            break
        D[k] = P - gain[k] @ f.P @ gain[k].T
    if stop < 2:
        raise EstimatorError(f'the unscented filter stopped at its start: {stop_reason}')
    last = stop - 1 if stop_reason else samples - 1
    count = last + 1
    alignment, variance = np.empty(count), np.empty(count)
    relative, relative_std = np.empty(count), np.empty(count)
    e = np.zeros(n)
    e[0], e[layout.a] = 1.0, -1.0
    m_s, P_s = m_f[last].copy(), accepted.copy()
    for k in range(last, -1, -1):
        if k < last:
            G = gain[k]
            m_s = m_f[k] + G @ (m_s - m_p[k + 1])
            P_s = D[k] + G @ P_s @ G.T
        alignment[k] = m_s[layout.a]
        variance[k] = P_s[layout.a, layout.a]
        relative[k] = m_s[0] - m_s[layout.a]
        relative_std[k] = math.sqrt(max(float(e @ P_s @ e), 0.0))
    return UnscentedResult(
        alignment_m=alignment,
        alignment_std_m=np.sqrt(np.maximum(variance, 0.0)),
        filtered_alignment_m=m_f[:count, layout.a].copy(),
        nis=nis[:count],
        relative_m=relative,
        relative_std_m=relative_std,
        stop_reason=stop_reason,
        stop_s_m=(stop if stop_reason else samples - 1) * params.spacing_m,
    )
