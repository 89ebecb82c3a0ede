"""Compiled half-car run: the right-hand side of :mod:`sim_core.half_car` inside a Dormand–Prince loop.

One module-level ``@njit(cache=True)`` function, :func:`_integrate`, holds both the adaptive
Dormand–Prince 5(4) integrator (FSAL, error per step e = h Σ (b_j - b*_j) k_j in the RMS norm
scaled by atol + rtol max(|x|, |x_new|), PI step control as in Hairer's DOPRI5) and the
right-hand side, written out inside the stage loop: numba's on-disk cache only works with both in
one function, and compiling the loop, not just the right-hand side, is what makes the run several
hundred times faster than real time. The explicit step is bounded by stability near 1 ms (the
undamped Hertz vertical mode of the wheelsets, |λ| ≈ 1670 1/s at ≈ 266 Hz, and the spin-creep
decay, ≈ 1930 1/s at 30 m/s); with a 1e-9 tolerance on the rates as well it falls to ≈ 0.6 ms,
because the tiny vertical vibration is then resolved (:func:`~sim_core.half_car.state_atol`).
Compiled with numba's ``error_model='numpy'`` (no division checks) and fast-math without the
no-NaN/no-Inf assumptions, so the finiteness checks stay.

Output is the continuous extension of the method (Hairer, Nørsett & Wanner, Solving ODEs I, §II.6;
the 4th-order interpolant also used by scipy's RK45), sampled at a fixed distance spacing. After
every accepted step the contact values computed at the new state (the FSAL stage) are checked:
flange climb (a wheel beyond its table's climb limit), wheel lift (zero normal approach over
``wheel_lift_window_m``; 0 stops at the first unloaded step) and derailment (the quotient Y/Q of
a wheel above Nadal's limit over ``nadal_window_m``). A run that meets one, or
whose step fails to give a finite state, stops cleanly with the reason, s and t; rows after it are
never returned, so no non-finite state leaves this module.

The equations are those of :func:`sim_core.half_car.reference_rhs` (see its module docstring).
"""

import math
import time

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sim_core import half_car_kernel, integrate_rosw
from sim_core.errors import ParameterError
from sim_core.half_car import (
    CREEP_LAWS,
    N_STATE,
    STOP_REASONS,
    HalfCarModel,
    HalfCarRun,
    RailTrack,
    state_atol,
    validate_run,
)
from sim_core.track import SinusoidalTrack
from sim_core.validate import positive

__all__ = ['simulate_fast', 'warm_up']

Array = NDArray[np.float64]

# numba keys the cache of this file's kernels on this file only: a change of a compiled callee in
# another module must come with its new VERSION here (the check below fails until it does).
_CALLEE_VERSIONS = {'integrate_rosw': 1, 'half_car_kernel': 1}
if (integrate_rosw.VERSION, half_car_kernel.VERSION) != tuple(_CALLEE_VERSIONS.values()):
    raise ImportError(
        'sim_core.half_car_fast: update _CALLEE_VERSIONS to the compiled modules it calls '
        f'(integrate_rosw {integrate_rosw.VERSION}, half_car_kernel {half_car_kernel.VERSION})'
    )

