"""Compiled Rosenbrock–W (ROS34PW2) loop of the half car, ``method='rosenbrock_w'`` of
:func:`sim_core.bogie.half_car_fast.simulate_fast`.

It integrates :func:`sim_core.bogie.half_car_kernel.rhs` from x0 over [0, t_end] and writes rows of
``out`` at s = k ``s_spacing`` (cubic Hermite interpolant of each step); see
:mod:`sim_core.bogie.half_car_fast` for the method, its measured speed and accuracy.
``m`` bundles the model: (mass, nz_ptr, nz_col, nz_val, Q0, stiffness, damping, tabs, u0,
inv_step, par, trk, v0, acc, rails, rail_s0, rail_inv_ds) (see :mod:`sim_core.bogie.half_car_kernel`).

After every accepted step the contact at the new state is checked: flange climb (a wheel beyond
its table's climb limit), wheel lift (zero normal approach over ``wheel_lift_window_m``) and
derailment (Y/Q above Nadal's limit over ``nadal_window_m``). The onset of each is located
inside the step by bisection on the cubic Hermite interpolant of the step (states and
derivatives at both ends), so an event is placed to ≈ 2⁻³⁰ of a step whatever the step size;
rows after the event are not written. Returns (rows written, reason index, t_stop, s_stop,
steps, evaluations). :func:`rhs_at`, :func:`events`, :func:`start` and :func:`time_at` are
shared with the IMEX loop of :mod:`sim_core.bogie.half_car_imex`.
"""

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sim_core.bogie import half_car_kernel
from sim_core.integrate import rosw as integrate_rosw
from sim_core.integrate.callee_versions import check_callee_versions

__all__ = ['VERSION', 'events', 'integrate_rosw_run', 'rhs_at', 'row_loads', 'start', 'time_at']

#: Bump on any change of the compiled functions below (callers check it against their copy).
VERSION = 1

Array = NDArray[np.float64]

# numba keys the cache of this file's functions on this file only: a change of a compiled callee
# must come with its new VERSION here (the check below fails until it does).
check_callee_versions(
    'sim_core.bogie.half_car_loops',
    (
        (half_car_kernel, 5),
        (integrate_rosw, 2),
    ),
)

_FLAGS = {'nsz', 'arcp', 'contract', 'afn', 'reassoc'}  # fast-math, keeping the NaN/Inf checks


@njit(cache=True, error_model='numpy', fastmath=_FLAGS, inline='always')
def rhs_at(t: float, x: Array, m: Any, out: Array, forces: Array, diag: Array) -> None:
    """The half car's derivative at (t, x) (:func:`sim_core.bogie.half_car_kernel.rhs`)."""
    half_car_kernel.rhs(
        t, x, m[0], m[1], m[2], m[3], m[4], m[7], m[8], m[9], m[10], m[11], m[12], m[13], m[14],
        m[15], m[16], out, forces, diag,
    )  # fmt: skip


@njit(cache=True, error_model='numpy', fastmath=_FLAGS, inline='always')
def time_at(s_m: float, v0: float, acc: float) -> float:
    """Time at which the leading wheelset reaches s_m."""
    if acc == 0.0:
        return s_m / v0
    return (-v0 + math.sqrt(max(v0 * v0 + 2.0 * acc * s_m, 0.0))) / acc


