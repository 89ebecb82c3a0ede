"""Compiled right-hand side of the half car (:mod:`sim_core.bogie.half_car`), its stiff Jacobian blocks.

:func:`wheelset_forces` is the contact of one wheelset (both wheels, after
:func:`sim_core.bogie.half_car.wheel_forces`), :func:`rhs` the whole derivative (suspension
Q0 - K q - C q̇ plus both wheelsets), :func:`jacobian_blocks` the 9 × 9 Jacobian of each
wheelset's own states (y, z, φ, ψ, their rates and β: the contact, which holds every stiff mode,
and the wheelset's own suspension terms) with the time derivative of its right-hand side, by
finite differences of :func:`wheelset_forces` only.

``tabs`` (2, n, 14) are the left and right tables of :class:`~sim_core.bogie.half_car.HalfCarContact`,
interpolated linearly as :meth:`~sim_core.bogie.half_car.HalfCarContact.row` does (end rows beyond).

par = [r0, I_spin, G, μ, law, wheelbase, climb_left, climb_right, nadal_limit, nadal_window,
lift_window]; trk = [A_align, λ_align, φ_align, A_gauge, λ_gauge, φ_gauge, run_in, tabulated]:
with tabulated = 1 the rails (n, 2) = (y_left, y_right) at s = rail_s0 + k / rail_inv_ds are
interpolated linearly instead of the sinusoid. diag (2, 2, 5) receives per wheelset and wheel
u, the normal approach, Y, Q and N.
"""

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = [
    'VERSION',
    'jacobian_blocks',
    'loaded_wheel',
    'rails_at',
    'rhs',
    'wheelset_forces',
    'wheelset_index',
]

Array = NDArray[np.float64]

#: Bump on any change of the compiled functions below (callers check it against their copy).
VERSION = 5

_FLAGS = {'nsz', 'arcp', 'contract', 'afn', 'reassoc'}  # fast-math, keeping the NaN/Inf checks


def wheelset_index() -> NDArray[np.int64]:
    """State indices (2, 9) of each wheelset's block: y, z, φ, ψ, their rates, β."""
    return np.array(
        [[4 * i + r for r in range(4)] + [14 + 4 * i + r for r in range(4)] + [28 + i]
         for i in range(2)],
        dtype=np.int64,
    )  # fmt: skip


@njit(cache=True, error_model='numpy', fastmath=_FLAGS, inline='always')
def _cell(tabs: Array, side: int, kk: int, col: int, f: float) -> float:
    """Column ``col`` of the table of ``side`` interpolated at fraction f of cell kk."""
    low = tabs[side, kk, col]
    return float(low + f * (tabs[side, kk + 1, col] - low))


@njit(cache=True, error_model='numpy', fastmath=_FLAGS, inline='always')
def rails_at(
    s_i: float, trk: Array, rails: Array, rail_s0: float, rail_inv_ds: float
) -> tuple[float, float]:
    """(y_left, y_right) at distance s_i: the sinusoid with its run-in, or the sampled rails."""
    if trk[7] != 0.0:
        n_rail = rails.shape[0]
        pos_s = (s_i - rail_s0) * rail_inv_ds
        kr = math.floor(pos_s)
        kr = min(max(kr, 0), n_rail - 2)
        fr = min(max(pos_s - kr, 0.0), 1.0)
        return (
            rails[kr, 0] + fr * (rails[kr + 1, 0] - rails[kr, 0]),
            rails[kr, 1] + fr * (rails[kr + 1, 1] - rails[kr, 1]),
        )
    run_in = trk[6]
    w = 1.0
    if run_in > 0.0 and s_i < run_in:
        w = 0.5 * (1.0 - math.cos(math.pi * max(s_i / run_in, 0.0)))
    align = 0.0
    if trk[0] != 0.0:
        align = w * trk[0] * math.sin(2.0 * math.pi * s_i / trk[1] + trk[2])
    gauge = 0.0
    if trk[3] != 0.0:
        gauge = w * trk[3] * math.sin(2.0 * math.pi * s_i / trk[4] + trk[5])
    return align + 0.5 * gauge, align - 0.5 * gauge