#: Steps between refreshes of the wheelsets' Jacobian blocks (also after every rejected step).
JACOBIAN_EVERY = 4
_FLAGS = {'nsz', 'arcp', 'contract', 'afn', 'reassoc'}  # fast-math, keeping the NaN/Inf checks


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def _time_at(s_m: float, v0: float, acc: float) -> float:
    """Time at which the leading wheelset reaches s_m."""
    if acc == 0.0:
        return s_m / v0
    return (-v0 + math.sqrt(max(v0 * v0 + 2.0 * acc * s_m, 0.0))) / acc


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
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
    kind: int, t: float, h: float, x: Array, f0: Array, x1: Array, f1: Array, tabs: Array,
    u0: float, inv_step: float, par: Array, trk: Array, v0: float, acc: float, rails: Array,
    rail_s0: float, rail_inv_ds: float,
) -> float:  # fmt: skip
    """Time in (t, t + h] at which flag ``kind`` of :func:`_flags` turns on, by bisection (2⁻³⁰ h)
    on the step's interpolant; it is off at t and on at t + h."""
    xs = np.empty(x.shape[0])
    forces = np.empty(5)
    diag = np.zeros((2, 2, 5))
    low, high = 0.0, 1.0
    for _ in range(30):
        mid = 0.5 * (low + high)
        integrate_rosw.hermite(x, f0, x1, f1, h, mid, xs, 0)
        for i in range(2):
            half_car_kernel.wheelset_forces(
                i, t + mid * h, xs, tabs, u0, inv_step, par, trk, v0, acc, rails, rail_s0,
                rail_inv_ds, forces, diag,
            )  # fmt: skip
        if _flags(diag, par)[kind]:
            high = mid
        else:
            low = mid
    return t + high * h


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def _integrate(
    x0: Array, mass: Array, nz_row: NDArray[np.int64], nz_col: NDArray[np.int64],
    nz_val: Array, Q0: Array, stiffness: Array, damping: Array, tabs: Array, u0: float,
    inv_step: float, par: Array, trk: Array, v0: float, acc: float, t_end: float,
    s_spacing: float, out: Array, rtol: float, atol: Array, h_max: float, max_steps: int,
    rails: Array, rail_s0: float, rail_inv_ds: float, index: NDArray[np.int64],
    jacobian_every: int,
) -> tuple[int, int, float, float, int, int]:  # fmt: skip
    """Integrate from x0 over [0, t_end]; rows of ``out`` at s = k s_spacing; see the module doc.

    Returns (rows written, reason index, t_stop, s_stop, steps, evaluations); a Jacobian
    refresh counts as 10 evaluations (20 wheelset contacts, as many as 10 right-hand sides).
    """
    n_state = x0.shape[0]
    x = x0.copy()
    x_new = np.empty(n_state)
    xs = np.empty(n_state)
    f0 = np.empty(n_state)
    f1 = np.empty(n_state)
    fs = np.empty(n_state)
    right = np.empty(n_state)
    err = np.empty(n_state)
    u = np.zeros((integrate_rosw.N_STAGES, n_state))
    forces = np.zeros((2, 5))
    forces_new = np.zeros((2, 5))
    forces_stage = np.zeros((2, 5))
    diag = np.zeros((2, 2, 5))
    diag_new = np.zeros((2, 2, 5))
    diag_stage = np.zeros((2, 2, 5))
    jac = np.zeros((2, 9, 9))
    f_t = np.zeros(n_state)
    lu = np.zeros((2, 5, 5))
    piv = np.zeros((2, 5), dtype=np.int64)
    n_out = out.shape[0]
    t = 0.0
    half_car_kernel.rhs(
        t, x, mass, nz_row, nz_col, nz_val, Q0, tabs, u0, inv_step, par, trk, v0, acc, rails,
        rail_s0, rail_inv_ds, f0, forces, diag,
    )  # fmt: skip
    nfev = 1
    written = 0
    if n_out > 0:
        for j in range(n_state):
            out[0, j] = x[j]
        written = 1
    climb, lifted, over = _flags(diag, par)
    lift_start = 0.0 if lifted else -1.0
    nadal_start = 0.0 if over else -1.0
    reason = 1 if climb else (3 if over and par[9] <= 0.0 else (2 if lifted and par[10] <= 0.0 else 0))
    if reason != 0:
        return written, reason, 0.0, 0.0, 0, nfev
    h = min(1e-3, h_max, t_end)
    err_old = 1.0
    controlled = False
    age = jacobian_every
    steps = 0
    while t < t_end * (1.0 - 1e-14):
        if steps >= max_steps:
            reason = 5
            break
        if t + h > t_end:
            h = t_end - t
        if age >= jacobian_every:
            half_car_kernel.jacobian_blocks(
                t, x, forces, mass, stiffness, damping, tabs, u0, inv_step, par, trk, v0, acc, rails, rail_s0, rail_inv_ds, index,
                jac, f_t,
            )
            nfev += 10
            age = 0
        if not integrate_rosw.factor_blocks(jac, 4, h, lu, piv):
            h *= 0.25
            if h < 1e-10:
                reason = 5
                break
            continue
        for stage in range(integrate_rosw.N_STAGES):
            if stage == 0:
                integrate_rosw.stage_rhs(f0, f_t, u, 0, h, right)
            else:
                dt = integrate_rosw.stage_state(x, u, stage, h, xs)
                half_car_kernel.rhs(
                    t + dt, xs, mass, nz_row, nz_col, nz_val, Q0, tabs, u0, inv_step, par, trk, v0,
                    acc, rails, rail_s0, rail_inv_ds, fs, forces_stage, diag_stage,
                )  # fmt: skip
                nfev += 1
                integrate_rosw.stage_rhs(fs, f_t, u, stage, h, right)
            integrate_rosw.solve_blocks(jac, 4, lu, piv, index, h, right, u[stage])
        integrate_rosw.combine(x, u, x_new, err)
        norm = integrate_rosw.error_norm(err, x, x_new, rtol, atol)
        if norm <= 1.0:
            half_car_kernel.rhs(
                t + h, x_new, mass, nz_row, nz_col, nz_val, Q0, tabs, u0, inv_step, par, trk, v0, acc,
                rails, rail_s0, rail_inv_ds, f1, forces_new, diag_new,
            )  # fmt: skip
            nfev += 1
            for j in range(n_state):
                if not math.isfinite(f1[j]):
                    norm = np.inf
        if not norm <= 1.0:  # rejected (or not finite): retry smaller, with a fresh Jacobian
            h *= 0.1 if not math.isfinite(norm) else integrate_rosw.step_factor(norm, 1.0, False)
            controlled = False
            if age > 0:
                age = jacobian_every
            if h < 1e-10:
                reason = 4 if not math.isfinite(norm) else 5
                break
            continue
        t_new = t + h
        s_new = v0 * t_new + 0.5 * acc * t_new * t_new
        # events at the new state, their onsets located inside the step
        climb, lifted, over = _flags(diag_new, par)
        stop_s = np.inf
        if climb:
            reason = 1
            t_on = _onset(0, t, h, x, f0, x_new, f1, tabs, u0, inv_step, par, trk, v0, acc, rails, rail_s0, rail_inv_ds)
            stop_s = v0 * t_on + 0.5 * acc * t_on * t_on
        for kind in (2, 1):
            on = over if kind == 2 else lifted
            start = nadal_start if kind == 2 else lift_start
            if not on:
                start = -1.0
            elif start < 0.0:
                t_on = _onset(kind, t, h, x, f0, x_new, f1, tabs, u0, inv_step, par, trk, v0, acc, rails, rail_s0, rail_inv_ds)
                start = v0 * t_on + 0.5 * acc * t_on * t_on
            if kind == 2:
                nadal_start = start
            else:
                lift_start = start
            window = par[9] if kind == 2 else par[10]
            if on and s_new - start >= window and start + window < stop_s:
                stop_s = max(start + window, 0.0)
                reason = 3 if kind == 2 else 2
        # dense output: rows in (t, t_new], up to the event
        while written < n_out and written * s_spacing <= min(s_new * (1.0 + 1e-13), stop_s):
            theta = min(max((_time_at(written * s_spacing, v0, acc) - t) / h, 0.0), 1.0)
            integrate_rosw.hermite(x, f0, x_new, f1, h, theta, out[written], 0)
            written += 1
        if reason != 0:
            t = _time_at(stop_s, v0, acc)
            steps += 1
            break
        for j in range(n_state):
            x[j] = x_new[j]
            f0[j] = f1[j]
        forces[:, :] = forces_new
        t = t_new
        steps += 1
        age += 1
        h = min(h * integrate_rosw.step_factor(norm, err_old, controlled), h_max)
        err_old = norm
        controlled = True
    s_stop = v0 * t + 0.5 * acc * t * t
    return written, reason, t, s_stop, steps, nfev


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def _row_loads(
    states: Array, t_s: Array, mass: Array, nz_row: NDArray[np.int64],
    nz_col: NDArray[np.int64], nz_val: Array, Q0: Array, tabs: Array, u0: float,
    inv_step: float, par: Array, trk: Array, v0: float, acc: float, rails: Array,
    rail_s0: float, rail_inv_ds: float, loads: Array,
) -> None:  # fmt: skip
    """loads (n, 2, 2, 3): (Y, Q, N) of every wheel at every row (``tabs`` of the model)."""
    f = np.empty(states.shape[1])
    forces = np.zeros((2, 5))
    diag = np.zeros((2, 2, 5))
    for k in range(states.shape[0]):
        half_car_kernel.rhs(
            t_s[k], states[k], mass, nz_row, nz_col, nz_val, Q0, tabs, u0, inv_step, par, trk,
            v0, acc, rails, rail_s0, rail_inv_ds, f, forces, diag,
        )  # fmt: skip
        for i in range(2):
            for side in range(2):
                for c in range(3):
                    loads[k, i, side, c] = diag[i, side, 2 + c]