@njit(cache=True, error_model='numpy', fastmath=_FLAGS, inline='always')
def _flags(diag: Array, par: Array) -> tuple[bool, bool, bool]:
    """(flange climb, a wheel unloaded, a Y/Q above Nadal's limit) from contact values."""
    climb = False
    lifted = False
    over = False
    for i in range(2):
        if diag[i, 0, 0] > par[6] or diag[i, 1, 0] < par[7]:
            climb = True
        if diag[i, 0, 1] <= 0.0 or diag[i, 1, 1] <= 0.0:
            lifted = True
        for side in range(2):
            if diag[i, side, 3] > 0.0 and diag[i, side, 2] > par[8] * diag[i, side, 3]:
                over = True
    return climb, lifted, over


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def _onset(
    kind: int, t: float, h: float, x: Array, f0: Array, x1: Array, f1: Array, m: Any
) -> float:
    """Time in (t, t + h] at which flag ``kind`` of :func:`_flags` turns on (off at t, on at
    t + h), by bisection on the step's Hermite interpolant."""
    xs = np.empty(x.shape[0])
    forces = np.empty((2, 5))
    diag = np.zeros((2, 2, 5))
    low, high = 0.0, 1.0
    for _ in range(30):
        mid = 0.5 * (low + high)
        integrate_rosw.hermite(x, f0, x1, f1, h, mid, xs, 0)
        for i in range(2):
            half_car_kernel.wheelset_forces(
                i, t + mid * h, xs, m[7], m[8], m[9], m[10], m[11], m[12], m[13], m[14], m[15],
                m[16], forces, diag,
            )  # fmt: skip
        if _flags(diag, m[10])[kind]:
            high = mid
        else:
            low = mid
    return t + high * h


