"""Compiled half-car run: the right-hand side of :mod:`sim_core.bogie.half_car` inside a Dormand–Prince loop.

``method='dormand_prince'`` (the default) is this module's kernel; ``method='rosenbrock_w'``
runs the linearly implicit ROS34PW2 of :mod:`sim_core.bogie.half_car_loops` instead, whose step is
not held by the stiff contact modes, and ``method='imex'`` the additive Runge–Kutta
ARK4(3)6L[2]SA of :mod:`sim_core.bogie.half_car_imex`, whose step is held neither by those modes nor
by the contact table's bends (measurements and the reasons for the default below and there).

One module-level ``@njit(cache=True)`` function, :func:`_integrate`, holds both the adaptive
Dormand–Prince 5(4) integrator (FSAL, error per step e = h Σ (b_j - b*_j) k_j in the RMS norm
scaled by atol + rtol max(|x|, |x_new|), PI step control as in Hairer's DOPRI5) and the
right-hand side, written out inside the stage loop around the scalar pieces it shares with
``rosenbrock_w`` (:func:`sim_core.bogie.half_car_kernel.loaded_wheel`, ``rails_at``, inlined):
compiling the loop, not just the right-hand side, is what makes the run several hundred times
faster than real time, and this form measured faster than calling the kernel's array functions
(:func:`sim_core.bogie.half_car_kernel.rhs`: ≈ 0.37 against ≈ 0.56 µs per evaluation here). The explicit step is bounded by stability near 1 ms (the
undamped Hertz vertical mode of the wheelsets, |λ| ≈ 1670 1/s at ≈ 266 Hz, and the spin-creep
decay, ≈ 1930 1/s at 30 m/s); with a 1e-9 tolerance on the rates as well it falls to ≈ 0.6 ms,
because the tiny vertical vibration is then resolved (:func:`~sim_core.bogie.half_car.state_atol`).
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

The equations are those of :func:`sim_core.bogie.half_car.reference_rhs` (see its module docstring).

Method choice, by measurement (``bench/half_car.py``, seed-002 case: 2 mm alignment at 20 m,
30 m/s, DTU's RSGEO table; 20 s; errors against a run at rtol 1e-11 over 10 s). Every stiff mode
lives in a wheelset's contact (at 30 m/s: spin creep λ ≈ -1930 1/s, undamped Hertz vertical
≈ ±1670i, Hertz roll ≈ -80 ± 1510i, creep-damped lateral and yaw ≈ -720; all others below
85 1/s), so the Rosenbrock–W method takes W block-diagonal, one block per wheelset
(:mod:`sim_core.integrate.rosw`, :mod:`sim_core.bogie.half_car_kernel`). It is then limited by
accuracy, not stability, but on this case by the contact-point jumps of the table the wheels
cross four times per period (DOPRI5 here: ≈ 20 340 steps at any tolerance, 6e-8 m; ROS34PW2:
17 000 steps and 6e-8 m at the same tolerances, 8 400 steps and 5e-7 m at five times them).
Its step costs ≈ 2× a DOPRI5 step (four right-hand sides, Jacobian blocks every
``JACOBIAN_EVERY`` steps, small LU solves), so at the default tolerances DOPRI5 is faster and
stays the default: ROS34PW2 gains ≈ 1.2× at 5e-7 m on this case; on a track that keeps the
contact on the tread (0.5 mm alignment) it is ≈ 1.9× faster at the default tolerances (5 900
against 22 800 steps over 20 s, both within 8e-8 m of the reference); at loose tolerances it
grows a rounding-seeded instability faster (tests/vmv/test_half_car_run.py).
``imex`` does, on this case only (:mod:`sim_core.bogie.half_car_imex`: ≈ 1130×, 4.3e-7 m; 1.3e-6 m on
the same track at 60 m/s and more on a random one, which keeps DOPRI5 the default). Neither of the other two reaches
issue 17's 1000× with a 1e-6 m trajectory (bench on a quiet machine: ≈ 490-500
simulated s per wall s for ROS34PW2 at five times the tolerances, 4.8e-7 m from the reference
over 10 s; 410-460 for DOPRI5, 5.7e-8 m), and the ROS34PW2 loop takes up to a minute to compile
(once: numba's cache).
Where ROS34PW2's time goes (issue 17's profile, same case at five times the default tolerances,
CPU time): 8 434 accepted and 1 214 rejected steps (13 %), ≈ 4.3 µs each: four right-hand sides
at ≈ 0.56 µs, ≈ 0.7 µs of Jacobian refreshes (16 contact evaluations every eight steps and after
every rejection), ≈ 1.3 µs of LU factorisations, solves and the rest. The contact-point jumps are
not the main cost (steps below 1.5 ms cover 8 % of the time, 18 % of the steps): between them the
steps stay near 2.6 ms, held by the order-3 accuracy, the error led by the spin deviations β,
the frame roll and the wheelset yaws. Measured ways out, none enough: refreshing the Jacobian
every 32 steps saves 5 % of the time but doubles the error (1.4e-6 m: a stale W costs steps and
accuracy), never refreshing it 12 000 steps and 3.3e-6 m; an atol of 1e-3 rad/s on β (which the
lateral motion hardly feels) 7 233 steps, 6.9e-7 m, ≈ 590×; loosening the frame and vertical
states too 6 409 steps but 1.4e-6 m. Reaching 1000× with 1e-6 m needs both fewer steps (a
higher-order method or a quasi-static β) and a cheaper step (the inlined right-hand side of
``_integrate``, LU reuse while h changes little), not tolerance tuning.
Not chosen: a smoothed (cubic-spline) table, measured: the steps hardly grew (the table's jumps
are genuine) and the model moved by 4e-8 m. Not tried: a quasi-static wheelset, since the
creep-damped lateral and yaw modes (≈ 720 1/s) carry the motion itself.
"""