def _kernel_arguments(
    model: HalfCarModel, track: RailTrack, distance_m: float, track_spacing_m: float
) -> tuple[Array, Array, Array, float]:
    """(par, trk, rails, rail_s0) for :func:`_integrate`; rails sampled unless sinusoidal."""
    p, c = model.params, model.contact
    par = np.array(
        [
            c.nominal_radius_m,
            p.wheelset_spin_inertia_kg_m2,
            p.shear_modulus_pa,
            p.friction_coefficient,
            float(CREEP_LAWS[p.creep_law]),
            2.0 * p.half_wheelbase_m,
            c.climb_left_m,
            c.climb_right_m,
            c.nadal_limit(p.friction_coefficient) if p.nadal_limit is None else p.nadal_limit,
            p.nadal_window_m,
            p.wheel_lift_window_m,
        ]
    )
    if isinstance(track, SinusoidalTrack):
        trk = np.array(
            [
                track.alignment_amplitude_m,
                track.alignment_wavelength_m,
                track.alignment_phase_rad,
                track.gauge_amplitude_m,
                track.gauge_wavelength_m,
                track.gauge_phase_rad,
                track.run_in_m,
                0.0,
            ]
        )
        return par, trk, np.zeros((2, 2)), 0.0
    # any other track: its rails on a uniform grid covering both wheelsets over the whole run
    s0 = -2.0 * p.half_wheelbase_m - 1.0
    n = math.ceil((distance_m + 1.0 - s0) / track_spacing_m) + 1
    s = np.asarray(s0 + track_spacing_m * np.arange(n), dtype=np.float64)
    geometry = track.sample(s)
    rails = np.column_stack([geometry.left_m, geometry.right_m]).astype(np.float64)
    if not np.all(np.isfinite(rails)):
        raise ParameterError('track: the rail geometry must be finite over the run')
    trk = np.array([0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0])
    return par, trk, rails, s0


