"""Compiled full-car run: :func:`sim_core.full_car.reference_rhs` in numba inside Dormand–Prince.

The integrator is that of :mod:`sim_core.half_car_fast` (Dormand–Prince 5(4) with FSAL, RMS error
norm scaled by atol + rtol max(|x|, |x_new|), PI step control, the 4th-order continuous extension
for output rows at a fixed distance spacing; its tables are imported from there); the right-hand
side is a separate njit function of this module (numba keys the cache on this file). The rails of
any track are sampled every ``track_spacing_m`` over the whole run and interpolated linearly.
After each accepted step the run stops at a flange climb (a wheel beyond the table's climb limit),
a wheel lift (zero normal approach over ``wheel_lift_window_m``) or a non-finite state.
The compiled wheel law is Shen–Hedrick–Elkins only; the reference
(:func:`sim_core.full_car.simulate_reference`) also has Polach's.
"""

import math
import time
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sim_core.errors import ParameterError
from sim_core.full_car import (
    N_DOF,
    N_STATE,
    N_WHEELSETS,
    FullCarModel,
    gyroscopic_coefficients,
    state_atol,
    validate_run,
)
from sim_core.half_car import STOP_REASONS, HalfCarRun, RailTrack
from sim_core.half_car_fast import _A, _C, _E, _P
from sim_core.track.sinusoidal import SinusoidalTrack
from sim_core.validate import positive

__all__ = ['compiled_rhs', 'simulate_fast', 'warm_up']

Array = NDArray[np.float64]
_FAST = {'nsz', 'arcp', 'contract', 'afn', 'reassoc'}  # fast-math keeping the finiteness checks


@njit(cache=True, error_model='numpy', fastmath=_FAST)
def _rhs(
    ts: float, xs: Array, dx: Array, diag: Array, mass: Array, nz_row: NDArray[np.int64],
    nz_col: NDArray[np.int64], nz_val: Array, Q0: Array, tabs: Array, u0: float,
    inv_step: float, par: Array, offsets: Array, v0: float, acc: float, rails: Array,
    rail_s0: float, rail_inv_ds: float, qv: Array, row: Array,
) -> None:  # fmt: skip
    """dx/dt at (ts, xs) into ``dx``; per wheel (u, approach, Y, Q, N) into ``diag`` (4, 2, 5).

    par = [r0, I_spin, G, μ, gyroscopic roll and yaw coefficients, 1 to drop the roll moment r F_y
    (:class:`~sim_core.full_car.FullCarParams` ``dytsi_wheelset_moments``)]; offsets (4,) of the wheelsets behind the leading one.
    """
    ndof = N_DOF
    n_tab = tabs.shape[1]
    n_rail = rails.shape[0]
    r0, i_spin, g_mod, mu, gyro_roll, gyro_yaw = par[0], par[1], par[2], par[3], par[4], par[5]
    roll_arm = 0.0 if par[6] != 0.0 else 1.0
    s_lead = v0 * ts + 0.5 * acc * ts * ts
    v = v0 + acc * ts
    for r in range(ndof):
        qv[r] = Q0[r]
    for e in range(nz_val.shape[0]):  # Q -= [K C] [q; q̇], non-zeros only
        qv[nz_row[e]] -= nz_val[e] * xs[nz_col[e]]
    for i in range(N_WHEELSETS):
        pos_s = (s_lead - offsets[i] - rail_s0) * rail_inv_ds
        kr = min(max(math.floor(pos_s), 0), n_rail - 2)
        fr = min(max(pos_s - kr, 0.0), 1.0)
        y_left = rails[kr, 0] + fr * (rails[kr + 1, 0] - rails[kr, 0])
        y_right = rails[kr, 1] + fr * (rails[kr + 1, 1] - rails[kr, 1])
        b4 = 4 * i
        y, z, phi, psi = xs[b4], xs[b4 + 1], xs[b4 + 2], xs[b4 + 3]
        yd, zd = xs[ndof + b4], xs[ndof + b4 + 1]
        phid, psid = xs[ndof + b4 + 2], xs[ndof + b4 + 3]
        omega = v / r0 + xs[2 * ndof + i]
        cos_phi, sin_phi = math.cos(phi), math.sin(phi)
        tot_y = tot_z = tot_roll = tot_yaw = tot_spin = 0.0
        for side in range(2):
            sg = 1.0 if side == 0 else -1.0
            u = y - (y_left if side == 0 else y_right)
            pos = (u - u0) * inv_step
            kk = min(max(math.floor(pos), 0), n_tab - 2)
            frac = min(max(pos - kk, 0.0), 1.0)
            for col in range(14):
                lo = tabs[side, kk, col]
                row[col] = lo + frac * (tabs[side, kk + 1, col] - lo)
            rad, arm, cosd, sind = row[0], row[2], row[12], row[13]
            approach = row[4] - (z - row[3] + sg * phi * arm) * cosd
            fy_w = fz_w = nrm = 0.0
            if approach > 0.0:
                ratio_n = approach / row[6]
                nrm = row[5] * ratio_n * math.sqrt(ratio_n)
                scl = math.sqrt(ratio_n)  # (N/N0)^(1/3) = (q/q0)^(1/2)
                sa, sb = row[7] * scl, row[8] * scl
                xi_x = (v + psi * yd + rad * (psi * phid - omega) - sg * arm * psid) / v
                xi_y = (
                    (yd - v * psi + phi * zd + rad * phid) * cosd
                    + sg * (zd + sg * arm * phid - phi * yd) * sind
                ) / v
                spin = (-sg * (omega - psi * phid) * sind + psid * cosd) / v
                gab = g_mod * sa * sb
                fxl = -gab * row[9] * xi_x
                fyl = -gab * (row[10] * xi_y + math.sqrt(sa * sb) * row[11] * spin)
                mun = mu * nrm
                fx = fy = 0.0
                fl = math.sqrt(fxl * fxl + fyl * fyl)
                if fl > 0.0:  # Shen–Hedrick–Elkins
                    uu = fl / mun
                    sat = mun * (uu - uu * uu / 3.0 + uu * uu * uu / 27.0) if uu < 3.0 else mun
                    fx, fy = fxl * sat / fl, fyl * sat / fl
                cosa = cosd * cos_phi - sg * sind * sin_phi  # cos(δ ± φ)
                sina = sind * cos_phi + sg * cosd * sin_phi  # sin(δ ± φ)
                force_x = fx - fy * psi * cosd
                fy_w = fx * psi + fy * cosa - sg * nrm * sina
                fz_w = sg * fy * sina + nrm * cosa
                tot_y += fy_w
                tot_z += fz_w
                tot_roll += sg * arm * fz_w + roll_arm * rad * fy_w
                tot_yaw += -sg * arm * (force_x + fy_w * psi)
                tot_spin += -rad * (force_x + fy_w * psi)
            diag[i, side, 0] = u
            diag[i, side, 1] = approach
            diag[i, side, 2] = -sg * fy_w
            diag[i, side, 3] = fz_w
            diag[i, side, 4] = nrm
        qv[b4] += tot_y
        qv[b4 + 1] += tot_z
        qv[b4 + 2] += tot_roll + gyro_roll * omega * psid
        qv[b4 + 3] += tot_yaw + gyro_yaw * omega * phid
        dx[2 * ndof + i] = tot_spin / i_spin - acc / r0
    for j in range(ndof):
        dx[j] = xs[ndof + j]
        dx[ndof + j] = qv[j] / mass[j]


