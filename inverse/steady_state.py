"""The steady state of a time-invariant Kalman filter and RTS smoother (the gains and
covariances :mod:`inverse.kalman_state_space` runs with).

The discrete model z_{k+1} = Φ z_k + q_k, m_k = H z_k + r_k (Q, R the covariances of q, r):
its steady predicted covariance from the discrete Riccati equation, solved by the
structure-preserving doubling algorithm; the filter gain K, the inverse innovation covariance of
the first two measured channels (y, ψ: the NIS's, 2 degrees of freedom whatever else is
measured), the smoother gain J = P_f Φᵀ P_p⁺ (pseudo-inverse: states the measurement does not
excite have no variance), and the smoothed standard deviation of one state along the record.

References: Chu, Fan & Lin, Linear Algebra Appl. 396 (2005); Anderson & Moore, Optimal
Filtering (1979), §4.4 and §7.2; Särkkä, Bayesian Filtering and Smoothing (2013), ch. 8.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from inverse.errors import EstimatorError

__all__ = ['DiscreteModel', 'SteadyState', 'smoothed_std', 'steady_state']

Array = NDArray[np.float64]
_RICCATI_TOL = 1e-12
_DOUBLING_STEPS = 100


@dataclass(frozen=True, slots=True)
class DiscreteModel:
    """Φ, Q, H, R of the discrete model and the index of the alignment in its state."""

    Phi: Array  # (m, m)
    Q: Array  # (m, m)
    H: Array  # (p, m): y, ψ and the extra sensors
    R: Array  # (p, p)
    alignment: int  # index of a in z


@dataclass(frozen=True, slots=True)
class SteadyState:
    """The converged gains and covariances of the filter and the smoother."""

    K: Array  # (m, p) gain
    S_inv: Array  # (2, 2) inverse innovation covariance of y and ψ (the NIS's, 2 dof)
    J: Array  # (m, m) smoother gain
    P_f: Array  # (m, m) filtered covariance
    P_p: Array  # (m, m) predicted covariance


def _predicted_covariance(model: DiscreteModel) -> Array:
    """Steady predicted covariance P = Φ P (I + Hᵀ R⁻¹ H P)⁻¹ Φᵀ + Q by the structure-preserving
    doubling algorithm (Chu, Fan & Lin, Linear Algebra Appl. 396, 2005): X = Aᵀ X (I + G X)⁻¹ A + W
    with A = Φᵀ, G = Hᵀ R⁻¹ H, W = Q; it converges quadratically, in tens of steps where the
    Riccati recursion needs thousands (the track prior's long correlation length)."""
    A = model.Phi.T.copy()
    G = model.H.T @ np.linalg.solve(model.R, model.H)
    W = model.Q.copy()
    eye = np.eye(A.shape[0])
    for _ in range(_DOUBLING_STEPS):
        M = eye + G @ W
        A_next = A @ np.linalg.solve(M, A)
        G_next = G + A @ np.linalg.solve(M, G) @ A.T
        W_next = W + A.T @ W @ np.linalg.solve(M, A)
        W_next = 0.5 * (W_next + W_next.T)
        change = np.max(np.abs(W_next - W)) / max(np.max(np.abs(W_next)), 1e-300)
        A, G, W = A_next, 0.5 * (G_next + G_next.T), W_next
        if change < _RICCATI_TOL:
            break
    P = W
    S = model.H @ P @ model.H.T + model.R
    K = P @ model.H.T @ np.linalg.inv(S)
    residual = model.Phi @ (P - K @ S @ K.T) @ model.Phi.T + model.Q - P
    diagonal = np.diag(P)
    live = diagonal > 0.0
    if (
        not np.all(np.isfinite(P))
        or np.max(np.abs(np.diag(residual))[live] / diagonal[live]) > 1e-6
    ):
        raise EstimatorError('the Kalman filter did not converge to a steady state')
    return P


def steady_state(model: DiscreteModel) -> SteadyState:
    """Converged predicted covariance, gains and the smoother gain."""
    Phi, H, R = model.Phi, model.H, model.R
    P = _predicted_covariance(model)
    S = H @ P @ H.T + R
    K = P @ H.T @ np.linalg.inv(S)
    P_f = P - K @ S @ K.T
    J = P_f @ Phi.T @ np.linalg.pinv(P, rcond=1e-13, hermitian=True)
    S_inv = np.asarray(np.linalg.inv(S[:2, :2]), dtype=np.float64)
    return SteadyState(K=K, S_inv=S_inv, J=J, P_f=P_f, P_p=P)


def smoothed_std(steady: SteadyState, index: int, n: int) -> Array:
    """Var of state ``index`` (n,) from the RTS covariance recursion run back from the end,
    P_s,k = P_f + J (P_s,k+1 - P_p) Jᵀ, until it settles (slowly varying states such as the
    biases settle only over the record, so the recursion runs as long as it changes)."""
    P_f, P_p, J = steady.P_f, steady.P_p, steady.J
    variance = np.empty(n)
    P_s = P_f.copy()
    variance[-1] = P_s[index, index]
    for k in range(n - 2, -1, -1):
        P_s = P_f + J @ (P_s - P_p) @ J.T
        variance[k] = P_s[index, index]
        if abs(variance[k] - variance[k + 1]) <= _RICCATI_TOL * variance[k]:
            variance[:k] = variance[k]
            break
    return np.sqrt(np.maximum(variance, 0.0))