_WHEELSET_INDEX = half_car_kernel.wheelset_index()
_WHEELSET_INDEX.flags.writeable = False


def simulate_fast(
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
    max_step_s: float = 5e-3,
    max_steps: int = 50_000_000,
    track_spacing_m: float = 0.05,
) -> HalfCarRun:
    """Compiled run of the half car; same arguments and result as
    :func:`~sim_core.half_car.simulate_reference`, plus the Nadal derailment event.

    The speed is V(t) = ``speed_m_s`` + ``accel_m_s2`` t (a ramp for the stability analysis); the
    leading wheelset starts at s = 0; rows every ``spacing_m`` up to ``distance_m`` or the event.
    A :class:`~sim_core.track.SinusoidalTrack` is evaluated exactly in the kernel; any other
    track (random, measured, isolated defects: anything with ``sample(s)``) is sampled every
    ``track_spacing_m`` and interpolated linearly.
    """
    x, duration = validate_run(model, x0, speed_m_s, distance_m, spacing_m, accel_m_s2)
    positive('rtol', rtol)
    tolerance = state_atol() if atol is None else atol
    atol_vector = np.broadcast_to(np.asarray(tolerance, dtype=np.float64), (N_STATE,)).copy()
    if not np.all(np.isfinite(atol_vector) & (atol_vector > 0.0)):
        raise ParameterError(f'atol must be > 0 (a float or one value per state), got {atol!r}')
    positive('max_step_s', max_step_s)
    positive('track_spacing_m', track_spacing_m)
    par, trk, rails, rail_s0 = _kernel_arguments(model, track, distance_m, track_spacing_m)
    c = model.contact
    n_out = math.floor(distance_m / spacing_m + 1e-9) + 1
    out = np.zeros((n_out, N_STATE))
    stacked = np.hstack([model.stiffness, model.damping])
    nz_row, nz_col = np.nonzero(stacked)
    suspension = (
        model.mass, nz_row.astype(np.int64), nz_col.astype(np.int64),
        stacked[nz_row, nz_col].copy(), model.static_load,
    )  # fmt: skip
    tables = np.stack([c.left, c.right])
    contact = (c.u0_m, 1.0 / c.step_m, par, trk, float(speed_m_s), float(accel_m_s2))
    rail_args = (rails, rail_s0, 1.0 / track_spacing_m)
    written, reason, t_stop, s_stop, steps, nfev = _integrate(
        x, *suspension, model.stiffness, model.damping, tables, *contact, duration,
        float(spacing_m), out, float(rtol), atol_vector, float(max_step_s), int(max_steps),
        *rail_args, _WHEELSET_INDEX, JACOBIAN_EVERY,
    )  # fmt: skip
    states = out[:written]
    s_m = np.arange(states.shape[0], dtype=np.float64) * spacing_m
    if accel_m_s2 == 0.0:
        t_s = np.asarray(s_m / speed_m_s, dtype=np.float64)
    else:
        root = np.sqrt(speed_m_s**2 + 2 * accel_m_s2 * s_m)
        t_s = np.asarray((root - speed_m_s) / accel_m_s2, dtype=np.float64)
    loads = np.zeros((states.shape[0], 2, 2, 3))
    if states.shape[0]:
        _row_loads(states, t_s, *suspension, tables, *contact, *rail_args, loads)
    name = STOP_REASONS[reason]
    messages = {
        'completed': 'reached the end of the run',
        'flange_climb': 'a wheel passed the flange-climb limit of its contact table',
        'wheel_lift': f'a wheel lifted off its rail (zero normal force over {par[10]:g} m)',
        'derailment': f'Nadal quotient Y/Q above {par[8]:.3g} over {par[9]:g} m',
        'non_finite': 'the state became non-finite',
        'step_size': 'the step size collapsed or the step budget ran out',
    }
    message = f'{messages[name]} at s = {s_stop:.3f} m, t = {t_stop:.4f} s'
    return HalfCarRun(
        s_m=s_m, t_s=t_s, states=states,
        speed_m_s=np.asarray(speed_m_s + accel_m_s2 * t_s, dtype=np.float64),
        stop_reason=name, stop_s_m=float(s_stop), stop_t_s=float(t_stop), message=message,
        steps=int(steps), evaluations=int(nfev), loads=loads,
    )  # fmt: skip


def warm_up(model: HalfCarModel, x0: Array) -> float:
    """Compile (or load from numba's cache) the kernel with a tiny run; returns seconds taken."""
    start = time.perf_counter()
    simulate_fast(
        model, SinusoidalTrack(alignment_amplitude_m=0.0), speed_m_s=30.0, distance_m=0.05,
        x0=x0, spacing_m=0.05,
    )  # fmt: skip
    return time.perf_counter() - start