@njit(cache=True, error_model='numpy', fastmath=_FLAGS, inline='always')
def loaded_wheel(
    sg: float, approach: float, rad: float, arm: float, cosd: float, sind: float, n0: float,
    q0: float, a0: float, b0: float, c11: float, c22: float, c23: float, phi: float,
    psi: float, yd: float, zd: float, phid: float, psid: float, v: float, omega: float,
    cos_phi: float, sin_phi: float, law: int, g_mod: float, mu: float,
) -> tuple[float, float, float, float, float, float]:  # fmt: skip
    """One wheel pressed on its rail (approach > 0): (lateral and vertical force on the wheelset,
    its roll, yaw and spin moments, the normal force), as :func:`sim_core.bogie.half_car.wheel_forces`.

    sg = +1 for the left wheel, -1 for the right; the table values (radius, arm, cos δ, sin δ,
    static force and penetration, semi-axes, Kalker coefficients) at the wheel's contact, the
    wheelset's roll, yaw and rates, the speed V, the spin Ω and cos φ, sin φ; law 0 is
    Shen–Hedrick–Elkins, 1 Polach.
    """
    ratio_n = approach / q0
    scl = math.sqrt(ratio_n)  # (N/N0)^(1/3) = (q/q0)^(1/2)
    nrm = n0 * ratio_n * scl
    sa = a0 * scl
    sb = b0 * scl
    xi_x = (v + psi * yd + rad * (psi * phid - omega) - sg * arm * psid) / v
    xi_y = (
        (yd - v * psi + phi * zd + rad * phid) * cosd
        + sg * (zd + sg * arm * phid - phi * yd) * sind
    ) / v
    spin = (-sg * (omega - psi * phid) * sind + psid * cosd) / v
    gab = g_mod * sa * sb
    fxl = -gab * c11 * xi_x
    fyl = -gab * (c22 * xi_y + math.sqrt(sa * sb) * c23 * spin)
    mun = mu * nrm
    fx = 0.0
    fy = 0.0
    if law == 0:  # Shen–Hedrick–Elkins
        fl = math.sqrt(fxl * fxl + fyl * fyl)
        if fl > 0.0:
            uu = fl / mun
            sat = mun * (uu - uu * uu / 3.0 + uu * uu * uu / 27.0) if uu < 3.0 else mun
            fx = fxl * sat / fl
            fy = fyl * sat / fl
    else:  # Polach
        xi_yc = xi_y + spin * sa
        if abs(xi_yc) <= abs(xi_y):
            xi_yc = xi_y
        s_c = math.sqrt(xi_x * xi_x + xi_yc * xi_yc)
        if s_c > 0.0:
            s_abs = math.sqrt(xi_x * xi_x + xi_y * xi_y)
            c_jj = 0.0
            if s_abs > 0.0:
                c_jj = math.sqrt((c11 * xi_x / s_abs) ** 2 + (c22 * xi_y / s_abs) ** 2)
            eps = 0.25 * g_mod * math.pi * sa * sb * c_jj * s_c / mun
            total = 2.0 * mun / math.pi * (eps / (1.0 + eps * eps) + math.atan(eps))
            k_s = 1.0 + 6.3 * (1.0 - math.exp(-sa / sb))
            eps_m = 8.0 / 3.0 * g_mod * sb * math.sqrt(sa * sb) / mun * c23 * s_c / k_s
            dl = (eps_m * eps_m - 1.0) / (eps_m * eps_m + 1.0)
            k_m = abs(eps_m) * (dl**3 / 3.0 - dl * dl / 2.0 + 1.0 / 6.0) - (
                math.sqrt((1.0 - dl * dl) ** 3) / 3.0
            )
            f_spin = -9.0 / 16.0 * sa * mun * k_m * k_s * spin / s_c
            fx = -total * xi_x / s_c
            fy = -(total * xi_y / s_c + f_spin)
    cosa = cosd * cos_phi - sg * sind * sin_phi  # cos(δ ± φ)
    sina = sind * cos_phi + sg * cosd * sin_phi  # sin(δ ± φ)
    force_x = fx - fy * psi * cosd
    fy_w = fx * psi + fy * cosa - sg * nrm * sina
    fz_w = sg * fy * sina + nrm * cosa
    return (
        fy_w, fz_w, sg * arm * fz_w + rad * fy_w, -sg * arm * (force_x + fy_w * psi),
        -rad * (force_x + fy_w * psi), nrm,
    )  # fmt: skip


