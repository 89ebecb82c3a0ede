"""Compiled implicit–explicit (IMEX) loop of the half car, ``method='imex'`` of
:func:`sim_core.bogie.half_car_fast.simulate_fast`: the full model of :mod:`sim_core.bogie.half_car`, not a
reduced one, with a step that is held neither by the stiff contact modes nor by the table.

The method is ARK4(3)6L[2]SA (:mod:`sim_core.integrate.ark436`) applied to the exact split
f = f_I + f_E of the half car's right-hand side with the linear implicit part
f_I(x) = W (x - x_n): W holds the Jacobian of each wheelset's own states (y, z, φ, ψ, their
rates, β; forward differences of the contact plus the exact suspension terms, refreshed every
:data:`JACOBIAN_EVERY` steps and after a rejection), where every stiff mode lives (spin creep
≈ -1930 1/s, Hertz vertical ≈ ±1670i, Hertz roll, creep-damped lateral and yaw ≈ -720 at
30 m/s); f_E = f - f_I is the rest (its eigenvalues stay below ≈ 75 1/s, measured). Because the
split is exact, the order does not depend on how well W approximates the Jacobian (unlike a
Rosenbrock–W method's): W only takes the stiff modes out of the explicit part. A stage is one
solve (I - hγW) D_i = h Σ_j (a^E_ij f_E,j + a^I_ij f_I,j) per wheelset block (explicit 5 × 5
inverses of the blocks reduced by q̇ = v, once per step) and one right-hand side: six
right-hand sides per step (five stages and the end, the next step's first stage). The error
estimate is filtered through (I - hγW)⁻¹ (Hairer & Wanner's remedy for an embedded method that
does not damp stiff modes). Rows are quintic Hermite in the positions (q, q̇, q̈ at both ends),
cubic in the rest; the events and their location are those of :mod:`sim_core.bogie.half_car_loops`.

Contact-table kinks. The table is interpolated linearly on a 10 µm grid; where the contact point
jumps (near |u| = 1.73 mm on DTU's 1:40 table) its columns bend sharply over a few cells, and a
step that straddles a bend makes an error of order h whatever the method (measured with fixed
steps of 1, 2, 4 ms: 1.2e-7, 4.7e-7, 9.0e-7 m in lateral; a 21-cell smoothing of the table
takes that to 5e-9, 4.9e-8, 1.8e-7 m but moves the model by 8e-6 m, a 3-cell one by 1.9e-7 m
without helping). :func:`kink_cells` marks the bends; before each step every wheel's distance
to the next marked cell along its relative velocity limits the step, so that it ends where
the bend begins, and inside marked cells a step moves a wheel by at most
:data:`CELLS_PER_STEP` cells.

Tolerances, by measurement. At :func:`~sim_core.bogie.half_car.state_atol` the steps stay near 1.8 ms
whatever the order: the estimate is led by β, then by the wheelsets' roll, yaw and vertical
rates, i.e. by the stiff modes the L-stable implicit part damps instead of resolving. Their
tolerances are loosened (:func:`default_atol`), rtol is :data:`DEFAULT_RTOL`, the longest step
:data:`MAX_STEP_S` (at 20 ms steps the error on the bench case rises to 1.0e-6 m).

Measured (``bench/half_car.py --json --repeat 5 --method imex``: seed-002 case, 2 mm alignment at
20 m, 30 m/s, DTU's RSGEO 1:40 table; 20 s): 3 315 steps (6.0 ms
mean; DOPRI5 20 340), 23 626 right-hand sides, ≈ 5.3 µs per step: 1130 simulated s per wall s
and 1130 per CPU s at load 1.3 (1107 / 1116 at load 5.4; DOPRI5 463 at load 1.5); 4.3e-7 m from
the solve_ivp reference over 10 s. That holds on this case
only. Over 10 s of harder cases, against a DOPRI5 run at rtol 1e-9 on the same (sampled) rails:
the seed sinusoid at 60 m/s 1.3e-6 m, the German-low track of
``config/cases/german_low_30_half_car.yaml`` (seed 7) at 30 m/s 1.5e-6 m and at 60 m/s 9.1e-6 m
(the default DOPRI5 and ROS34PW2 stay within 4e-7 m of the solve_ivp reference on the sinusoid
at 60 m/s; on the German track every compiled run differs from solve_ivp's exact rails by
1-3e-6 m through its sampled ones). The loss is in the wheelsets' roll-rate tolerance: the
lightly damped Hertz roll mode reaches the lateral motion through the gyroscopic yaw moment
I Ω φ̇ (∝ V). With 1e-5 rad/s on the roll rates and 3e-5 on the vertical and yaw rates
(``atol`` argument) the four cases come to 3.7e-7 (2 054 steps over 10 s, ≈ 875× CPU at load
10), 8.1e-7, 7.3e-7 (roll rates alone) and 9.6e-7 m: within 1e-6 m, but not at 1000×. Not kept,
measured: ARK3(2)4L[2]SA (5e-6 m at 4 200 steps), a step kept while the controller would grow
it by < 20 % (to reuse the factorisation: 40 % more steps).

``m`` bundles the model as in :mod:`sim_core.bogie.half_car_loops`. Returns (rows written, reason
index, t_stop, s_stop, steps, evaluations); a refresh of W counts as 9 evaluations (18 wheelset
contacts).
"""

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sim_core.bogie import half_car_kernel, half_car_loops
from sim_core.bogie.half_car import HalfCarContact, state_atol
from sim_core.integrate import ark436
from sim_core.integrate import rosw as integrate_rosw
from sim_core.integrate.callee_versions import check_callee_versions