import math
import time

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sim_core.bogie import half_car_imex, half_car_kernel, half_car_loops
from sim_core.bogie.half_car import (
    CREEP_LAWS,
    N_DOF,
    N_STATE,
    STOP_REASONS,
    HalfCarModel,
    HalfCarRun,
    RailTrack,
    state_atol,
    validate_run,
)
from sim_core.errors import ParameterError
from sim_core.track.sinusoidal import SinusoidalTrack
from sim_core.validate import positive

# numba keys the cache of _integrate on this file only: a change of half_car_kernel (whose
# loaded_wheel it inlines) must come with its new VERSION here (the check fails until it does).
_KERNEL_VERSION = 5
if half_car_kernel.VERSION != _KERNEL_VERSION:
    raise ImportError(
        f'sim_core.bogie.half_car_fast: set _KERNEL_VERSION to {half_car_kernel.VERSION}'
    )

__all__ = ['JACOBIAN_EVERY', 'METHODS', 'simulate_fast', 'warm_up']

#: Integrators of :func:`simulate_fast` (the first is the default).
METHODS = ('dormand_prince', 'rosenbrock_w', 'imex')
#: Steps between refreshes of the wheelsets' Jacobian blocks of ``rosenbrock_w`` (and after a
#: rejected step).
JACOBIAN_EVERY = 8
_WHEELSET_INDEX = half_car_kernel.wheelset_index()
_WHEELSET_INDEX.flags.writeable = False

Array = NDArray[np.float64]

# Dormand & Prince (1980) RK5(4)7FM: nodes C, matrix A, weights B (5th order) and E = B - B*.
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
# Continuous extension: x(t + θh) = x + h Σ_j k_j (P_j1 θ + P_j2 θ² + P_j3 θ³ + P_j4 θ⁴).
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


