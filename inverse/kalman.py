"""Augmented-state Kalman filter and Rauch–Tung–Striebel smoother in the distance domain.

State (s the distance of the leading wheelset, ' = d/ds = (1/v) d/dt)::

    z = [y, ψ, y', ψ', a, a', b_ψ, b_y, γ]    (b_ψ with ``estimate_yaw_bias``, b_y with
                                              ``estimate_lateral_bias``, γ with ``estimate_conicity``)

y, ψ the wheelset's lateral displacement and yaw (``sim_core.linear_wheelset`` with its rates
converted to the distance domain: x_s = T x, T = diag(1, 1, 1/v, 1/v), so F_w = T A T⁻¹/v and
b_w = T B/v), a the track alignment driven by the German shaping filter of ``inverse.shaping``,
b_ψ and b_y the biases (drifts) of the yaw and lateral sensors and γ the equivalent conicity,
all random walks. With white noise w (unit density in s)

    d[x_s, a, a']/ds = F(γ) [x_s, a, a'] + G w,      F(γ) = [[F_w(γ), b_w(γ) e₁ᵀ], [0, F_t]],
    db_ψ/ds = q_ψ w_ψ,     db_y/ds = q_y w_y,     dγ/ds = q_γ w_γ,

where G feeds the shaping noise √(πA) Ω_c into a' and a small model noise q_m into y' and ψ'
(forces the linear model does not have; it also keeps the smoother's covariances invertible).
Over one spacing Δs the linear part is discretised exactly: Φ(γ) = exp(F Δs) and
Q(γ) = ∫₀^Δs e^{Fτ} G Gᵀ e^{Fᵀτ} dτ from one matrix exponential (Van Loan, Computing integrals
involving the matrix exponential, IEEE TAC 23, 1978). F is affine in γ (γ multiplies y - a in
the yaw equation), so ∂Φ/∂γ is the Fréchet derivative of the exponential in the direction
∂F/∂γ Δs, the upper-right block of exp([[FΔs, ∂F/∂γ Δs], [0, FΔs]]) (same paper). Φ, ∂Φ/∂γ and Q are tabulated
at ``conicity_step`` over [``conicity_min``, ``conicity_max``] when the filter is built, so a step
costs no exponential.

Extended Kalman filter (γ estimated): the prediction z⁻ = [Φ(γ̂) x̂; γ̂] uses
Φ(γ̂) ≈ Φ(γ_i) + (γ̂ - γ_i) ∂Φ/∂γ(γ_i) from the nearest table node γ_i (error ≤ (step/2)² ‖∂²Φ/∂γ²‖/2),
and the covariance is propagated with the Jacobian J = [[Φ(γ̂), ∂Φ/∂γ x̂], [0, 1]], i.e. the
model is linearised about the current estimate (Särkkä, Bayesian Filtering and Smoothing,
2013, ch. 5; the smoother is the extended RTS smoother of ch. 9, with the same Jacobians).
γ̂ is held inside the table range. Measurements: y_w + b_y and ψ + b_ψ with the sensor noise
variances, R = diag(σ_y², σ_ψ²). With fixed conicity the filter is the exact linear Kalman
filter.

Sensor drift: the walks q_ψ, q_y and the priors of b_ψ, b_y follow from the sensor's random-walk
and Gauss–Markov drift (``inverse.kalman_model``, eq. 1: q_b² = q_0² + (q² + 2σ²/τ)/v), so the
filter splits the long-wavelength content of the measurement between track and drift by their
prior spectra; the 3–70 m bands, where the track dominates, stay clean.

Sensor bias: a constant offset of y_w or ψ contradicts the wheelset's static balance
(c_y y = C2 ψ) and, unmodelled, ruins the NIS. With the yaw bias state, the pair (constant
alignment, b_ψ) explains any constant offset of both channels, so the NIS stays consistent; a
lateral sensor bias b_y then shows up as an alignment offset of b_y/H_y(0) (≈ 1.06 b_y), which
no instrument on the vehicle can tell from a track offset and which no wavelength band sees
(with the b_y state the offset is split between b_y and the alignment by their priors).

Identifiability of γ: the yaw equation fixes only γ (y - a), so every γ explains the measured
motion with some track; γ is pinned by the shaping prior alone (the track a wrong γ needs has
the wrong spectrum). On a broadband track from the prior's family the joint estimate converges
to the vehicle's conicity; on a pure sinusoid (seed 002's cases) it is not identified and runs
to the table bounds — there fix the conicity (``estimate_conicity=False``, γ from the contact
module) and, for short wavelengths, raise ``spectrum_a``.

Health: the normalised innovation squared NIS_k = νᵀ S⁻¹ ν is χ²(2) distributed when the model
is right; :func:`nis_consistency` gives the fraction inside the two-sided 95 % bounds and tests
the mean NIS against χ²(2N)/N. Gauge does not enter the linear model and is reported as not
observable (NaN), never zero.
"""