@njit(cache=True, error_model='numpy', fastmath=_FAST)
def _integrate(
    x0: Array, mass: Array, nz_row: NDArray[np.int64], nz_col: NDArray[np.int64],
    nz_val: Array, Q0: Array, tabs: Array, u0: float, inv_step: float, par: Array,
    offsets: Array, limits: Array, v0: float, acc: float, t_end: float, s_spacing: float,
    out: Array, rtol: float, atol: Array, h_max: float, max_steps: int, ca: Array, cc: Array,
    ce: Array, cp: Array, rails: Array, rail_s0: float, rail_inv_ds: float,
) -> tuple[int, int, float, float, int, int]:  # fmt: skip
    """Integrate from x0 over [0, t_end]; rows of ``out`` at s = k s_spacing (module docstring).

    limits = [climb_left, climb_right, lift_window]. Returns (rows written, reason index,
    t_stop, s_stop, steps, evaluations).
    """
    n_state = x0.shape[0]
    k = np.zeros((7, n_state))
    x = x0.copy()
    xs = np.zeros(n_state)
    x_new = np.zeros(n_state)
    qv = np.zeros(N_DOF)
    row = np.zeros(14)
    diag = np.zeros((N_WHEELSETS, 2, 5))
    n_out = out.shape[0]
    for j in range(n_state):
        out[0, j] = x[j]
    written = 1
    t = 0.0
    h = min(1e-4, h_max)
    steps = nfev = reason = 0
    have_k0 = False
    lift_start = -1.0
    err_old = 1e-4
    while t < t_end * (1 - 1e-14):
        if steps >= max_steps:
            reason = 5
            break
        if t + h > t_end:
            h = t_end - t
        for stage in range(7):
            if stage == 0 and have_k0:
                continue
            for j in range(n_state):
                acc_j = x[j]
                for m in range(stage):
                    acc_j += h * ca[stage, m] * k[m, j]
                xs[j] = acc_j
            _rhs(
                t + cc[stage] * h, xs, k[stage], diag, mass, nz_row, nz_col, nz_val, Q0, tabs,
                u0, inv_step, par, offsets, v0, acc, rails, rail_s0, rail_inv_ds, qv, row,
            )  # fmt: skip
            nfev += 1
        for j in range(n_state):
            x_new[j] = xs[j]
        err = 0.0
        finite = True
        for j in range(n_state):
            e_j = 0.0
            for m in range(7):
                e_j += ce[m] * k[m, j]
            ratio_e = h * e_j / (atol[j] + rtol * max(abs(x[j]), abs(x_new[j])))
            err += ratio_e * ratio_e
            if not math.isfinite(x_new[j]):
                finite = False
        err = math.sqrt(err / n_state)
        if not finite or not math.isfinite(err):
            have_k0 = True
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
        stop = 0
        lifted = False
        for i in range(N_WHEELSETS):  # events at the new state (the FSAL stage's contact)
            if diag[i, 0, 0] > limits[0] or diag[i, 1, 0] < limits[1]:
                stop = 1
            if diag[i, 0, 1] <= 0.0 or diag[i, 1, 1] <= 0.0:
                lifted = True
        if lifted:
            if lift_start < 0.0:
                lift_start = s_new
            if s_new - lift_start >= limits[2] and stop == 0:
                stop = 2
        else:
            lift_start = -1.0
        if stop != 0:
            reason = stop
            break
        fac = min(5.0, max(0.1, fac11 / err_old**0.04 / 0.9))  # PI control, DOPRI5's beta
        err_old = max(err, 1e-4)
        h = min(h / fac, h_max)
    return written, reason, t, v0 * t + 0.5 * acc * t * t, steps, nfev