@njit(cache=True, error_model='numpy', fastmath=_FLAGS, inline='always')
def events(
    t: float, h: float, x: Array, f0: Array, x1: Array, f1: Array, diag1: Array, m: Any,
    starts: Array,
) -> tuple[int, float]:  # fmt: skip
    """(reason, s of the stop or inf) after the step (t, x) -> (t + h, x1); ``starts`` holds
    where the wheel lift and the Nadal excess began (-1: not under way) and is updated."""
    par, v0, acc = m[10], m[12], m[13]
    climb, lifted, over = _flags(diag1, par)
    s_new = v0 * (t + h) + 0.5 * acc * (t + h) ** 2
    reason = 0
    stop_s = np.inf
    if climb:
        t_on = _onset(0, t, h, x, f0, x1, f1, m)
        reason, stop_s = 1, v0 * t_on + 0.5 * acc * t_on * t_on
    for kind in (2, 1):  # Nadal (reason 3), then wheel lift (reason 2)
        on = over if kind == 2 else lifted
        slot = kind - 1
        if not on:
            starts[slot] = -1.0
            continue
        if starts[slot] < 0.0:
            t_on = _onset(kind, t, h, x, f0, x1, f1, m)
            starts[slot] = v0 * t_on + 0.5 * acc * t_on * t_on
        window = par[9] if kind == 2 else par[10]
        if s_new - starts[slot] >= window and starts[slot] + window < stop_s:
            reason, stop_s = (3 if kind == 2 else 2), starts[slot] + window
    return reason, stop_s


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def start(x: Array, m: Any, f0: Array, forces: Array, diag: Array, starts: Array) -> int:
    """Derivative and contact at the initial state; the reason if an event holds already."""
    rhs_at(0.0, x, m, f0, forces, diag)
    climb, lifted, over = _flags(diag, m[10])
    starts[0] = 0.0 if lifted else -1.0
    starts[1] = 0.0 if over else -1.0
    if climb:
        return 1
    if over and m[10][9] <= 0.0:
        return 3
    if lifted and m[10][10] <= 0.0:
        return 2
    return 0


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def integrate_rosw_run(
    x0: Array, m: Any, t_end: float, s_spacing: float, out: Array, rtol: float, atol: Array,
    h_max: float, max_steps: int, index: NDArray[np.int64], jacobian_every: int,
) -> tuple[int, int, float, float, int, int]:  # fmt: skip
    """ROS34PW2 with W = the wheelsets' Jacobian blocks, refreshed every ``jacobian_every``
    steps and after a rejection; a refresh counts as 16 evaluations (32 wheelset contacts)."""
    n = x0.shape[0]
    x, x1, xs = x0.copy(), np.empty(n), np.empty(n)
    f0, f1, fs, right, err = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    u = np.zeros((integrate_rosw.N_STAGES, n))
    forces, forces1, forces_s = np.zeros((2, 5)), np.zeros((2, 5)), np.zeros((2, 5))
    diag, diag1, diag_s = np.zeros((2, 2, 5)), np.zeros((2, 2, 5)), np.zeros((2, 2, 5))
    jac, f_t = np.zeros((2, 9, 9)), np.zeros(n)
    lu, piv = np.zeros((2, 5, 5)), np.zeros((2, 5), dtype=np.int64)
    starts = np.zeros(2)
    v0, acc = m[12], m[13]
    reason = start(x, m, f0, forces, diag, starts)
    nfev, written, steps, t = 1, 0, 0, 0.0
    if out.shape[0] > 0:
        out[0, :] = x
        written = 1
    if reason != 0:
        return written, reason, 0.0, 0.0, 0, nfev
    h = min(1e-3, h_max, t_end)
    err_old, controlled, age = 1.0, False, jacobian_every
    while t < t_end * (1.0 - 1e-14):
        if steps >= max_steps:
            reason = 5
            break
        h = min(h, t_end - t)
        if age >= jacobian_every:
            half_car_kernel.jacobian_blocks(
                t, x, forces, m[0], m[5], m[6], m[7], m[8], m[9], m[10], m[11], v0, acc,
                m[14], m[15], m[16], index, jac, f_t,
            )  # fmt: skip
            nfev += 16
            age = 0
        norm = np.inf
        if integrate_rosw.factor_blocks(jac, 4, h, lu, piv):
            for stage in range(integrate_rosw.N_STAGES):
                if stage == 0:
                    integrate_rosw.stage_rhs(f0, f_t, u, 0, h, right)
                else:
                    dt = integrate_rosw.stage_state(x, u, stage, h, xs)
                    rhs_at(t + dt, xs, m, fs, forces_s, diag_s)
                    nfev += 1
                    integrate_rosw.stage_rhs(fs, f_t, u, stage, h, right)
                integrate_rosw.solve_blocks(jac, 4, lu, piv, index, h, right, u[stage])
            integrate_rosw.combine(x, u, x1, err)
            norm = integrate_rosw.error_norm(err, x, x1, rtol, atol)
        if norm <= 1.0:
            rhs_at(t + h, x1, m, f1, forces1, diag1)
            nfev += 1
            if not np.all(np.isfinite(f1)):
                norm = np.inf
        if not norm <= 1.0:  # rejected or not finite: retry smaller, with a fresh Jacobian
            h *= integrate_rosw.step_factor(norm, 1.0, False) if math.isfinite(norm) else 0.1
            controlled = False
            age = jacobian_every if age > 0 else age
            if h < 1e-10:
                reason = 5 if math.isfinite(norm) else 4
                break
            continue
        reason, stop_s = events(t, h, x, f0, x1, f1, diag1, m, starts)
        s_new = v0 * (t + h) + 0.5 * acc * (t + h) ** 2
        while written < out.shape[0] and written * s_spacing <= min(s_new * (1 + 1e-13), stop_s):
            theta = min(max((time_at(written * s_spacing, v0, acc) - t) / h, 0.0), 1.0)
            integrate_rosw.hermite(x, f0, x1, f1, h, theta, out[written], 0)
            written += 1
        steps += 1
        if reason != 0:
            t = time_at(stop_s, v0, acc)
            break
        x[:] = x1
        f0[:] = f1
        forces[:, :] = forces1
        t += h
        age += 1
        h = min(h * integrate_rosw.step_factor(norm, err_old, controlled), h_max)
        err_old, controlled = norm, True
    return written, reason, t, v0 * t + 0.5 * acc * t * t, steps, nfev


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def row_loads(states: Array, t_s: Array, m: Any, loads: Array) -> None:
    """loads (n, 2, 2, 3): (Y, Q, N) of every wheel at every row."""
    f = np.empty(states.shape[1])
    forces = np.zeros((2, 5))
    diag = np.zeros((2, 2, 5))
    for r in range(states.shape[0]):
        rhs_at(t_s[r], states[r], m, f, forces, diag)
        for i in range(2):
            for side in range(2):
                for c in range(3):
                    loads[r, i, side, c] = diag[i, side, 2 + c]
