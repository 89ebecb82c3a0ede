"""Compiled run of the nonlinear wheelset and its hunting branch (nonlinear critical speed).

The right-hand side of :func:`sim_core.nonlinear_wheelset.reference_rhs` is written out again in
scalar form and compiled with numba (``@njit(cache=True)``), together with an adaptive
Dormand–Prince 5(4) loop: the coefficients are scipy's (:class:`scipy.integrate.RK45`: A, B, C,
the error weights E and the dense-output matrix P), the error is measured in the RMS norm scaled
by atol + rtol max(|x|, |x_new|) and the step follows h ← h min(10, max(0.2, 0.9 err^(-1/5)))
(Hairer, Nørsett & Wanner, Solving ODEs I, §II.4-II.6). Rows are written at a fixed distance
spacing from the continuous extension.
After every accepted step the wheels are checked at the new state (the FSAL stage): flange climb
(u beyond the table's climb limit), wheel lift (a quasi-static normal force ≤ 0) and derailment
(Nadal's Y/Q above its limit on a wheel over ``nadal_window_m``); the run stops with the reason,
s and t, and no non-finite row is returned.
"""

import math
import time

import numpy as np
from numba import njit
from numpy.typing import NDArray
from scipy.integrate import RK45

from sim_core.errors import ParameterError
from sim_core.half_car import CREEP_LAWS, STOP_REASONS, HalfCarRun, RailTrack
from sim_core.nonlinear_wheelset import (
    NonlinearWheelset,
    RailSamples,
    output_times_s,
    run_duration_s,
)
from sim_core.track.sinusoidal import SinusoidalTrack
from sim_core.validate import positive

__all__ = ['simulate_fast', 'warm_up']

Array = NDArray[np.float64]
_TABLEAU = tuple(np.ascontiguousarray(m, dtype=np.float64) for m in (RK45.A, RK45.B, RK45.C))
_ERROR, _DENSE = (np.ascontiguousarray(m, dtype=np.float64) for m in (RK45.E, RK45.P))


@njit(cache=True, error_model='numpy')
def _saturate(law, fxl, fyl, xi_x, xi_y, spin, c11, c22, c23, a, b, n, mu, g):  # type: ignore[no-untyped-def]
    """Creep force (Fx, Fy) from the linear forces: law 0 Shen–Hedrick–Elkins, 1 Polach."""
    limit = mu * n
    if law == 0:
        linear = math.hypot(fxl, fyl)
        if linear == 0.0:
            return 0.0, 0.0
        u = linear / limit
        ratio = (1.0 - u / 3.0 + u * u / 27.0) if u < 3.0 else 1.0 / u
        return fxl * ratio, fyl * ratio
    augmented = xi_y + spin * a
    xi_c = augmented if abs(augmented) > abs(xi_y) else xi_y
    s_c = math.hypot(xi_x, xi_c)
    if s_c == 0.0:
        return 0.0, 0.0
    s_t = math.hypot(xi_x, xi_y)
    weight = math.hypot(c11 * xi_x / s_t, c22 * xi_y / s_t) if s_t > 0.0 else 0.0
    eps = 0.25 * g * math.pi * a * b * weight * s_c / limit
    resultant = 2.0 * limit / math.pi * (eps / (1.0 + eps * eps) + math.atan(eps))
    k_s = 1.0 + 6.3 * (1.0 - math.exp(-a / b))
    eps_m = 8.0 / 3.0 * g * b * math.sqrt(a * b) / limit * c23 * s_c / k_s
    dl = (eps_m * eps_m - 1.0) / (eps_m * eps_m + 1.0)
    k_m = abs(eps_m) * (dl**3 / 3.0 - dl * dl / 2.0 + 1.0 / 6.0) - (1.0 - dl * dl) ** 1.5 / 3.0
    spin_force = -9.0 / 16.0 * a * limit * k_m * k_s * spin / s_c
    return -resultant * xi_x / s_c, -(resultant * xi_y / s_c + spin_force)