@njit(cache=True, error_model='numpy', fastmath=_FAST)
def _row_loads(
    states: Array, t_s: Array, loads: Array, mass: Array, nz_row: NDArray[np.int64],
    nz_col: NDArray[np.int64], nz_val: Array, Q0: Array, tabs: Array, u0: float,
    inv_step: float, par: Array, offsets: Array, v0: float, acc: float, rails: Array,
    rail_s0: float, rail_inv_ds: float,
) -> None:  # fmt: skip
    """(Y, Q, N) of every wheel at every row into ``loads`` (n, 4, 2, 3), by :func:`_rhs`."""
    n_state = states.shape[1]
    dx = np.zeros(n_state)
    diag = np.zeros((N_WHEELSETS, 2, 5))
    qv = np.zeros(N_DOF)
    row = np.zeros(14)
    for k in range(states.shape[0]):
        _rhs(
            t_s[k], states[k], dx, diag, mass, nz_row, nz_col, nz_val, Q0, tabs, u0, inv_step,
            par, offsets, v0, acc, rails, rail_s0, rail_inv_ds, qv, row,
        )  # fmt: skip
        for i in range(N_WHEELSETS):
            for side in range(2):
                for c in range(3):
                    loads[k, i, side, c] = diag[i, side, 2 + c]


def _kernel_inputs(
    model: FullCarModel, track: RailTrack, s_start_m: float, distance_m: float, ds_m: float
) -> tuple[tuple[Any, ...], Array, float]:
    """(model arguments of the kernels, rails (n, 2) from s_start_m on, rail_s0 = that start
    less ``s_start_m``: the kernels count s from the run's start)."""
    p, c = model.params, model.contact
    offsets = np.array(model.wheelset_offsets_m)
    s0 = s_start_m - offsets[-1] - 1.0
    n_rail = math.ceil((distance_m + offsets[-1] + 2.0) / ds_m) + 1
    geometry = track.sample(np.asarray(s0 + ds_m * np.arange(n_rail)))
    rails = np.column_stack([geometry.left_m, geometry.right_m]).astype(np.float64)
    if not np.all(np.isfinite(rails)):
        raise ParameterError('track: the rail geometry must be finite over the run')
    stacked = np.hstack([model.stiffness, model.damping])
    nz_row, nz_col = np.nonzero(stacked)
    par = np.array(
        [c.nominal_radius_m, p.wheelset_spin_inertia_kg_m2, p.shear_modulus_pa,
         p.friction_coefficient, *gyroscopic_coefficients(p), float(p.dytsi_wheelset_moments)]
    )  # fmt: skip
    model_args = (
        model.mass, nz_row.astype(np.int64), nz_col.astype(np.int64),
        stacked[nz_row, nz_col].copy(), model.static_load, np.stack([c.left, c.right]),
        c.u0_m, 1.0 / c.step_m, par, offsets,
    )  # fmt: skip
    return model_args, rails, s0 - s_start_m