@njit(cache=True, error_model='numpy', fastmath=_FLAGS, inline='always')
def wheelset_forces(
    i: int, ts: float, xs: Array, tabs: Array, u0: float, inv_step: float, par: Array,
    trk: Array, v0: float, acc: float, rails: Array, rail_s0: float, rail_inv_ds: float,
    out: Array, diag: Array,
) -> None:  # fmt: skip
    """Contact of wheelset i at (ts, xs): out[i] = (Q_y, Q_z, Q_roll, Q_yaw, dβ/dt), diag[i] set.

    Q_roll and Q_yaw include the gyroscopic moments; dβ/dt includes -V̇/r0.
    """
    ndof = 14
    n_tab = tabs.shape[1]
    r0, i_spin, g_mod, mu = par[0], par[1], par[2], par[3]
    law = int(par[4])
    s_i = v0 * ts + 0.5 * acc * ts * ts - i * par[5]
    v = v0 + acc * ts
    y_left, y_right = rails_at(s_i, trk, rails, rail_s0, rail_inv_ds)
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
        sg = 1.0 if side == 0 else -1.0
        u = y - (y_left if side == 0 else y_right)
        pos = (u - u0) * inv_step
        kk = min(max(math.floor(pos), 0), n_tab - 2)
        f = min(max(pos - kk, 0.0), 1.0)
        rad = _cell(tabs, side, kk, 0, f)
        arm = _cell(tabs, side, kk, 2, f)
        cosd = _cell(tabs, side, kk, 12, f)
        sind = _cell(tabs, side, kk, 13, f)
        height = _cell(tabs, side, kk, 3, f)
        approach = _cell(tabs, side, kk, 4, f) - (z - height + sg * phi * arm) * cosd
        fy_w = 0.0
        fz_w = 0.0
        nrm = 0.0
        if approach > 0.0:
            fy_w, fz_w, roll_w, yaw_w, spin_w, nrm = loaded_wheel(
                sg, approach, rad, arm, cosd, sind, _cell(tabs, side, kk, 5, f),
                _cell(tabs, side, kk, 6, f), _cell(tabs, side, kk, 7, f),
                _cell(tabs, side, kk, 8, f), _cell(tabs, side, kk, 9, f),
                _cell(tabs, side, kk, 10, f), _cell(tabs, side, kk, 11, f), phi, psi, yd, zd,
                phid, psid, v, omega, cos_phi, sin_phi, law, g_mod, mu,
            )  # fmt: skip
            tot_y += fy_w
            tot_z += fz_w
            tot_roll += roll_w
            tot_yaw += yaw_w
            tot_spin += spin_w
        diag[i, side, 0] = u
        diag[i, side, 1] = approach
        diag[i, side, 2] = -sg * fy_w
        diag[i, side, 3] = fz_w
        diag[i, side, 4] = nrm
    gyro = i_spin * omega
    out[i, 0] = tot_y
    out[i, 1] = tot_z
    out[i, 2] = tot_roll + gyro * psid
    out[i, 3] = tot_yaw - gyro * phid
    out[i, 4] = tot_spin / i_spin - acc / r0