# fast-math without 'nnan'/'ninf', so that the finiteness checks survive optimisation
@njit(cache=True, error_model='numpy', fastmath={'nsz', 'arcp', 'contract', 'afn', 'reassoc'})
def _integrate(
    x0: Array, mass: Array, nz_row: NDArray[np.int64], nz_col: NDArray[np.int64],
    nz_val: Array, Q0: Array, tabs: Array, u0: float, inv_step: float,
    par: Array, trk: Array, v0: float, acc: float, t_end: float, s_spacing: float, out: Array,
    rtol: float, atol: Array, h_max: float, max_steps: int, ca: Array, cc: Array, ce: Array,
    cp: Array, rails: Array, rail_s0: float, rail_inv_ds: float, loads: Array, eval_rows: int,
) -> tuple[int, int, float, float, int, int]:  # fmt: skip
    """Integrate from x0 over [0, t_end]; rows of ``out`` at s = k s_spacing; see the module doc.

    With ``eval_rows`` > 0 nothing is integrated: the right-hand side is evaluated at the first
    ``eval_rows`` rows of ``out`` (states at s = k s_spacing) and ``loads`` (n_out, 2, 2, 3)
    receives (Y, Q, N) of every wheel there (those of :func:`sim_core.bogie.half_car.wheel_loads`); the
    same function does both so that the right-hand side exists once and numba's cache works.

    par = [r0, I_spin, G, μ, law, wheelbase, climb_left, climb_right, nadal_limit, nadal_window,
    lift_window]
    trk = [A_align, λ_align, φ_align, A_gauge, λ_gauge, φ_gauge, run_in, tabulated]; with
    tabulated = 1 the rails (n, 2) = (y_left, y_right) at s = rail_s0 + k / rail_inv_ds are
    interpolated linearly instead of the sinusoid.
    Returns (rows written, reason index, t_stop, s_stop, steps, evaluations).
    """
    n_state = 30
    ndof = 14
    n_tab = tabs.shape[1]
    r0, i_spin, g_mod, mu = par[0], par[1], par[2], par[3]
    law = int(par[4])
    wheelbase, climb_l, climb_r, nadal, nadal_window = par[5], par[6], par[7], par[8], par[9]
    lift_window = par[10]
    k = np.zeros((7, n_state))
    x = x0.copy()
    xs = np.zeros(n_state)
    x_new = np.zeros(n_state)
    qv = np.zeros(ndof)
    diag = np.zeros((2, 2, 5))  # per wheelset and wheel: u, approach, Y, Q, N at the FSAL stage
    row = np.zeros(14)
    n_out = out.shape[0]
    written = 0
    t = 0.0
    h = min(1e-4, h_max)
    steps = 0
    nfev = 0
    have_k0 = False
    reason = 0
    nadal_start = -1.0
    lift_start = -1.0
    err_old = 1e-4
    # first output row: the initial state
    if n_out > 0 and eval_rows == 0:
        for j in range(n_state):
            out[0, j] = x[j]
        written = 1
    evaluating = eval_rows > 0
    while (evaluating and written < eval_rows) or (not evaluating and t < t_end * (1 - 1e-14)):
        if evaluating:  # the state of row `written`, at its instant, with a zero step
            s_k = written * s_spacing
            if acc == 0.0:
                t = s_k / v0
            else:
                t = (-v0 + math.sqrt(max(v0 * v0 + 2.0 * acc * s_k, 0.0))) / acc
            for j in range(n_state):
                x[j] = out[written, j]
            h = 0.0
        elif steps >= max_steps:
            reason = 5
            break
        elif t + h > t_end:
            h = t_end - t
        for stage in range(7):
            if (stage == 0 and have_k0) or (evaluating and stage < 6):
                continue
            ts = t + cc[stage] * h
            for j in range(n_state):
                acc_j = x[j]
                for m in range(stage):
                    acc_j += h * ca[stage, m] * k[m, j]
                xs[j] = acc_j
            if stage == 6:
                for j in range(n_state):
                    x_new[j] = xs[j]
            # ---------------- right-hand side at (ts, xs) -> k[stage] ----------------
            nfev += 1
            s_lead = v0 * ts + 0.5 * acc * ts * ts
            v = v0 + acc * ts
            for r in range(ndof):
                qv[r] = Q0[r]
            for e in range(nz_val.shape[0]):  # Q -= [K C] [q; q̇], non-zeros only
                qv[nz_row[e]] -= nz_val[e] * xs[nz_col[e]]
            for i in range(2):
                s_i = s_lead - i * wheelbase
                y_left, y_right = half_car_kernel.rails_at(s_i, trk, rails, rail_s0, rail_inv_ds)
                b4 = 4 * i
                y, z, phi, psi = xs[b4], xs[b4 + 1], xs[b4 + 2], xs[b4 + 3]
                yd, zd = xs[ndof + b4], xs[ndof + b4 + 1]
                phid, psid = xs[ndof + b4 + 2], xs[ndof + b4 + 3]
                omega = v / r0 + xs[2 * ndof + i]
                # roll angles stay below 0.1 rad: Taylor to φ⁵ / φ⁶ is exact to 2e-11 there
                p2 = phi * phi
                cos_phi = 1.0 - p2 * (0.5 - p2 * (1.0 / 24.0 - p2 / 720.0))
                sin_phi = phi * (1.0 - p2 * (1.0 / 6.0 - p2 / 120.0))
                tot_y = 0.0
                tot_z = 0.0
                tot_roll = 0.0
                tot_yaw = 0.0
                tot_spin = 0.0
                for side in range(2):
                    if side == 0:
                        sg = 1.0
                        u = y - y_left
                    else:
                        sg = -1.0
                        u = y - y_right
                    pos = (u - u0) * inv_step
                    kk = math.floor(pos)
                    if kk < 0:
                        kk = 0
                    elif kk > n_tab - 2:
                        kk = n_tab - 2
                    frac = min(max(pos - kk, 0.0), 1.0)
                    for col in range(14):
                        lo = tabs[side, kk, col]
                        row[col] = lo + frac * (tabs[side, kk + 1, col] - lo)
                    rad, arm = row[0], row[2]
                    cosd = row[12]
                    sind = row[13]
                    approach = row[4] - (z - row[3] + sg * phi * arm) * cosd
                    fy_w = 0.0
                    fz_w = 0.0
                    nrm = 0.0
                    if approach > 0.0:
                        fy_w, fz_w, roll_w, yaw_w, spin_w, nrm = half_car_kernel.loaded_wheel(
                            sg, approach, rad, arm, cosd, sind, row[5], row[6], row[7], row[8],
                            row[9], row[10], row[11], phi, psi, yd, zd, phid, psid, v, omega,
                            cos_phi, sin_phi, law, g_mod, mu,
                        )  # fmt: skip
                        tot_y += fy_w
                        tot_z += fz_w
                        tot_roll += roll_w
                        tot_yaw += yaw_w
                        tot_spin += spin_w
                    if stage == 6:
                        diag[i, side, 0] = u
                        diag[i, side, 1] = approach
                        diag[i, side, 2] = -sg * fy_w
                        diag[i, side, 3] = fz_w
                        diag[i, side, 4] = nrm
                gyro = i_spin * omega
                qv[b4] += tot_y
                qv[b4 + 1] += tot_z
                qv[b4 + 2] += tot_roll + gyro * psid
                qv[b4 + 3] += tot_yaw - gyro * phid
                k[stage, 2 * ndof + i] = tot_spin / i_spin - acc / r0
            for j in range(ndof):
                k[stage, j] = xs[ndof + j]
                k[stage, ndof + j] = qv[j] / mass[j]
            # ---------------- end of the right-hand side ----------------
        if evaluating:
            for i in range(2):
                for side in range(2):
                    for c in range(3):
                        loads[written, i, side, c] = diag[i, side, 2 + c]
            written += 1
            continue
        # error estimate and step control
        err = 0.0
        finite = True
        for j in range(n_state):
            e_j = 0.0
            for m in range(7):
                e_j += ce[m] * k[m, j]
            scale = atol[j] + rtol * max(abs(x[j]), abs(x_new[j]))
            ratio_e = h * e_j / scale
            err += ratio_e * ratio_e
            if not math.isfinite(x_new[j]):
                finite = False
        err = math.sqrt(err / n_state)
        if not finite or not math.isfinite(err):
            have_k0 = True  # k[0] still belongs to x
            h *= 0.1
            if h < 1e-10:
                reason = 4
                break
            continue
        fac11 = err**0.17
        if err > 1.0:
            h /= min(5.0, fac11 / 0.9)
            have_k0 = True
            if h < 1e-10:
                reason = 5
                break
            continue
        # accepted: dense output at the distance grid inside (t, t + h]
        t_new = t + h
        s_new = v0 * t_new + 0.5 * acc * t_new * t_new
        while written < n_out and written * s_spacing <= s_new * (1.0 + 1e-13):
            s_k = written * s_spacing
            if acc == 0.0:
                t_k = s_k / v0
            else:
                t_k = (-v0 + math.sqrt(max(v0 * v0 + 2.0 * acc * s_k, 0.0))) / acc
            theta = min(max((t_k - t) / h, 0.0), 1.0)
            for j in range(n_state):
                acc_j = 0.0
                for m in range(7):
                    acc_j += k[m, j] * (
                        theta
                        * (cp[m, 0] + theta * (cp[m, 1] + theta * (cp[m, 2] + theta * cp[m, 3])))
                    )
                out[written, j] = x[j] + h * acc_j
            written += 1
        for j in range(n_state):
            x[j] = x_new[j]
            k[0, j] = k[6, j]
        have_k0 = True
        t = t_new
        steps += 1
        # events at the new state
        stop = 0
        over = False
        lifted = False
        for i in range(2):
            if diag[i, 0, 0] > climb_l or diag[i, 1, 0] < climb_r:
                stop = 1
            if diag[i, 0, 1] <= 0.0 or diag[i, 1, 1] <= 0.0:
                lifted = True
            for side in range(2):
                if diag[i, side, 3] > 0.0 and diag[i, side, 2] > nadal * diag[i, side, 3]:
                    over = True
        if over:
            if nadal_start < 0.0:
                nadal_start = s_new
            elif s_new - nadal_start >= nadal_window and stop == 0:
                stop = 3
        else:
            nadal_start = -1.0
        if lifted:
            if lift_start < 0.0:
                lift_start = s_new
            if s_new - lift_start >= lift_window and stop == 0:
                stop = 2
        else:
            lift_start = -1.0
        if stop != 0:
            reason = stop
            break
        # PI step control (Hairer, Nørsett & Wanner, §II.4; DOPRI5's beta = 0.04)
        fac = fac11 / err_old**0.04 / 0.9
        fac = min(5.0, max(0.1, fac))
        err_old = max(err, 1e-4)
        h = min(h / fac, h_max)
    s_stop = v0 * t + 0.5 * acc * t * t
    return written, reason, t, s_stop, steps, nfev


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


