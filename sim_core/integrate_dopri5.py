"""Compiled pieces of the Dormand–Prince 5(4) integrator (DOPRI5), for loops that own their RHS.

Dormand & Prince (1980) RK5(4)7FM: FSAL, error per step e = h Σ (b_j - b*_j) k_j in the RMS
norm scaled by atol + rtol max(|x|, |x_new|), PI step control as in Hairer's DOPRI5 (β = 0.04),
and the continuous extension of order 4 (Hairer, Nørsett & Wanner, Solving ODEs I, §II.6; the
interpolant scipy's RK45 uses too). The caller compiles its right-hand side into its loop and
calls :func:`stage_state`, :func:`error_norm`, :func:`step_factor` and :func:`dense`; a caller
cached with ``cache=True`` compares :data:`VERSION` with its own copy at import (numba keys the
cache on the caller's file only).
"""

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ['N_STAGES', 'VERSION', 'dense', 'error_norm', 'stage_state', 'step_factor']

Array = NDArray[np.float64]

#: Bump on any change of the compiled functions below (callers check it against their copy).
VERSION = 1

N_STAGES = 7
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
        [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
    ]
)
_E = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])
# continuous extension: x(t + θh) = x + h Σ_j k_j (P_j1 θ + P_j2 θ² + P_j3 θ³ + P_j4 θ⁴)
_P = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [
            0.0,
            127303824393 / 49829197408,
            -318862633887 / 49829197408,
            701980252875 / 199316789632,
        ],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)
for _table in (_C, _A, _E, _P):
    _table.flags.writeable = False


@njit(cache=True, error_model='numpy', inline='always')
def stage_state(x: Array, k: Array, stage: int, h: float, out: Array) -> float:
    """out = x + h Σ_m a_sm k_m, the state of ``stage`` (6: the new solution); returns c_s h."""
    for j in range(x.shape[0]):
        acc = x[j]
        for m in range(stage):
            acc += h * _A[stage, m] * k[m, j]
        out[j] = acc
    return _C[stage] * h


@njit(cache=True, error_model='numpy', inline='always')
def error_norm(k: Array, h: float, x: Array, x_new: Array, rtol: float, atol: Array) -> float:
    """RMS of h Σ e_m k_m / (atol + rtol max(|x|, |x_new|)); inf if x_new is not finite."""
    total = 0.0
    for j in range(x.shape[0]):
        if not np.isfinite(x_new[j]):
            return np.inf
        e_j = 0.0
        for m in range(N_STAGES):
            e_j += _E[m] * k[m, j]
        ratio = h * e_j / (atol[j] + rtol * max(abs(x[j]), abs(x_new[j])))
        total += ratio * ratio
    return float(np.sqrt(total / x.shape[0]))


@njit(cache=True, error_model='numpy', inline='always')
def step_factor(err: float, err_old: float) -> float:
    """h_new / h after an accepted step (PI control, DOPRI5's β = 0.04), bounded to [0.2, 10];
    with err > 1 (rejected) the elementary factor, at most 1."""
    fac11 = max(err, 1e-10) ** 0.17
    if err > 1.0:
        return 1.0 / min(5.0, fac11 / 0.9)
    fac = fac11 / err_old**0.04 / 0.9
    return 1.0 / min(5.0, max(0.1, fac))


@njit(cache=True, error_model='numpy', inline='always')
def dense(x: Array, k: Array, h: float, theta: float, out: Array) -> None:
    """out = the continuous extension at t + θh of the step from x with stages k."""
    for j in range(x.shape[0]):
        acc = 0.0
        for m in range(N_STAGES):
            acc += k[m, j] * (
                theta * (_P[m, 0] + theta * (_P[m, 1] + theta * (_P[m, 2] + theta * _P[m, 3])))
            )
        out[j] = x[j] + h * acc