__all__ = [
    'CELLS_PER_STEP',
    'DEFAULT_RTOL',
    'JACOBIAN_EVERY',
    'KINK_FACTOR',
    'MAX_STEP_S',
    'default_atol',
    'integrate_imex_run',
    'kink_cells',
]

Array = NDArray[np.float64]

# numba keys the cache of this file's functions on this file only: a change of a compiled callee
# must come with its new VERSION here (the check below fails until it does).
check_callee_versions(
    'sim_core.bogie.half_car_imex',
    (
        (ark436, 1),
        (half_car_kernel, 5),
        (half_car_loops, 1),
        (integrate_rosw, 2),
    ),
)

_FLAGS = {'nsz', 'arcp', 'contract', 'afn', 'reassoc'}  # fast-math, keeping the NaN/Inf checks

#: A table node is a kink where the second difference of one of its columns exceeds this many
#: times that column's median second difference (:func:`kink_cells`).
KINK_FACTOR = 10000.0
#: Steps between refreshes of W (and after a rejection).
JACOBIAN_EVERY = 8
#: Cells a wheel may move per step inside a kink.
CELLS_PER_STEP = 5.0
#: Default relative tolerance of ``imex`` (with :func:`default_atol`; the module doc gives the
#: measurements behind both).
DEFAULT_RTOL = 3e-5
#: Default longest step of ``imex`` [s].
MAX_STEP_S = 1.2e-2

_GAMMA = ark436.GAMMA


_T = ark436.tableau()
_AE, _AI, _C, _B = _T['a_e'], _T['a_i'], _T['c'], _T['b']
_BE = _T['b'] - _T['b_hat']
for _table in (_AE, _AI, _C, _B, _BE):
    _table.flags.writeable = False


def default_atol() -> Array:
    """Absolute tolerances (30,) of ``imex``: 3e-8 on positions [m, rad], 3e-5 on rates [m/s,
    rad/s], 1e-4 rad/s on the wheelsets' vertical, roll and yaw rates and 1e-2 rad/s on β.

    Those fast states are the stiff contact modes, which the L-stable implicit part damps
    instead of resolving; their looser tolerances let the step follow the lateral motion.
    """
    atol = state_atol(3e-8, 3e-5)
    for i in range(2):
        atol[14 + 4 * i + 1 : 14 + 4 * i + 4] = 1e-4
    atol[28:] = 1e-2
    return atol