@njit(cache=True, error_model='numpy')
def _rhs(x, s, v, par, tabs, u0, inv_step, rails, rail_s0, rail_inv, dx, diag, rows):  # type: ignore[no-untyped-def]
    """dx (4,) at (s, v); diag (2, 4) = (u, N, Y, Q) per wheel; par: see :func:`_kernel_par`."""
    r0, mass, inertia, k_y, c_y, k_psi, c_psi, load, mu, g = par[:10]
    law = int(par[10])
    y, psi, ydot, psidot = x[0], x[1], x[2], x[3]
    pos = (s - rail_s0) * rail_inv
    kr = min(max(math.floor(pos), 0), rails.shape[0] - 2)
    fr = min(max(pos - kr, 0.0), 1.0)
    n_tab = tabs.shape[1]
    xi = np.empty((2, 3))
    for w in range(2):
        rail = rails[kr, w] + fr * (rails[kr + 1, w] - rails[kr, w])
        u = y - rail
        diag[w, 0] = u
        p = (u - u0) * inv_step
        kk = min(max(math.floor(p), 0), n_tab - 2)
        fk = min(max(p - kk, 0.0), 1.0)
        for col in range(14):
            rows[w, col] = tabs[w, kk, col] + fk * (tabs[w, kk + 1, col] - tabs[w, kk, col])
        sg = 1.0 - 2.0 * w
        xi[w, 0] = 1.0 - rows[w, 0] / r0 + (psi * ydot - sg * rows[w, 2] * psidot) / v
        xi[w, 1] = (ydot - v * psi) * rows[w, 12] / v
        xi[w, 2] = (-sg * (v / r0) * rows[w, 13] + psidot * rows[w, 12]) / v
    fx = np.zeros(2)
    fy = np.zeros(2)
    for _ in range(2):
        for w in range(2):
            diag[w, 1] = (0.5 * load - (1.0 - 2.0 * w) * fy[w] * rows[w, 13]) / rows[w, 12]
        for w in range(2):
            n = diag[w, 1]
            if n <= 0.0:
                fx[w] = 0.0
                fy[w] = 0.0
                continue
            scale = (n / rows[w, 5]) ** (1.0 / 3.0)
            a = rows[w, 7] * scale
            b = rows[w, 8] * scale
            gab = g * a * b
            fxl = -gab * rows[w, 9] * xi[w, 0]
            fyl = -gab * (rows[w, 10] * xi[w, 1] + math.sqrt(a * b) * rows[w, 11] * xi[w, 2])
            fx[w], fy[w] = _saturate(
                law, fxl, fyl, xi[w, 0], xi[w, 1], xi[w, 2], rows[w, 9], rows[w, 10],
                rows[w, 11], a, b, n, mu, g,
            )  # fmt: skip
    lateral = -k_y * y - c_y * ydot
    yaw = -k_psi * psi - c_psi * psidot
    for w in range(2):
        sg = 1.0 - 2.0 * w
        n = max(diag[w, 1], 0.0)
        arm, cosd, sind = rows[w, 2], rows[w, 12], rows[w, 13]
        force_y = fx[w] * psi + fy[w] * cosd - sg * n * sind
        lateral += force_y
        yaw -= sg * arm * (fx[w] - fy[w] * psi * cosd + force_y * psi)
        diag[w, 2] = -sg * force_y
        diag[w, 3] = sg * fy[w] * sind + n * cosd
    dx[0] = ydot
    dx[1] = psidot
    dx[2] = lateral / mass
    dx[3] = yaw / inertia