import math
from collections import deque
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm, solve_discrete_lyapunov
from scipy.stats import binom, chi2

from inverse.errors import EstimatorError
from inverse.kalman_model import KalmanParams
from inverse.shaping import shaping_filter

__all__ = [
    'STATE_NAMES',
    'KalmanEstimate',
    'KalmanEstimator',
    'KalmanParams',
    'KalmanResult',
    'NisTest',
    'discretise',
    'grid_steps',
    'kalman_batch',
    'kalman_smooth',
    'nis_consistency',
    'predict',
    'update',
]

#: Order of the augmented state z (the last three only when estimated, see KalmanParams).
STATE_NAMES = (
    'lateral',
    'yaw',
    'lateral_slope',
    'yaw_slope',
    'alignment',
    'alignment_slope',
    'yaw_bias',
    'lateral_bias',
    'conicity',
)
_A = 4  # index of the alignment in z


def predict(
    x: NDArray[np.float64], P: NDArray[np.float64], F: NDArray[np.float64], Q: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Linear prediction x⁻ = F x, P⁻ = F P Fᵀ + Q; x (n,), P, F, Q (n, n)."""
    return F @ x, F @ P @ F.T + Q


def update(
    x: NDArray[np.float64],
    P: NDArray[np.float64],
    H: NDArray[np.float64],
    R: NDArray[np.float64],
    z: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """Measurement update of x (n,), P (n, n) by z (m,) = H x + v, v ~ N(0, R); H (m, n).

    ν = z - H x, S = H P Hᵀ + R, K = P Hᵀ S⁻¹; returns x + K ν, P - K S Kᵀ and the NIS νᵀ S⁻¹ ν.
    """
    nu = z - H @ x
    S = H @ P @ H.T + R
    K = np.linalg.solve(S, H @ P).T
    return x + K @ nu, P - K @ S @ K.T, float(nu @ np.linalg.solve(S, nu))


def discretise(
    F: NDArray[np.float64], G: NDArray[np.float64], step: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Φ = exp(F h), Q = ∫₀ʰ e^{Fτ} G Gᵀ e^{Fᵀτ} dτ for F (n, n), G (n, p) (Van Loan 1978)."""
    n = F.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -F * step
    M[:n, n:] = G @ G.T * step
    M[n:, n:] = F.T * step
    E = expm(M)
    Phi = E[n:, n:].T
    Q = Phi @ E[:n, n:]
    return Phi, 0.5 * (Q + Q.T)


def _continuous(params: KalmanParams, gamma: float) -> tuple[NDArray[np.float64], ...]:
    """F (6, 6) and G (6, 3) of the linear part at conicity γ."""
    v = params.speed_m_s
    A, B = replace(params.vehicle, conicity=gamma).state_matrices(v)
    T = np.diag([1.0, 1.0, 1.0 / v, 1.0 / v])
    F = np.zeros((6, 6))
    F[:4, :4] = T @ A @ np.linalg.inv(T) / v
    F[:4, _A] = T @ B / v
    F_t, G_t = shaping_filter(params.spectrum_a)
    F[4:, 4:] = F_t
    G = np.zeros((6, 3))
    G[4:, 0] = G_t
    G[2, 1] = G[3, 2] = params.model_noise_per_sqrt_m
    return F, G


@dataclass(frozen=True, slots=True)
class _Tables:
    grid: NDArray[np.float64]  # (N,) conicity nodes
    Phi: NDArray[np.float64]  # (N, 6, 6)
    Phi_gamma: NDArray[np.float64]  # (N, 6, 6), ∂Φ/∂γ
    Q: NDArray[np.float64]  # (N, dim, dim), with the bias and conicity walks
    x0: NDArray[np.float64]  # (dim,)
    P0: NDArray[np.float64]  # (dim, dim)


def _tables(params: KalmanParams) -> _Tables:
    ds, dim = params.spacing_m, params.dim
    if params.estimate_conicity:
        count = math.floor((params.conicity_max - params.conicity_min) / params.conicity_step)
        grid = params.conicity_min + params.conicity_step * np.arange(count + 1)
    else:
        grid = np.array([params.vehicle.conicity])
    Phi = np.empty((grid.size, 6, 6))
    dPhi = np.zeros((grid.size, 6, 6))
    Q = np.zeros((grid.size, dim, dim))
    g, ib, iy = params.conicity_index, params.yaw_bias_index, params.lateral_bias_index
    if ib is not None:
        Q[:, ib, ib] = params.yaw_bias_walk_rad_per_sqrt_m**2 * ds
    if iy is not None:
        Q[:, iy, iy] = params.lateral_bias_walk_m_per_sqrt_m**2 * ds
    F1 = _continuous(params, 1.0)[0] - _continuous(params, 0.5)[0]
    F1 *= 2.0  # ∂F/∂γ: F is affine in γ
    for i, gamma in enumerate(grid):
        F, G = _continuous(params, float(gamma))
        Phi[i], Q[i, :6, :6] = discretise(F, G, ds)
        if params.estimate_conicity:
            M = np.zeros((12, 12))
            M[:6, :6] = M[6:, 6:] = F * ds
            M[:6, 6:] = F1 * ds
            dPhi[i] = expm(M)[:6, 6:]
            Q[i, g, g] = params.conicity_walk_per_sqrt_m**2 * ds
    # initial state: the stationary covariance of the model at the vehicle's conicity
    F, G = _continuous(params, params.vehicle.conicity)
    Phi0, Q0 = discretise(F, G, ds)
    P0 = np.zeros((dim, dim))
    P0[:6, :6] = solve_discrete_lyapunov(Phi0, Q0)
    P0[:6, :6] = 0.5 * (P0[:6, :6] + P0[:6, :6].T)
    x0 = np.zeros(dim)
    if ib is not None:
        P0[ib, ib] = params.yaw_bias_std_rad**2
    if iy is not None:
        P0[iy, iy] = params.lateral_bias_std_m**2
    if g is not None:
        P0[g, g] = params.conicity_std**2
        x0[g] = params.vehicle.conicity
    return _Tables(np.asarray(grid, dtype=np.float64), Phi, dPhi, Q, x0, P0)


class KalmanFilter:
    """The filter's state and its in-place step (no allocation but small temporaries).

    ``x`` (dim,) and ``P`` (dim, dim) are the current estimate; :meth:`predict` moves them one
    spacing ahead and leaves the Jacobian of that step in ``J``; :meth:`update` applies one
    measurement, returns its NIS and leaves the gain ``K`` (dim, 2), ``S_inv`` (2, 2) and the
    ``innovation`` ν (2,) of that update. The arithmetic is that of :func:`predict` and
    :func:`update` (tested), written out for the small matrices and a 2 × 2 innovation
    covariance, with H = [[1, 0, …, 1 (b_y), …], [0, 1, 0, 0, 0, 0, 1 (b_ψ), …]].
    """

    def __init__(self, params: KalmanParams) -> None:
        self.params = params
        self._tables = tables = _tables(params)
        n = params.dim
        self.x = tables.x0.copy()
        self.P = tables.P0.copy()
        self.J = np.eye(n)
        self._tmp = np.empty((n, n))
        self._col = np.empty(6)
        self._ph = np.empty((n, 2))
        self.K = np.empty((n, 2))
        self.S_inv = np.empty((2, 2))
        self.innovation = np.empty(2)
        self._r0 = params.lateral_noise_std_m**2
        self._r1 = params.yaw_noise_std_rad**2
        self._low = float(tables.grid[0])
        self._high = float(tables.grid[-1])
        self._inv_step = 1.0 / params.conicity_step
        self._g = params.conicity_index
        self._ib = params.yaw_bias_index
        self._iy = params.lateral_bias_index
        if self._g is None:
            self.J[:6, :6] = tables.Phi[0]

    def predict(self) -> None:
        """x ← f(x), P ← J P Jᵀ + Q (the EKF step of the module docstring)."""
        x, J, t, g = self.x, self.J, self._tables, self._g
        if g is not None:
            gamma = min(max(float(x[g]), self._low), self._high)
            x[g] = gamma
            i = int((gamma - self._low) * self._inv_step + 0.5)
            dPhi = t.Phi_gamma[i]
            np.dot(dPhi, x[:6], out=self._col)
            Phi = J[:6, :6]
            np.multiply(dPhi, gamma - t.grid[i], out=Phi)
            Phi += t.Phi[i]
            J[:6, g] = self._col
            x[:6] = Phi @ x[:6]
            Q = t.Q[i]
        else:
            x[:] = J @ x  # J = blockdiag(Φ, 1)
            Q = t.Q[0]
        np.matmul(J, self.P, out=self._tmp)
        np.matmul(self._tmp, J.T, out=self.P)
        self.P += Q

    def update(self, lateral_m: float, yaw_rad: float) -> float:
        """Measurement update by y_w [m] and ψ [rad]; returns the NIS."""
        x, P, PH, Si, K, nu = self.x, self.P, self._ph, self.S_inv, self.K, self.innovation
        ib, iy = self._ib, self._iy
        np.copyto(PH, P[:, :2])  # P Hᵀ
        predicted_y, predicted = x[0], x[1]
        if ib is not None:
            PH[:, 1] += P[:, ib]
            predicted += x[ib]
        if iy is not None:
            PH[:, 0] += P[:, iy]
            predicted_y += x[iy]
        s00 = PH[0, 0] + (PH[iy, 0] if iy is not None else 0.0) + self._r0
        s01 = PH[0, 1] + (PH[iy, 1] if iy is not None else 0.0)
        s11 = PH[1, 1] + (PH[ib, 1] if ib is not None else 0.0) + self._r1
        det = s00 * s11 - s01 * s01
        Si[0, 0] = s11 / det
        Si[0, 1] = Si[1, 0] = -s01 / det
        Si[1, 1] = s00 / det
        n0 = lateral_m - predicted_y
        n1 = yaw_rad - predicted
        nu[0] = n0
        nu[1] = n1
        np.matmul(PH, Si, out=K)  # K = P Hᵀ S⁻¹
        x += K @ nu
        np.matmul(K, PH.T, out=self._tmp)
        P -= self._tmp
        np.add(P, P.T, out=self._tmp)  # keep P exactly symmetric
        np.multiply(self._tmp, 0.5, out=P)
        return float((n0 * n0 * s11 - 2.0 * n0 * n1 * s01 + n1 * n1 * s00) / det)


@dataclass(frozen=True, slots=True, kw_only=True)
class KalmanEstimate:
    """Estimate at the sample ``stamp_ns`` (NaN: not observable), like ``TrackEstimate``.

    ``level_m`` is the measured axle vertical displacement of that sample, unfiltered
    (z_r ≈ z_w, see ``inverse.kinematic``); ``nis`` the NIS of that sample's innovation.
    """

    stamp_ns: int
    s_m: float
    alignment_m: float
    level_m: float
    alignment_std_m: float
    conicity: float
    conicity_std: float
    nis: float
    gauge_m: float = math.nan
    gauge_std_m: float = math.nan


@dataclass(slots=True)
class _Entry:
    stamp_ns: int
    s_m: float
    vertical_m: float
    nis: float
    x_p: NDArray[np.float64]
    P_p: NDArray[np.float64]
    J: NDArray[np.float64]  # Jacobian of the step that led to this sample
    x_f: NDArray[np.float64]
    P_f: NDArray[np.float64]


def _gain(
    P_f: NDArray[np.float64], J: NDArray[np.float64], P_p: NDArray[np.float64]
) -> NDArray[np.float64]:
    """RTS gain C = P_f Jᵀ (P⁻)⁻¹ (P⁻ symmetric: solve P⁻ Cᵀ = J P_f)."""
    return np.asarray(np.linalg.solve(P_p, J @ P_f).T, dtype=np.float64)


def grid_steps(last: tuple[int, float] | None, stamp_ns: int, s_m: float, spacing_m: float) -> int:
    """Spacings from the previous sample ``last`` (stamp, s; None: this is the first) to this one:
    a streaming estimator's input check (stamps increasing, s advancing by whole spacings within
    a quarter spacing)."""
    if last is None:
        return 0
    last_stamp, last_s = last
    if stamp_ns <= last_stamp:
        raise EstimatorError(
            f'samples must arrive in increasing stamp order, got {stamp_ns} after {last_stamp}'
        )
    ratio = (s_m - last_s) / spacing_m
    steps = round(ratio)
    if steps < 1 or abs(ratio - steps) > 0.25:
        raise EstimatorError(
            f'distance must advance by whole spacings of {spacing_m} m, got '
            f'{s_m - last_s!r} m at stamp {stamp_ns}'
        )
    return steps


class KalmanEstimator:
    """Streaming filter with optional fixed-lag smoothing of L = ``params.lag_samples`` samples.

    :meth:`push` returns the estimate of the sample L received samples back (stamped with that
    sample's stamp and distance), smoothed with the L samples after it; L = 0 is the causal
    filter. The fixed-lag smoother augments the filter with the alignments of the last L samples
    (Anderson & Moore, Optimal Filtering, 1979, §7.3): their means m (L,), their covariance
    (L, L) and their cross-covariance with z (dim, L) are shifted by one slot per sample and
    updated with the filter's gain. This is exactly the RTS smoother of the data received so far
    (same Jacobians) at O(L·dim) extra work per sample instead of L backward steps. The
    conicity reported with a lagged estimate is the current one.

    Samples must advance by a whole number of spacings (within a quarter spacing): a gap of m
    spacings is bridged by m predictions without measurement (the std grows; the lag counts
    received samples); distance that does not advance is an error. :meth:`flush` emits the last
    L samples, smoothed with the data received.
    """

    def __init__(self, params: KalmanParams) -> None:
        self.params = params
        self.filter = KalmanFilter(params)
        lag, dim = params.lag_samples, params.dim
        self._m = np.zeros(lag)  # alignments of the last L samples, newest first
        self._L = np.zeros((lag, lag))  # their covariance
        self._B = np.zeros((dim, lag))  # cross-covariance of z with them
        self._HB = np.zeros((2, lag))
        self._tmp = np.zeros((dim, lag))
        self._meta: deque[tuple[int, float, float, float]] = deque()
        self._last: tuple[int, float] | None = None

    @property
    def delay_m(self) -> float:
        """Distance by which the estimate trails the measurement when there are no gaps [m]."""
        return self.params.delay_m

    def _predict(
        self, stamp_ns: int, s_m: float, lateral_m: float, yaw_rad: float
    ) -> NDArray[np.float64]:
        """Validate the sample and predict over the gap; the Jacobian of the gap (dim, dim)."""
        if not all(math.isfinite(v) for v in (s_m, lateral_m, yaw_rad)):
            raise EstimatorError(f'non-finite sample at stamp {stamp_ns}')
        steps = grid_steps(self._last, stamp_ns, s_m, self.params.spacing_m)
        f = self.filter
        if steps == 0:
            return np.eye(self.params.dim)
        f.predict()
        J = f.J
        for _ in range(steps - 1):
            J = J.copy() if J is f.J else J
            f.predict()
            J = f.J @ J
        return J

    def _step(self, stamp_ns: int, s_m: float, lateral_m: float, yaw_rad: float) -> _Entry:
        """Filter one sample and keep what the RTS smoother needs (the batch pass)."""
        J = self._predict(stamp_ns, s_m, lateral_m, yaw_rad).copy()
        f = self.filter
        x_p, P_p = f.x.copy(), f.P.copy()
        nis = f.update(lateral_m, yaw_rad)
        self._last = (stamp_ns, s_m)
        return _Entry(stamp_ns, s_m, math.nan, nis, x_p, P_p, J, f.x.copy(), f.P.copy())

    def push(
        self, stamp_ns: int, s_m: float, lateral_m: float, yaw_rad: float, vertical_m: float
    ) -> list[KalmanEstimate]:
        """Add one measured sample; returns the estimate it completes (none while filling the lag)."""
        f, lag = self.filter, self.params.lag_samples
        if lag == 0 or self._last is None:
            self._predict(stamp_ns, s_m, lateral_m, yaw_rad)
        else:
            a_old, Pa_old = float(f.x[_A]), f.P[:, _A].copy()
            J = self._predict(stamp_ns, s_m, lateral_m, yaw_rad)
            m, L, B = self._m, self._L, self._B
            row = B[_A, :-1].copy()
            L[1:, 1:] = L[:-1, :-1]
            L[0, 1:] = row
            L[1:, 0] = row
            L[0, 0] = Pa_old[_A]
            m[1:] = m[:-1]
            m[0] = a_old
            B[:, 1:] = B[:, :-1]
            B[:, 0] = Pa_old
            np.matmul(J, B, out=self._tmp)
            B[:] = self._tmp
        HB = self._HB
        if lag:
            np.copyto(HB, self._B[:2])  # H B
            ib, iy = self.params.yaw_bias_index, self.params.lateral_bias_index
            if ib is not None:
                HB[1] += self._B[ib]
            if iy is not None:
                HB[0] += self._B[iy]
        nis = f.update(lateral_m, yaw_rad)
        self._last = (stamp_ns, s_m)
        self._meta.append((stamp_ns, s_m, vertical_m, nis))
        if lag == 0:
            return [self._estimate(self._meta.popleft(), float(f.x[_A]), float(f.P[_A, _A]))]
        K_l = HB.T @ f.S_inv  # gain of the lagged alignments, (L, 2)
        self._m += K_l @ f.innovation
        self._L -= K_l @ HB
        np.matmul(f.K, HB, out=self._tmp)
        self._B -= self._tmp
        if len(self._meta) <= lag:
            return []
        return [self._estimate(self._meta.popleft(), float(self._m[-1]), float(self._L[-1, -1]))]

    def flush(self) -> list[KalmanEstimate]:
        """Estimates of the samples still inside the lag, smoothed with the data received."""
        f, pending = self.filter, list(self._meta)
        self._meta.clear()
        out = []
        for i, meta in enumerate(pending):
            newer = len(pending) - 1 - i  # samples received after this one
            if newer == 0:
                out.append(self._estimate(meta, float(f.x[_A]), float(f.P[_A, _A])))
            else:
                j = newer - 1
                out.append(self._estimate(meta, float(self._m[j]), float(self._L[j, j])))
        return out

    def _estimate(
        self, meta: tuple[int, float, float, float], alignment_m: float, variance: float
    ) -> KalmanEstimate:
        stamp_ns, s_m, vertical_m, nis = meta
        x, P = self.filter.x, self.filter.P
        conicity, conicity_std = self.params.vehicle.conicity, 0.0
        g = self.params.conicity_index
        if g is not None:
            conicity, conicity_std = float(x[g]), math.sqrt(max(float(P[g, g]), 0.0))
        return KalmanEstimate(
            stamp_ns=stamp_ns,
            s_m=s_m,
            alignment_m=alignment_m,
            level_m=vertical_m,
            alignment_std_m=math.sqrt(max(variance, 0.0)),
            conicity=conicity,
            conicity_std=conicity_std,
            nis=nis,
        )


def _backward(
    e: _Entry, nxt: _Entry, x_s: NDArray[np.float64], P_s: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One RTS step: x = x_f + C (x_s⁺ - x⁻⁺), P = P_f + C (P_s⁺ - P⁻⁺) Cᵀ (Särkkä alg. 9.3)."""
    C = _gain(e.P_f, nxt.J, nxt.P_p)
    P = e.P_f + C @ (P_s - nxt.P_p) @ C.T
    return e.x_f + C @ (x_s - nxt.x_p), 0.5 * (P + P.T)


@dataclass(frozen=True, slots=True, kw_only=True)
class KalmanResult:
    """Batch output, each array (n,): smoothed and causal (filtered) estimates with their std.

    ``gauge_m`` and ``gauge_std_m`` are NaN: gauge is not observable by this model; so are the
    yaw and lateral bias fields when that bias is not estimated.
    """

    alignment_m: NDArray[np.float64]
    alignment_std_m: NDArray[np.float64]
    filtered_alignment_m: NDArray[np.float64]
    filtered_alignment_std_m: NDArray[np.float64]
    conicity: NDArray[np.float64]
    conicity_std: NDArray[np.float64]
    nis: NDArray[np.float64]
    yaw_bias_rad: NDArray[np.float64]
    yaw_bias_std_rad: NDArray[np.float64]
    lateral_bias_m: NDArray[np.float64]
    lateral_bias_std_m: NDArray[np.float64]
    gauge_m: NDArray[np.float64]
    gauge_std_m: NDArray[np.float64]


def kalman_smooth(
    params: KalmanParams,
    lateral_m: ArrayLike,
    yaw_rad: ArrayLike,
    s_m: ArrayLike | None = None,
) -> KalmanResult:
    """Forward filter and extended RTS smoother over a whole record.

    Parameters
    ----------
    lateral_m, yaw_rad : (n,) measured y_w [m] and ψ [rad]
    s_m : (n,) distances [m], whole spacings apart (gaps are bridged); default the uniform grid
    """
    y = np.asarray(lateral_m, dtype=np.float64)
    psi = np.asarray(yaw_rad, dtype=np.float64)
    s = params.spacing_m * np.arange(y.size) if s_m is None else np.asarray(s_m, dtype=float)
    if y.ndim != 1 or y.shape != psi.shape or y.shape != s.shape or y.size < 2:
        raise EstimatorError(
            'lateral_m, yaw_rad and s_m must be 1-D of equal length >= 2, got '
            f'{y.shape}, {psi.shape} and {s.shape}'
        )
    estimator = KalmanEstimator(replace(params, lag_samples=0))
    entries = [estimator._step(k, float(s[k]), float(y[k]), float(psi[k])) for k in range(y.size)]
    n, dim = y.size, params.dim
    xs = np.empty((n, dim))
    Ps = np.empty((n, dim, dim))
    xs[-1], Ps[-1] = entries[-1].x_f, entries[-1].P_f
    for k in range(n - 2, -1, -1):
        xs[k], Ps[k] = _backward(entries[k], entries[k + 1], xs[k + 1], Ps[k + 1])
    xf = np.array([e.x_f for e in entries])
    Pf = np.array([np.diag(e.P_f) for e in entries])
    g = params.conicity_index
    if g is not None:
        conicity, conicity_var = xs[:, g], Ps[:, g, g]
    else:
        conicity, conicity_var = np.full(n, params.vehicle.conicity), np.zeros(n)
    nan = np.full(n, math.nan)
    biases = []
    for index in (params.yaw_bias_index, params.lateral_bias_index):
        if index is None:
            biases.append((nan.copy(), nan.copy()))
        else:
            biases.append((xs[:, index].copy(), np.sqrt(np.maximum(Ps[:, index, index], 0.0))))
    (bias, bias_std), (lateral_bias, lateral_bias_std) = biases
    return KalmanResult(
        alignment_m=xs[:, _A].copy(),
        alignment_std_m=np.sqrt(np.maximum(Ps[:, _A, _A], 0.0)),
        filtered_alignment_m=xf[:, _A].copy(),
        filtered_alignment_std_m=np.sqrt(np.maximum(Pf[:, _A], 0.0)),
        conicity=conicity.copy(),
        conicity_std=np.sqrt(np.maximum(conicity_var, 0.0)),
        nis=np.array([e.nis for e in entries]),
        yaw_bias_rad=bias,
        yaw_bias_std_rad=bias_std,
        lateral_bias_m=lateral_bias,
        lateral_bias_std_m=lateral_bias_std,
        gauge_m=nan,
        gauge_std_m=nan.copy(),
    )


def kalman_batch(
    params: KalmanParams,
    lateral_m: NDArray[np.float64],
    yaw_rad: NDArray[np.float64],
    vertical_m: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Smoothed alignment, level (the measured vertical, unfiltered) and alignment std, (n,) each."""
    result = kalman_smooth(params, lateral_m, yaw_rad)
    level = np.asarray(vertical_m, dtype=np.float64).copy()
    return result.alignment_m, level, result.alignment_std_m


@dataclass(frozen=True, slots=True, kw_only=True)
class NisTest:
    """χ² test of the NIS: per-step two-sided bounds and the fraction of steps inside them.

    ``consistent`` if the mean NIS lies within the two-sided ``confidence`` bounds of
    χ²(N·dof)/N (widened by ``mean_tolerance``), the sharper test, and the fraction inside is
    not below the 0.1 % binomial quantile of the nominal fraction for N steps (a loose check
    that the NIS is not heavy-tailed; a two-test verdict at 95 % each would raise false alarms).
    ``mean_low`` and ``mean_high`` are the bounds of the mean.
    """

    dof: int
    lower: float
    upper: float
    fraction_inside: float
    mean: float
    mean_low: float
    mean_high: float
    consistent: bool


def nis_consistency(
    nis: ArrayLike, dof: int = 2, confidence: float = 0.95, mean_tolerance: float = 0.0
) -> NisTest:
    """Truth-free health test of a filter from its NIS sequence (n,) (Bar-Shalom et al. 2001, §5.4)."""
    values = np.asarray(nis, dtype=np.float64)
    values = values[np.isfinite(values)]
    if values.size < 10:
        raise EstimatorError(f'need at least 10 finite NIS values, got {values.size}')
    if not 0.5 < confidence < 1.0:
        raise EstimatorError(f'confidence must be in (0.5, 1), got {confidence!r}')
    tail = 0.5 * (1.0 - confidence)
    lower, upper = float(chi2.ppf(tail, dof)), float(chi2.ppf(1.0 - tail, dof))
    inside = float(np.mean((values >= lower) & (values <= upper)))
    n = values.size
    floor = float(binom.ppf(1e-3, n, confidence)) / n
    mean = float(values.mean())
    mean_low = float(chi2.ppf(tail, n * dof)) / n * (1.0 - mean_tolerance)
    mean_high = float(chi2.ppf(1.0 - tail, n * dof)) / n * (1.0 + mean_tolerance)
    return NisTest(
        dof=dof,
        lower=lower,
        upper=upper,
        fraction_inside=inside,
        mean=mean,
        mean_low=mean_low,
        mean_high=mean_high,
        consistent=inside >= floor and mean_low <= mean <= mean_high,
    )