def kink_cells(contact: HalfCarContact, factor: float = KINK_FACTOR) -> NDArray[np.uint8]:
    """(2, n - 1) flags of the table cells of each wheel (left, right) next to a kink node, a
    node where a column's second difference exceeds ``factor`` times its median."""
    flags = np.zeros((2, contact.left.shape[0] - 1), dtype=np.uint8)
    for side, table in enumerate((contact.left, contact.right)):
        node = np.zeros(table.shape[0], dtype=bool)
        for col in range(table.shape[1]):
            second = np.abs(np.diff(table[:, col], 2))
            floor = max(float(np.median(second)), 1e-12 * float(np.max(np.abs(table[:, col]))))
            node[1:-1] |= second > factor * floor
        (k,) = np.nonzero(node)
        flags[side, k[k < flags.shape[1]]] = 1
        flags[side, k[k > 0] - 1] = 1
    return flags


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def _kink_limit(t: float, x: Array, h: float, m: Any, rough: Any, cells: float) -> float:
    """The step from (t, x) no longer than h that ends where a wheel enters a kink cell, or moves
    it by ``cells`` cells inside one (relative velocities at t)."""
    par, trk, v0, acc = m[10], m[11], m[12], m[13]
    u0, inv_step = m[8], m[9]
    n_cell = rough.shape[1]
    s_lead = v0 * t + 0.5 * acc * t * t
    v = v0 + acc * t
    limit = h
    for i in range(2):
        s_i = s_lead - i * par[5]
        left, right = half_car_kernel.rails_at(s_i, trk, m[14], m[15], m[16])
        left2, right2 = half_car_kernel.rails_at(s_i + 1e-3, trk, m[14], m[15], m[16])
        for side in range(2):
            rail = left if side == 0 else right
            rail_rate = v * ((left2 if side == 0 else right2) - rail) * 1e3
            pos = (x[4 * i] - rail - u0) * inv_step
            rate = (x[14 + 4 * i] - rail_rate) * inv_step  # cells per second
            speed = abs(rate)
            if speed * limit <= 0.5:
                continue
            k = min(max(math.floor(pos), 0), n_cell - 1)
            if rough[side, k]:
                limit = min(limit, cells / speed)
                continue
            direction = 1 if rate > 0.0 else -1
            for j in range(1, int(speed * limit) + 2):
                kk = k + direction * j
                if kk < 0 or kk >= n_cell:
                    break
                if rough[side, kk]:
                    distance = abs((kk if direction > 0 else kk + 1) - pos)
                    limit = min(limit, (distance if distance > 0.05 else cells) / speed)
                    break
    return limit


@njit(cache=True, error_model='numpy', fastmath=_FLAGS, inline='always')
def _interpolate(
    x0: Array, f0: Array, x1: Array, f1: Array, h: float, theta: float, out: Array
) -> None:
    """The state at t0 + θh: quintic Hermite in the positions q (their rates and accelerations
    q̇, q̈ are states and derivatives at both ends), cubic Hermite in the other states."""
    t2 = theta * theta
    t3 = t2 * theta
    t4 = t3 * theta
    t5 = t4 * theta
    q0 = 1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5
    q1 = 10.0 * t3 - 15.0 * t4 + 6.0 * t5
    d0 = theta - 6.0 * t3 + 8.0 * t4 - 3.0 * t5
    d1 = -4.0 * t3 + 7.0 * t4 - 3.0 * t5
    a0 = 0.5 * t2 - 1.5 * t3 + 1.5 * t4 - 0.5 * t5
    a1 = 0.5 * t3 - t4 + 0.5 * t5
    hh = h * h
    for j in range(14):
        out[j] = (
            q0 * x0[j] + q1 * x1[j] + h * (d0 * x0[14 + j] + d1 * x1[14 + j])
            + hh * (a0 * f0[14 + j] + a1 * f1[14 + j])
        )  # fmt: skip
    c00 = (1.0 + 2.0 * theta) * (1.0 - theta) ** 2
    c10 = theta * (1.0 - theta) ** 2
    c01 = t2 * (3.0 - 2.0 * theta)
    c11 = t2 * (theta - 1.0)
    for j in range(14, x0.shape[0]):
        out[j] = c00 * x0[j] + h * c10 * f0[j] + c01 * x1[j] + h * c11 * f1[j]


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def _stiff_blocks(t: float, x: Array, forces: Array, m: Any, index: Any, jac: Array) -> None:
    """W: jac (2, 9, 9), each wheelset's Jacobian in its own states (y, z, φ, ψ, their rates,
    β), the contact by forward differences of :func:`sim_core.bogie.half_car_kernel.wheelset_forces`
    (steps 1e-8 on positions, 1e-6 on rates and β) plus the exact suspension terms within the
    block; ``forces`` are those at (t, x). An ARK's order does not depend on W (module doc)."""
    mass, stiffness, damping = m[0], m[5], m[6]
    probe = x.copy()
    moved = np.empty((2, 5))
    scratch = np.empty((2, 2, 5))
    for i in range(2):
        for r in range(9):
            for c in range(9):
                jac[i, r, c] = 0.0
        for r in range(4):
            jac[i, r, 4 + r] = 1.0
            d = 4 * i + r
            for c in range(4):
                jac[i, 4 + r, c] = -stiffness[d, 4 * i + c] / mass[d]
                jac[i, 4 + r, 4 + c] = -damping[d, 4 * i + c] / mass[d]
        for c in range(9):
            delta = 1e-8 if c < 4 else 1e-6
            j = index[i, c]
            probe[j] = x[j] + delta
            half_car_kernel.wheelset_forces(
                i, t, probe, m[7], m[8], m[9], m[10], m[11], m[12], m[13], m[14], m[15], m[16],
                moved, scratch,
            )  # fmt: skip
            probe[j] = x[j]
            for r in range(4):
                jac[i, 4 + r, c] += (moved[i, r] - forces[i, r]) / delta / mass[4 * i + r]
            jac[i, 8, c] = (moved[i, 4] - forces[i, 4]) / delta


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def _invert_blocks(jac: Array, hg: float, inv: Array) -> bool:
    """inv[b] = the inverse of each block's reduced I/(hγ) - W_b (positions eliminated, as in
    :func:`sim_core.integrate.rosw.factor_blocks`), by Gauss–Jordan with partial pivoting;
    False if one is singular."""
    sigma = 1.0 / hg
    work = np.empty((5, 10))
    for b in range(2):
        for r in range(5):
            for c in range(5):
                work[r, c] = -jac[b, 4 + r, 4 + c] - (jac[b, 4 + r, c] * hg if c < 4 else 0.0)
                work[r, 5 + c] = 1.0 if r == c else 0.0
            work[r, r] += sigma
        for k in range(5):
            p = k
            for r in range(k + 1, 5):
                if abs(work[r, k]) > abs(work[p, k]):
                    p = r
            if work[p, k] == 0.0 or not np.isfinite(work[p, k]):
                return False
            if p != k:
                for c in range(10):
                    work[k, c], work[p, c] = work[p, c], work[k, c]
            pivot = 1.0 / work[k, k]
            for c in range(10):
                work[k, c] *= pivot
            for r in range(5):
                if r != k:
                    factor = work[r, k]
                    for c in range(10):
                        work[r, c] -= factor * work[k, c]
        for r in range(5):
            for c in range(5):
                inv[b, r, c] = work[r, 5 + c]
    return True