@njit(cache=True, error_model='numpy', fastmath=_FLAGS, inline='always')
def rhs(
    ts: float, xs: Array, mass: Array, nz_ptr: NDArray[np.int64], nz_col: NDArray[np.int64],
    nz_val: Array, Q0: Array, tabs: Array, u0: float, inv_step: float, par: Array, trk: Array,
    v0: float, acc: float, rails: Array, rail_s0: float, rail_inv_ds: float, out: Array,
    forces: Array, diag: Array,
) -> None:  # fmt: skip
    """out = dx/dt at (ts, xs); forces (2, 5) and diag receive each wheelset's contact."""
    ndof = 14
    for r in range(ndof):  # Q = Q0 - [K C] [q; q̇] by rows (CSR: row r holds nz_ptr[r]:nz_ptr[r+1])
        acc_r = Q0[r]
        for e in range(nz_ptr[r], nz_ptr[r + 1]):
            acc_r -= nz_val[e] * xs[nz_col[e]]
        out[ndof + r] = acc_r
    for i in range(2):
        wheelset_forces(
            i, ts, xs, tabs, u0, inv_step, par, trk, v0, acc, rails, rail_s0, rail_inv_ds,
            forces, diag,
        )  # fmt: skip
        for r in range(4):
            out[ndof + 4 * i + r] += forces[i, r]
        out[2 * ndof + i] = forces[i, 4]
    for j in range(ndof):
        out[j] = xs[ndof + j]
        out[ndof + j] /= mass[j]


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def jacobian_blocks(
    ts: float, xs: Array, forces: Array, mass: Array, stiffness: Array, damping: Array,
    tabs: Array, u0: float, inv_step: float, par: Array, trk: Array, v0: float, acc: float,
    rails: Array, rail_s0: float, rail_inv_ds: float, index: NDArray[np.int64], jac: Array,
    f_t: Array,
) -> None:  # fmt: skip
    """jac (2, 9, 9): ∂f/∂x of each wheelset's states; f_t: ∂f/∂t of them (0 elsewhere).

    ``forces`` are those of :func:`rhs` at (ts, xs). Differences of the contact: central in the
    states that change sign in the track's mirror image (y, φ, ψ and their rates), so that at a
    symmetric state W couples the vertical motion into the lateral one only by rounding (one-sided
    differences would by their second-order terms), forward in z, ż, β and t; steps 1e-8 m or
    rad on positions, 1e-6 on rates and β, 1e-7 s. The suspension terms within the block are
    exact (-K/m, -C/m); those coupling to the frame are left out (a W-method allows it).
    """
    probe = xs.copy()
    moved = np.empty((2, 5))
    back = np.empty((2, 5))
    scratch = np.empty((2, 2, 5))
    for j in range(f_t.shape[0]):
        f_t[j] = 0.0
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
        for c in range(10):
            central = c != 1 and c != 5 and c < 8
            delta = 1e-8 if c < 4 else (1e-6 if c < 9 else 1e-7)
            j = index[i, min(c, 8)]
            if c < 9:
                probe[j] = xs[j] + delta
            wheelset_forces(
                i, ts + (delta if c == 9 else 0.0), probe, tabs, u0, inv_step, par, trk, v0,
                acc, rails, rail_s0, rail_inv_ds, moved, scratch,
            )  # fmt: skip
            if central:
                probe[j] = xs[j] - delta
                wheelset_forces(
                    i, ts, probe, tabs, u0, inv_step, par, trk, v0, acc, rails, rail_s0,
                    rail_inv_ds, back, scratch,
                )  # fmt: skip
            else:
                for r in range(5):
                    back[i, r] = forces[i, r]
            width = 2.0 * delta if central else delta
            if c < 9:
                probe[j] = xs[j]
                for r in range(4):
                    jac[i, 4 + r, c] += (moved[i, r] - back[i, r]) / width / mass[4 * i + r]
                jac[i, 8, c] = (moved[i, 4] - back[i, 4]) / width
            else:
                for r in range(4):
                    f_t[index[i, 4 + r]] = (moved[i, r] - back[i, r]) / width / mass[4 * i + r]
                f_t[index[i, 8]] = (moved[i, 4] - back[i, 4]) / width
