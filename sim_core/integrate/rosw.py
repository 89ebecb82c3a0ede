"""Compiled pieces of a Rosenbrock–W integrator with a block-diagonal W (ROS34PW2).

ROS34PW2 (Rang & Angermann, BIT 45, 2005): four stages, order 3 with an embedded order-2
solution, L-stable and stiffly accurate, and a *W-method*: it keeps order 3 with any matrix W in
place of the Jacobian (Hairer & Wanner, Solving ODEs II, §IV.7). That is what allows W to be
the Jacobian of the stiff part only: here block-diagonal, one dense block per group of states
(a wheelset's contact), the identity elsewhere, so those states are integrated explicitly while
the blocks get the stability of an implicit method for the price of a few small LU solves.

The stages are written in Hairer & Wanner's transformed variables (IV.7.25): with Γ = (γ_ij),
a = α Γ⁻¹, c = diag(1/γ) − Γ⁻¹, m = b Γ⁻¹,

    (I/(hγ) − W) u_i = f(t + α_i h, x + Σ_j a_ij u_j) + Σ_j (c_ij / h) u_j + γ_i h ∂f/∂t,

x_new = x + Σ m_i u_i and the error estimate Σ (m_i − m̂_i) u_i; γ_i = Σ_j γ_ij (the term in
∂f/∂t is that of the autonomous system with t as a state). No product W u is ever formed.

The caller owns the loop (its right-hand side is compiled inside it) and uses the pieces:
:func:`stage_state`, :func:`stage_rhs`, :func:`factor_blocks`, :func:`solve_blocks`,
:func:`combine`, :func:`error_norm`, :func:`step_factor`, :func:`hermite`. A compiled caller
cached with ``cache=True`` must compare :data:`VERSION` with its own copy at import, because
numba keys the cache on the caller's file only (see :mod:`sim_core.bogie.half_car_loops`).
"""

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = [
    'GAMMA',
    'N_STAGES',
    'ORDER',
    'VERSION',
    'combine',
    'error_norm',
    'factor_blocks',
    'hermite',
    'solve_blocks',
    'stage_rhs',
    'stage_state',
    'step_factor',
    'tableau',
]

Array = NDArray[np.float64]

#: Bump on any change of the compiled functions below (callers check it against their copy).
VERSION = 2