@njit(cache=True, error_model='numpy')
def _integrate(  # type: ignore[no-untyped-def]
    x0,
    par,
    ev,
    tabs,
    u0,
    inv_step,
    rails,
    rail_s0,
    rail_inv,
    v0,
    acc,
    t_end,
    t_out,
    out,
    rtol,
    atol,
    h_max,
    max_steps,
    ta,
    tb,
    tc,
    te,
    tp,
):
    """Dormand–Prince run from x0 over [0, t_end]; rows of ``out`` at the times ``t_out``.

    ev = [climb_left, climb_right, nadal_limit, nadal_window]. Returns (rows written, reason
    index of STOP_REASONS, t_stop, s_stop, steps, evaluations).
    """
    k = np.zeros((7, 4))
    diag = np.zeros((2, 4))
    rows = np.zeros((2, 14))
    x = x0.copy()
    xs = np.zeros(4)
    x_new = np.zeros(4)
    t, h, steps, nfev, written, reason = 0.0, min(1e-4, h_max), 0, 1, 0, 0
    nadal_from = -1.0
    _rhs(x, 0.0, v0, par, tabs, u0, inv_step, rails, rail_s0, rail_inv, k[0], diag, rows)
    while written < t_out.shape[0] and t_out[written] <= 0.0:
        out[written] = x
        written += 1
    while t < t_end * (1.0 - 1e-14):
        if steps >= max_steps:
            reason = 5
            break
        h = min(h, t_end - t)
        for stage in range(1, 7):
            for j in range(4):
                acc_j = x[j]
                for m in range(stage):
                    coef = ta[stage, m] if stage < 6 else tb[m]
                    acc_j += h * coef * k[m, j]
                xs[j] = acc_j
            ts = t + (tc[stage] if stage < 6 else 1.0) * h
            _rhs(xs, v0 * ts + 0.5 * acc * ts * ts, v0 + acc * ts, par, tabs, u0, inv_step,
                 rails, rail_s0, rail_inv, k[stage], diag, rows)  # fmt: skip
            nfev += 1
        err = 0.0
        finite = True
        for j in range(4):
            x_new[j] = xs[j]
            e_j = 0.0
            for m in range(7):
                e_j += te[m] * k[m, j]
            sc = atol + rtol * max(abs(x[j]), abs(x_new[j]))
            err += (h * e_j / sc) ** 2
            finite = finite and math.isfinite(x_new[j])
        err = math.sqrt(err / 4.0)
        if not (finite and math.isfinite(err)) or err > 1.0:
            h *= 0.2 if not (finite and math.isfinite(err)) else max(0.2, 0.9 * err**-0.2)
            if h < 1e-12:
                reason = 4 if not finite else 5
                break
            continue
        # accepted: rows inside (t, t + h] from the continuous extension
        while written < t_out.shape[0] and t_out[written] <= t + h:
            theta = (t_out[written] - t) / h
            for j in range(4):
                q = 0.0
                for m in range(7):
                    q += k[m, j] * theta * (tp[m, 0] + theta * (tp[m, 1] + theta * (
                        tp[m, 2] + theta * tp[m, 3])))  # fmt: skip
                out[written, j] = x[j] + h * q
            written += 1
        t += h
        steps += 1
        for j in range(4):
            x[j] = x_new[j]
            k[0, j] = k[6, j]
        h = min(h * min(10.0, 0.9 * max(err, 1e-10) ** -0.2), h_max)
        s_now = v0 * t + 0.5 * acc * t * t  # diag holds the wheels at the new state (FSAL)
        if diag[0, 0] > ev[0] or diag[1, 0] < ev[1]:
            reason = 1
        elif diag[0, 1] <= 0.0 or diag[1, 1] <= 0.0:
            reason = 2
        else:
            quotient = max(diag[0, 2] / diag[0, 3], diag[1, 2] / diag[1, 3])
            if quotient > ev[2]:
                nadal_from = s_now if nadal_from < 0.0 else nadal_from
                if s_now - nadal_from >= ev[3]:
                    reason = 3
            else:
                nadal_from = -1.0
        if reason != 0:
            break
    return written, reason, t, v0 * t + 0.5 * acc * t * t, steps, nfev


def _kernel_par(model: NonlinearWheelset) -> Array:
    p = model.params
    return np.array(
        [
            model.contact.nominal_radius_m, p.mass_kg, p.yaw_inertia_kg_m2,
            p.lateral_stiffness_n_per_m, p.lateral_damping_n_s_per_m,
            p.yaw_stiffness_n_m_per_rad, p.yaw_damping_n_m_s_per_rad, p.axle_load_n,
            p.friction_coefficient, p.shear_modulus_pa * p.creep_factor,
            float(CREEP_LAWS[p.creep_law]),
        ]
    )  # fmt: skip