def _row_times(n: int, spacing_m: float, speed_m_s: float, accel_m_s2: float) -> Array:
    """Times of the first n rows (s = k spacing_m)."""
    s_m = np.arange(n, dtype=np.float64) * spacing_m
    if accel_m_s2 == 0.0:
        return np.asarray(s_m / speed_m_s, dtype=np.float64)
    root = np.sqrt(speed_m_s**2 + 2 * accel_m_s2 * s_m)
    return np.asarray((root - speed_m_s) / accel_m_s2, dtype=np.float64)


def simulate_fast(
    model: HalfCarModel,
    track: RailTrack,
    *,
    speed_m_s: float,
    distance_m: float,
    x0: Array,
    spacing_m: float = 0.25,
    accel_m_s2: float = 0.0,
    rtol: float | None = None,
    atol: float | Array | None = None,
    max_step_s: float | None = None,
    max_steps: int = 50_000_000,
    track_spacing_m: float = 0.05,
    method: str = 'dormand_prince',
) -> HalfCarRun:
    """Compiled run of the half car; same arguments and result as
    :func:`~sim_core.bogie.half_car.simulate_reference`, plus the Nadal derailment event.

    The speed is V(t) = ``speed_m_s`` + ``accel_m_s2`` t (a ramp for the stability analysis); the
    leading wheelset starts at s = 0; rows every ``spacing_m`` up to ``distance_m`` or the event.
    A :class:`~sim_core.track.sinusoidal.SinusoidalTrack` is evaluated exactly in the kernel; any other
    track (random, measured, isolated defects: anything with ``sample(s)``) is sampled every
    ``track_spacing_m`` and interpolated linearly. ``method`` is one of :data:`METHODS` (see
    the module docstring); with ``rosenbrock_w`` a refresh of the Jacobian blocks counts as 16
    ``evaluations``. ``rtol``, ``atol`` and ``max_step_s`` left None take the method's defaults:
    1e-6, :func:`~sim_core.bogie.half_car.state_atol` and 5 ms, or for ``imex``
    :data:`~sim_core.bogie.half_car_imex.DEFAULT_RTOL`, :func:`~sim_core.bogie.half_car_imex.default_atol`
    and :data:`~sim_core.bogie.half_car_imex.MAX_STEP_S`.
    """
    if method not in METHODS:
        raise ParameterError(f'method must be one of {METHODS}, got {method!r}')
    x, duration = validate_run(model, x0, speed_m_s, distance_m, spacing_m, accel_m_s2)
    imex = method == 'imex'
    if rtol is None:
        rtol = half_car_imex.DEFAULT_RTOL if imex else 1e-6
    positive('rtol', rtol)
    default_atol = half_car_imex.default_atol if imex else state_atol
    tolerance = default_atol() if atol is None else atol
    if max_step_s is None:
        max_step_s = half_car_imex.MAX_STEP_S if imex else 5e-3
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
    if method != 'dormand_prince':
        bundle = (
            model.mass, np.searchsorted(nz_row, np.arange(N_DOF + 1)).astype(np.int64),
            nz_col.astype(np.int64), stacked[nz_row, nz_col].copy(), model.static_load,
            model.stiffness, model.damping, np.stack([c.left, c.right]), c.u0_m,
            1.0 / c.step_m, par, trk, float(speed_m_s), float(accel_m_s2), rails, rail_s0,
            1.0 / track_spacing_m,
        )  # fmt: skip
        common = (x, bundle, duration, float(spacing_m), out, float(rtol), atol_vector,
                  float(max_step_s), int(max_steps), _WHEELSET_INDEX)  # fmt: skip
        if imex:
            written, reason, t_stop, s_stop, steps, nfev = half_car_imex.integrate_imex_run(
                *common, half_car_imex.JACOBIAN_EVERY, half_car_imex.kink_cells(c),
                half_car_imex.CELLS_PER_STEP,
            )  # fmt: skip
        else:
            written, reason, t_stop, s_stop, steps, nfev = half_car_loops.integrate_rosw_run(
                *common, JACOBIAN_EVERY
            )
        states = out[:written]
        loads = np.zeros((written, 2, 2, 3))
        if written:
            t_rows = _row_times(written, spacing_m, speed_m_s, accel_m_s2)
            half_car_loops.row_loads(states, t_rows, bundle, loads)
    else:
        loads = np.zeros((n_out, 2, 2, 3))
        arguments = (
            x, model.mass, nz_row.astype(np.int64), nz_col.astype(np.int64),
            stacked[nz_row, nz_col].copy(), model.static_load,
            np.stack([c.left, c.right]), c.u0_m, 1.0 / c.step_m, par, trk, float(speed_m_s),
            float(accel_m_s2), duration, float(spacing_m), out, float(rtol), atol_vector,
            float(max_step_s), int(max_steps), _A, _C, _E, _P, rails, rail_s0,
            1.0 / track_spacing_m, loads,
        )  # fmt: skip
        written, reason, t_stop, s_stop, steps, nfev = _integrate(*arguments, 0)
        states = out[:written]
        good = int(np.argmin(np.all(np.isfinite(states), axis=1))) if written else 0
        if written and not np.all(np.isfinite(states)):
            states = states[:good]
        if states.shape[0]:
            _integrate(*arguments, states.shape[0])  # wheel loads at the rows
        loads = loads[: states.shape[0]]
    s_m = np.arange(states.shape[0], dtype=np.float64) * spacing_m
    t_s = _row_times(states.shape[0], spacing_m, speed_m_s, accel_m_s2)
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


def warm_up(model: HalfCarModel, x0: Array, method: str = 'dormand_prince') -> float:
    """Compile (or load from numba's cache) a method's loop with a tiny run; returns seconds."""
    start = time.perf_counter()
    simulate_fast(
        model, SinusoidalTrack(alignment_amplitude_m=0.0), speed_m_s=30.0, distance_m=0.05,
        x0=x0, spacing_m=0.05, method=method,
    )  # fmt: skip
    return time.perf_counter() - start