@njit(cache=True, error_model='numpy', fastmath=_FLAGS, inline='always')
def _solve(
    jac: Array, inv: Array, index: NDArray[np.int64], hg: float, rhs: Array, out: Array,
    reduced: Array,
) -> None:  # fmt: skip
    """out = (I/(hγ) - W)⁻¹ rhs with the inverses of :func:`_invert_blocks` (the states outside
    the blocks, where W = 0: hγ rhs); ``reduced`` (5,) is scratch."""
    for j in range(30):
        out[j] = hg * rhs[j]
    for b in range(2):
        for r in range(5):  # the positions eliminated: u_q = hγ (r_q + u_v)
            acc = rhs[index[b, 4 + r]]
            for c in range(4):
                acc += jac[b, 4 + r, c] * hg * rhs[index[b, c]]
            reduced[r] = acc
        for r in range(5):
            acc = 0.0
            for c in range(5):
                acc += inv[b, r, c] * reduced[c]
            out[index[b, 4 + r]] = acc
        for c in range(4):
            out[index[b, c]] = hg * (rhs[index[b, c]] + out[index[b, 4 + c]])


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def integrate_imex_run(
    x0: Array, m: Any, t_end: float, s_spacing: float, out: Array, rtol: float, atol: Array,
    h_max: float, max_steps: int, index: NDArray[np.int64], jacobian_every: int, rough: Any,
    cells: float,
) -> tuple[int, int, float, float, int, int]:  # fmt: skip
    """ARK4(3)6L[2]SA from x0 over [0, t_end], rows of ``out`` at s = k ``s_spacing``; W
    refreshed every ``jacobian_every`` steps and after a rejection (see the module doc)."""
    n = 30  # literal sizes, and the tableau as frozen globals, let the stage loops unroll
    x, x1, xs = x0.copy(), np.empty(n), np.empty(n)
    f0, f1, right, d, err = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    fk, fi = np.zeros((6, n)), np.zeros((6, n))  # f and f_I = W D at the stages
    forces, forces1, forces_s = np.zeros((2, 5)), np.zeros((2, 5)), np.zeros((2, 5))
    diag, diag1, diag_s = np.zeros((2, 2, 5)), np.zeros((2, 2, 5)), np.zeros((2, 2, 5))
    jac = np.zeros((2, 9, 9))
    inv, reduced = np.zeros((2, 5, 5)), np.zeros(5)
    starts = np.zeros(2)
    v0, acc = m[12], m[13]
    reason = half_car_loops.start(x, m, f0, forces, diag, starts)
    nfev, written, steps, t = 1, 0, 0, 0.0
    if out.shape[0] > 0:
        out[0, :] = x
        written = 1
    if reason != 0:
        return written, reason, 0.0, 0.0, 0, nfev
    h_ctrl = min(1e-3, h_max, t_end)  # the controller's step; a kink may shorten the next one
    err_old, controlled, age = 1.0, False, jacobian_every
    h_factored = -1.0  # the h of the current factorisation (-1: none)
    factored = False
    while t < t_end * (1.0 - 1e-14):
        if steps >= max_steps:
            reason = 5
            break
        h = _kink_limit(t, x, min(h_ctrl, t_end - t), m, rough, cells)
        if age >= jacobian_every:
            _stiff_blocks(t, x, forces, m, index, jac)
            nfev += 9
            age = 0
            h_factored = -1.0
        norm = np.inf
        if h != h_factored:
            factored = _invert_blocks(jac, h * _GAMMA, inv)
            h_factored = h
        if factored:
            hg = h * _GAMMA
            fk[0, :] = f0
            fi[0, :] = 0.0
            for stage in range(1, 6):
                for j in range(n):  # right side of (I/(hγ) - W) D = Σ (a_e f_E + a_i f_I) / γ
                    s = 0.0
                    for k in range(stage):
                        s += _AE[stage, k] * fk[k, j] + (_AI[stage, k] - _AE[stage, k]) * fi[k, j]
                    right[j] = s / _GAMMA
                _solve(jac, inv, index, hg, right, d, reduced)
                for j in range(n):  # f_I = W D = D/(hγ) - right, from the solved system
                    fi[stage, j] = d[j] / hg - right[j]
                    xs[j] = x[j] + d[j]
                half_car_loops.rhs_at(t + _C[stage] * h, xs, m, fk[stage], forces_s, diag_s)
                nfev += 1
            for j in range(n):
                s_new = 0.0
                e_j = 0.0
                for k in range(6):
                    s_new += _B[k] * fk[k, j]
                    e_j += _BE[k] * fk[k, j]
                x1[j] = x[j] + h * s_new
                right[j] = e_j / _GAMMA  # filtered: (I - hγW)⁻¹ h Σ (b - b̂) f
            _solve(jac, inv, index, hg, right, err, reduced)
            norm = integrate_rosw.error_norm(err, x, x1, rtol, atol)
        if norm <= 1.0:
            half_car_loops.rhs_at(t + h, x1, m, f1, forces1, diag1)
            nfev += 1
            for j in range(n):
                if not math.isfinite(f1[j]):
                    norm = np.inf
        if not norm <= 1.0:  # rejected or not finite: retry smaller, with a fresh W
            h_ctrl = h * (max(0.2, 0.9 * norm ** (-0.25)) if math.isfinite(norm) else 0.1)
            controlled = False
            age = jacobian_every if age > 0 else age
            if h_ctrl < 1e-10:
                reason = 5 if math.isfinite(norm) else 4
                break
            continue
        reason, stop_s = half_car_loops.events(t, h, x, f0, x1, f1, diag1, m, starts)
        s_end = v0 * (t + h) + 0.5 * acc * (t + h) ** 2
        while written < out.shape[0] and written * s_spacing <= min(s_end * (1 + 1e-13), stop_s):
            theta = (half_car_loops.time_at(written * s_spacing, v0, acc) - t) / h
            _interpolate(x, f0, x1, f1, h, min(max(theta, 0.0), 1.0), out[written])
            written += 1
        steps += 1
        if reason != 0:
            t = half_car_loops.time_at(stop_s, v0, acc)
            break
        x[:] = x1
        f0[:] = f1
        forces[:, :] = forces1
        t += h
        age += 1
        if h < h_ctrl:  # shortened by a kink: the controller's step stands
            continue
        # PI control (Gustafsson) on the order-3 estimate
        e = max(norm, 1e-10)
        fac = 0.9 * e ** (-0.25)
        if controlled:
            fac = 0.9 * e ** (-0.7 / 4.0) * max(err_old, 1e-10) ** (0.4 / 4.0)
        h_ctrl = min(h * min(5.0, max(0.2, fac)), h_max)
        err_old, controlled = norm, True
    return written, reason, t, v0 * t + 0.5 * acc * t * t, steps, nfev