N_STAGES = 4
#: Order of the solution (the error estimate is of order ORDER - 1).
ORDER = 3
GAMMA = 4.3586652150845900e-01
# Rang & Angermann (2005), ROS34PW2: α_ij (strictly lower), γ_ij (lower, diagonal γ), b, b̂
_ALPHA = np.array(
    [
        [0.0, 0.0, 0.0, 0.0],
        [8.7173304301691801e-01, 0.0, 0.0, 0.0],
        [8.4457060015369423e-01, -1.1299064236484185e-01, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ]
)
_GAMMA = np.array(
    [
        [GAMMA, 0.0, 0.0, 0.0],
        [-8.7173304301691801e-01, GAMMA, 0.0, 0.0],
        [-9.0338057013044082e-01, 5.4180672388095326e-02, GAMMA, 0.0],
        [2.4212380706095346e-01, -1.2232505839045147e00, 5.4526025533510214e-01, GAMMA],
    ]
)
_B = np.array(
    [2.4212380706095346e-01, -1.2232505839045147e00, 1.5452602553351020e00, 4.3586652150845900e-01]
)
_B_HAT = np.array(
    [3.7810903145819369e-01, -9.6042292212423178e-02, 5.0e-01, 2.1793326075422950e-01]
)


def tableau() -> dict[str, Array]:
    """The method in the original (α, γ, b, b̂) and the transformed (a, c, m, e) variables."""
    inverse = np.linalg.inv(_GAMMA)
    return {
        'alpha': _ALPHA.copy(),
        'gamma': _GAMMA.copy(),
        'b': _B.copy(),
        'b_hat': _B_HAT.copy(),
        'a': _ALPHA @ inverse,
        'c': np.diag(1.0 / np.diag(_GAMMA)) - inverse,
        'm': _B @ inverse,
        'e': (_B - _B_HAT) @ inverse,
        'alpha_sum': _ALPHA.sum(axis=1),
        'gamma_sum': _GAMMA.sum(axis=1),
    }


_T = tableau()
_TA, _TC, _TM, _TE = _T['a'], _T['c'], _T['m'], _T['e']
_ALPHA_SUM, _GAMMA_SUM = _T['alpha_sum'], _T['gamma_sum']
for _table in (_TA, _TC, _TM, _TE, _ALPHA_SUM, _GAMMA_SUM):
    _table.flags.writeable = False


@njit(cache=True, error_model='numpy', inline='always')
def stage_state(x: Array, u: Array, stage: int, h: float, out: Array) -> float:
    """out = x + Σ_j a_ij u_j, the state of ``stage``; returns its time offset α_i h."""
    for j in range(x.shape[0]):
        acc = x[j]
        for m in range(stage):
            acc += _TA[stage, m] * u[m, j]
        out[j] = acc
    return float(_ALPHA_SUM[stage] * h)


@njit(cache=True, error_model='numpy', inline='always')
def stage_rhs(f: Array, f_t: Array, u: Array, stage: int, h: float, out: Array) -> None:
    """out = f + Σ_j (c_ij / h) u_j + γ_i h f_t, the right side of the stage's linear system."""
    g_h = _GAMMA_SUM[stage] * h
    for j in range(f.shape[0]):
        acc = f[j] + g_h * f_t[j]
        for m in range(stage):
            acc += _TC[stage, m] / h * u[m, j]
        out[j] = acc


@njit(cache=True, error_model='numpy', inline='always')
def factor_blocks(jac: Array, n_q: int, h: float, lu: Array, piv: NDArray[np.int64]) -> bool:
    """LU (partial pivoting) of the reduced I/(hγ) - J_b of every block b of ``jac``.

    A block (m, m) orders its states as n_q positions, their n_q rates, then m - 2 n_q
    first-order states, and its first n_q rows must be q̇ = v (J = [0 I 0]). With σ = 1/(hγ)
    the positions are eliminated, u_q = (r_q + u_v)/σ, leaving for (u_v, u_r) the matrix
    σ I - J[n_q:, n_q:] - J[n_q:, :n_q] E/σ (E putting u_v in the position columns), of size
    m - n_q, stored in ``lu`` (n_blocks, m - n_q, m - n_q). Returns False if one is singular.
    """
    n_blocks, size = jac.shape[0], jac.shape[1] - n_q
    sigma = 1.0 / (h * GAMMA)
    for b in range(n_blocks):
        for r in range(size):
            for c in range(size):
                lu[b, r, c] = -jac[b, n_q + r, n_q + c]
            for c in range(n_q):
                lu[b, r, c] -= jac[b, n_q + r, c] / sigma
            lu[b, r, r] += sigma
        for k in range(size):
            p = k
            big = abs(lu[b, k, k])
            for r in range(k + 1, size):
                if abs(lu[b, r, k]) > big:
                    big = abs(lu[b, r, k])
                    p = r
            piv[b, k] = p
            if big == 0.0 or not np.isfinite(big):
                return False
            if p != k:
                for c in range(size):
                    tmp = lu[b, k, c]
                    lu[b, k, c] = lu[b, p, c]
                    lu[b, p, c] = tmp
            inv = 1.0 / lu[b, k, k]
            for r in range(k + 1, size):
                factor = lu[b, r, k] * inv
                lu[b, r, k] = factor
                for c in range(k + 1, size):
                    lu[b, r, c] -= factor * lu[b, k, c]
    return True


@njit(cache=True, error_model='numpy', inline='always')
def solve_blocks(
    jac: Array, n_q: int, lu: Array, piv: NDArray[np.int64], index: NDArray[np.int64],
    h: float, rhs: Array, out: Array,
) -> None:  # fmt: skip
    """out = (I/(hγ) - W)⁻¹ rhs: the states ``index[b]`` through block b (:func:`factor_blocks`),
    the others (W = 0 there: explicit) times hγ."""
    hg = h * GAMMA
    for j in range(rhs.shape[0]):
        out[j] = hg * rhs[j]
    n_blocks, size = index.shape[0], index.shape[1] - n_q
    for b in range(n_blocks):  # (u_v, u_r) in place on their entries of out
        for r in range(size):
            acc = rhs[index[b, n_q + r]]
            for c in range(n_q):
                acc += jac[b, n_q + r, c] * hg * rhs[index[b, c]]
            out[index[b, n_q + r]] = acc
        for k in range(size):  # the row swaps of the factorisation, in order
            p = piv[b, k]
            if p != k:
                tmp = out[index[b, n_q + k]]
                out[index[b, n_q + k]] = out[index[b, n_q + p]]
                out[index[b, n_q + p]] = tmp
        for r in range(size):
            acc = out[index[b, n_q + r]]
            for c in range(r):
                acc -= lu[b, r, c] * out[index[b, n_q + c]]
            out[index[b, n_q + r]] = acc
        for r in range(size - 1, -1, -1):
            acc = out[index[b, n_q + r]]
            for c in range(r + 1, size):
                acc -= lu[b, r, c] * out[index[b, n_q + c]]
            out[index[b, n_q + r]] = acc / lu[b, r, r]
        for c in range(n_q):
            out[index[b, c]] = hg * (rhs[index[b, c]] + out[index[b, n_q + c]])


@njit(cache=True, error_model='numpy', inline='always')
def combine(x: Array, u: Array, x_new: Array, err: Array) -> None:
    """x_new = x + Σ m_i u_i and the local error estimate err = Σ (m_i - m̂_i) u_i."""
    for j in range(x.shape[0]):
        acc = x[j]
        e = 0.0
        for m in range(N_STAGES):
            acc += _TM[m] * u[m, j]
            e += _TE[m] * u[m, j]
        x_new[j] = acc
        err[j] = e


@njit(cache=True, error_model='numpy', inline='always')
def error_norm(err: Array, x: Array, x_new: Array, rtol: float, atol: Array) -> float:
    """RMS of err / (atol + rtol max(|x|, |x_new|)); inf if x_new is not finite."""
    total = 0.0
    for j in range(err.shape[0]):
        if not np.isfinite(x_new[j]):
            return np.inf
        ratio = err[j] / (atol[j] + rtol * max(abs(x[j]), abs(x_new[j])))
        total += ratio * ratio
    return float(np.sqrt(total / err.shape[0]))


@njit(cache=True, error_model='numpy', inline='always')
def step_factor(err: float, err_old: float, accepted_before: bool) -> float:
    """h_new / h: PI control (Gustafsson) on the order-2 estimate, bounded to [0.2, 5].

    After a rejection or at the start (``accepted_before`` False) the elementary controller.
    """
    err = max(err, 1e-10)
    if accepted_before:
        fac = 0.9 * err ** (-0.7 / ORDER) * max(err_old, 1e-10) ** (0.4 / ORDER)
    else:
        fac = 0.9 * err ** (-1.0 / ORDER)
    return float(min(5.0, max(0.2, fac)))


@njit(cache=True, error_model='numpy', inline='always')
def hermite(
    x0: Array, f0: Array, x1: Array, f1: Array, h: float, theta: float, out: Array, offset: int
) -> None:
    """Cubic Hermite interpolant at t0 + θh from states and derivatives at both ends.

    Writes ``x0.shape[0]`` values into ``out[offset:]`` (a row of an output array, flattened).
    """
    t2 = theta * theta
    h00 = (1.0 + 2.0 * theta) * (1.0 - theta) ** 2
    h10 = theta * (1.0 - theta) ** 2
    h01 = t2 * (3.0 - 2.0 * theta)
    h11 = t2 * (theta - 1.0)
    for j in range(x0.shape[0]):
        out[offset + j] = h00 * x0[j] + h * h10 * f0[j] + h01 * x1[j] + h * h11 * f1[j]