_MESSAGES = {
    'completed': 'reached the end of the run',
    'flange_climb': 'a wheel passed the flange-climb limit of its contact table',
    'wheel_lift': 'a wheel lifted off its rail (quasi-static normal force <= 0)',
    'derailment': 'Nadal quotient Y/Q above {limit:.3g} over {window:g} m',
    'non_finite': 'the state became non-finite',
    'step_size': 'the step size collapsed or the step budget ran out',
}


def simulate_fast(
    model: NonlinearWheelset,
    track: RailTrack,
    *,
    speed_m_s: float,
    distance_m: float,
    x0: Array,
    spacing_m: float = 0.25,
    accel_m_s2: float = 0.0,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    max_step_s: float = 0.01,
    max_steps: int = 50_000_000,
    track_spacing_m: float = 0.05,
) -> HalfCarRun:
    """Compiled run; arguments and result as :func:`~sim_core.nonlinear_wheelset.simulate_reference`
    (``states`` (n, 4)), plus the Nadal derailment event and the step bounds.

    The speed is V(t) = ``speed_m_s`` + ``accel_m_s2`` t; the track is read on the rail grid of
    :class:`~sim_core.nonlinear_wheelset.RailSamples` every ``track_spacing_m``.
    """
    duration = run_duration_s(speed_m_s, distance_m, accel_m_s2)
    for name, value in (('spacing_m', spacing_m), ('rtol', rtol), ('atol', atol)):
        positive(name, value)
    positive('max_step_s', max_step_s)
    x = np.array(x0, dtype=np.float64)
    if x.shape != (4,) or not np.all(np.isfinite(x)):
        raise ParameterError(f'x0 must be 4 finite numbers, got {x0!r}')
    rails = RailSamples.of(track, distance_m, track_spacing_m)
    c = model.contact
    s_out = np.arange(math.floor(distance_m / spacing_m + 1e-9) + 1, dtype=np.float64) * spacing_m
    t_out = np.minimum(output_times_s(s_out, speed_m_s, accel_m_s2), duration)
    out = np.zeros((s_out.size, 4))
    window = model.params.nadal_window_m
    ev = np.array([c.climb_left_m, c.climb_right_m, model.nadal_limit, window])
    written, reason, t_stop, s_stop, steps, nfev = _integrate(  # type: ignore[call-arg]
        x, _kernel_par(model), ev, np.stack([c.left, c.right]), c.u0_m, 1.0 / c.step_m,
        np.ascontiguousarray(rails.rails), rails.s0_m, 1.0 / rails.step_m, float(speed_m_s),
        float(accel_m_s2), duration, t_out, out, float(rtol), float(atol), float(max_step_s),
        int(max_steps), *_TABLEAU, _ERROR, _DENSE,
    )  # fmt: skip
    name = STOP_REASONS[reason]
    detail = _MESSAGES[name].format(limit=model.nadal_limit, window=window)
    t_s = t_out[:written]
    return HalfCarRun(
        s_m=s_out[:written], t_s=t_s, states=out[:written],
        speed_m_s=np.asarray(speed_m_s + accel_m_s2 * t_s, dtype=np.float64), stop_reason=name,
        stop_s_m=float(s_stop), stop_t_s=float(t_stop),
        message=f'{detail} at s = {s_stop:.3f} m, t = {t_stop:.4f} s', steps=int(steps),
        evaluations=int(nfev),
    )  # fmt: skip


def warm_up(model: NonlinearWheelset) -> float:
    """Compile (or load from numba's cache) the kernel with a tiny run; returns seconds taken."""
    start = time.perf_counter()
    simulate_fast(
        model, SinusoidalTrack(alignment_amplitude_m=0.0), speed_m_s=30.0, distance_m=0.5,
        x0=np.zeros(4), spacing_m=0.25,
    )  # fmt: skip
    return time.perf_counter() - start