def compiled_rhs(
    model: FullCarModel,
    x: Array,
    s_m: float,
    speed_m_s: float,
    accel_m_s2: float,
    track: RailTrack | None = None,
    ds_m: float = 0.05,
) -> Array:
    """dx/dt (66,) from the compiled right-hand side, with the arguments of
    :func:`sim_core.full_car.reference_rhs` (for tests; runs use :func:`simulate_fast`)."""
    rail_track = track if track is not None else SinusoidalTrack(alignment_amplitude_m=0.0)
    model_args, rails, s0 = _kernel_inputs(model, rail_track, s_m, 1.0, ds_m)
    dx = np.zeros(N_STATE)
    _rhs(  # type: ignore[call-arg]
        0.0, np.asarray(x, dtype=np.float64), dx, np.zeros((N_WHEELSETS, 2, 5)), *model_args,
        float(speed_m_s), float(accel_m_s2), rails, s0, 1.0 / ds_m, np.zeros(N_DOF),
        np.zeros(14),
    )  # fmt: skip
    return dx


def simulate_fast(
    model: FullCarModel,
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
    wheel_lift_window_m: float = 0.1,
) -> HalfCarRun:
    """Compiled run of the full car; arguments and result as
    :func:`~sim_core.full_car.simulate_reference`, plus the wheel-lift event and the ``loads``
    (n, 4, 2, 3): (Y, Q, N) of every wheel at every row, as ``wheel_out`` of
    :func:`~sim_core.full_car.reference_rhs` gives them."""
    if model.params.creep_law != 'shen_hedrick_elkins':
        raise ParameterError(
            f'the compiled full car has the shen_hedrick_elkins creep law only, '
            f'got {model.params.creep_law!r} (use full_car.simulate_reference)'
        )
    x, duration = validate_run(x0, speed_m_s, distance_m, spacing_m, accel_m_s2)
    positive('rtol', rtol)
    positive('max_step_s', max_step_s)
    positive('track_spacing_m', track_spacing_m)
    tolerance = state_atol() if atol is None else atol
    atol_vector = np.broadcast_to(np.asarray(tolerance, dtype=np.float64), (N_STATE,)).copy()
    if not np.all(np.isfinite(atol_vector) & (atol_vector > 0.0)):
        raise ParameterError(f'atol must be > 0 (a float or one value per state), got {atol!r}')
    n_out = math.floor(distance_m / spacing_m + 1e-9) + 1
    out = np.zeros((n_out, N_STATE))
    model_args, rails, s0 = _kernel_inputs(model, track, 0.0, distance_m, track_spacing_m)
    c = model.contact
    limits = np.array([c.climb_left_m, c.climb_right_m, wheel_lift_window_m])
    written, reason, t_stop, s_stop, steps, nfev = _integrate(  # type: ignore[call-arg]
        x, *model_args, limits, float(speed_m_s), float(accel_m_s2), duration,
        float(spacing_m), out, float(rtol), atol_vector, float(max_step_s), int(max_steps),
        _A, _C, _E, _P, rails, s0, 1.0 / track_spacing_m,
    )  # fmt: skip
    states = out[:written]
    s_m = np.arange(written, dtype=np.float64) * spacing_m
    if accel_m_s2 == 0.0:
        t_s = np.asarray(s_m / speed_m_s, dtype=np.float64)
    else:
        root = np.sqrt(speed_m_s**2 + 2 * accel_m_s2 * s_m)
        t_s = np.asarray((root - speed_m_s) / accel_m_s2, dtype=np.float64)
    loads = np.zeros((written, N_WHEELSETS, 2, 3))
    _row_loads(  # type: ignore[call-arg]
        states, t_s, loads, *model_args, float(speed_m_s), float(accel_m_s2), rails, s0,
        1.0 / track_spacing_m,
    )  # fmt: skip
    name = STOP_REASONS[reason]
    return HalfCarRun(
        s_m=s_m, t_s=t_s, states=states,
        speed_m_s=np.asarray(speed_m_s + accel_m_s2 * t_s, dtype=np.float64),
        stop_reason=name, stop_s_m=float(s_stop), stop_t_s=float(t_stop),
        message=f'{name.replace("_", " ")} at s = {s_stop:.3f} m, t = {t_stop:.4f} s',
        steps=int(steps), evaluations=int(nfev), loads=loads,
    )  # fmt: skip


def warm_up(model: FullCarModel, x0: Array) -> float:
    """Compile (or load from numba's cache) the kernel with a tiny run; returns seconds taken."""
    start = time.perf_counter()
    simulate_fast(
        model, SinusoidalTrack(alignment_amplitude_m=0.0), speed_m_s=30.0, distance_m=0.05,
        x0=x0, spacing_m=0.05,
    )  # fmt: skip
    return time.perf_counter() - start
