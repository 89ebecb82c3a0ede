"""Figures of `vmv rim … --plot`: the seed-001 figures the rim commands reproduce."""

import argparse
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim_core.rim.corrugation import (
    ElasticContact,
    SinusoidalCorrugation,
    elastic_wheel_response,
    rigid_wheel_acceleration_m_s2,
    wheel_centre_path,
)
from sim_core.rim.moving_load import (
    MovingLoad,
    load_point_amplitude,
    propagating_wavenumbers,
    resonance_curve,
    solution_region,
    steady_state_response,
)
from sim_core.rim.params import SEED_FOUNDATION_N_PER_M2, RimParameters
from sim_core.rim.waves import dispersion, free_group_velocity, free_phase_velocity

__all__ = ['plot_corrugation', 'plot_deflection', 'plot_dispersion', 'plot_moving_load']


def _pyplot() -> Any:
    # Imported here: plotting is optional (the plot extra) and only needed for --plot.
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: str) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _pyplot().close(fig)
    print(f'wrote {path}')


def plot_deflection(path: str, phi: NDArray[np.float64], cases: list[dict[str, Any]]) -> None:
    """Seed 001 Figs. 2-4: the rim deflection, curved and straight beam, per foundation."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(cases), figsize=(4.2 * len(cases), 3.6), squeeze=False)
    for ax, case, number in zip(axes[0], cases, range(2, 2 + len(cases)), strict=True):
        ax.plot(np.degrees(phi), 1e3 * case['curved_m'], label='curved beam')
        ax.plot(np.degrees(phi), 1e3 * case['straight_m'], '--', label='straight beam')
        ax.axhline(0.0, color='0.7', lw=0.8)
        ax.set_xlabel('Φ [deg]')
        ax.set_ylabel('w [mm] (towards the centre)')
        ax.set_title(f'cf. seed 001 Fig. {number}: c = {case["foundation_n_per_m2"]:.3g} N/m²')
        ax.legend()
    _save(fig, path)


def plot_dispersion(
    args: argparse.Namespace, params: RimParameters, k: NDArray[np.float64]
) -> None:
    """Seed 001 Figs. 5-7: dispersion of the free rim waves, phase and group velocity."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    ax = axes[0]
    for radius in (math.inf, 1.0, params.radius_m if not params.is_straight else 0.4325, 0.3):
        variant = RimParameters(
            foundation_n_per_m2=SEED_FOUNDATION_N_PER_M2[0],
            radius_m=radius,
            normal_force_n=params.normal_force_n,
        )
        d = dispersion(variant, k)
        ax.plot(
            k,
            d.phase_velocity_m_s,
            label=f'1/R = {0 if math.isinf(radius) else 1 / radius:.2f} 1/m',
        )
    ax.set_title('cf. Fig. 5: curvature, c = 2.26e8 N/m²')
    ax = axes[1]
    soft = RimParameters(foundation_n_per_m2=SEED_FOUNDATION_N_PER_M2[1], radius_m=params.radius_m)
    for n0 in (4e6, 2e6, 0.0, -2e6, -4e6):
        variant = RimParameters(
            foundation_n_per_m2=SEED_FOUNDATION_N_PER_M2[1],
            radius_m=params.radius_m,
            normal_force_n=n0,
        )
        d = dispersion(variant, k)
        ax.plot(k, d.phase_velocity_m_s, label=f'N0 = {n0 / 1e6:+.0f} MN')
    ax.set_title(f'cf. Fig. 6: residual force, c = 2.26e7 N/m², R = {soft.radius_m:g} m')
    for ax in axes[:2]:
        ax.set_xlabel('k [1/m]')
        ax.set_ylabel('v_f [m/s]')
        ax.set_ylim(0.0, 3000.0)
        ax.legend(fontsize=8)
    ax = axes[2]
    kappa = np.linspace(0.2, 4.0, 400)
    ax.plot(kappa, free_phase_velocity(kappa), 'k', label='V_f')
    ax.plot(kappa, free_group_velocity(kappa), 'k--', label='V_gr')
    speed = 1.2
    for omega in np.arange(0.0, 1.21, 0.3):
        ax.plot(kappa, speed - omega / kappa, lw=0.9, label=f'V − Ω/κ, Ω = {omega:.1f}')
    load = MovingLoad(speed=speed, frequency=0.0)
    for kap, cg in zip(*propagating_wavenumbers(load), strict=True):
        if kap > 0:
            ax.annotate(
                'ahead\n(V_gr > V_f)' if cg > 0 else 'behind\n(V_gr < V_f)',
                (kap, speed),
                xytext=(kap, speed + 0.6),
                arrowprops={'arrowstyle': '->'},
                ha='center',
            )
    ax.axhline(speed, color='0.5', lw=0.8)
    ax.set_ylim(0.0, 3.0)
    ax.set_xlabel('κ = k/a0')
    ax.set_ylabel('V')
    ax.set_title(f'cf. Fig. 7: phase and group velocity, V1 = {speed}')
    ax.legend(fontsize=7, loc='upper left', bbox_to_anchor=(1.0, 1.0))
    _save(fig, args.plot)


def _resonance(ax: Any, e: float, label: str, style: str = '-') -> None:
    kappa = np.geomspace(1e-3, 6.0, 2000)
    v, w = resonance_curve(kappa, e)
    ax.plot(v, w, style, label=label)


def plot_moving_load(path: str) -> None:
    """Seed 001 Figs. 8-11: resonance curves, solution regions and steady responses."""
    plt = _pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
    speeds = np.linspace(0.0, 2.0, 201)
    freqs = np.linspace(0.0, 1.6, 161)
    amp = load_point_amplitude(speeds[None, :], freqs[:, None], damping=0.05)
    ax = axes[0, 0]
    mesh = ax.pcolormesh(speeds, freqs, np.log10(amp), shading='auto', cmap='viridis')
    fig.colorbar(mesh, ax=ax, label='log10 |W_r(0)|')
    _resonance(ax, 0.0, 'resonance curve', 'w--')
    spacing = 2 * math.pi / 0.6
    ax.plot(speeds, 2 * math.pi * speeds / spacing, 'r:', label=f'V = Ωl/2π, l = {spacing:.1f}')
    ax.set_xlim(0, 2)
    ax.set_ylim(0, 1.6)
    ax.set_title('cf. Fig. 8: amplitude under the load, μ = 0.05')
    ax.legend(fontsize=8, loc='upper left')
    ax = axes[0, 1]
    regions = solution_region(speeds[None, :], freqs[:, None], 0.0)
    ax.contourf(speeds, freqs, regions, levels=[0.5, 1.5, 2.5, 3.5], cmap='Pastel1', alpha=0.7)
    for inv_r in (0.0, 0.3, 0.6, 0.9):
        _resonance(ax, inv_r**2, f'1/R_B = {inv_r}')
    for label, (vx, wy) in {'1': (0.4, 0.3), '2': (0.4, 1.4), '3': (1.7, 0.3)}.items():
        ax.text(vx, wy, f'region {label}', ha='center')
    ax.set_title('cf. Fig. 9: regions vs curvature, N_B = 0')
    ax = axes[1, 0]
    for n_b in (0.5, 0.0, -0.3, -0.6):
        _resonance(ax, -n_b, f'N_B = {n_b}')
    ax.set_title('cf. Fig. 10: regions vs residual force, 1/R_B = 0')
    for ax in (axes[0, 1], axes[1, 0]):
        ax.set_xlim(0, 2)
        ax.set_ylim(0, 1.6)
        ax.legend(fontsize=8, loc='upper right')
    for ax in (axes[0, 0], axes[0, 1], axes[1, 0]):
        ax.set_xlabel('V')
        ax.set_ylabel('Ω')
    ax = axes[1, 1]
    x = np.linspace(-15, 15, 1201)
    for speed, freq, label in (
        (0.5, 0.5, 'region 1: V = 0.5, Ω = 0.5'),
        (0.5, 1.3, 'region 2: V = 0.5, Ω = 1.3'),
    ):
        ax.plot(
            x, steady_state_response(MovingLoad(speed=speed, frequency=freq), x).real, label=label
        )
    ax.set_xlabel('X (ahead of the load)')
    ax.set_ylabel('Re W_r(X), τ = 0')
    ax.set_title('cf. Fig. 11: travelling-wave solutions')
    ax.legend(fontsize=8)
    _save(fig, path)


def plot_corrugation(
    args: argparse.Namespace, corr: SinusoidalCorrugation, contact: ElasticContact
) -> None:
    """Seed 001 section 4 (Fig. 15): the wheel centre over the corrugation, its accelerations."""
    plt = _pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    r = args.wheel_radius
    lam = corr.wavelength_m
    x = np.linspace(0.0, 2 * lam, 1601)
    ax = axes[0, 0]
    # Schematic at equal scale: a corrugation of wavelength 1 and amplitude 0.1 with the same
    # ratio r/ρ, so that the wheel circles, contact points and the centre path are visible.
    ratio = r / corr.min_radius_of_curvature_m
    sketch = SinusoidalCorrugation(wavelength_m=1.0, amplitude_m=0.1)
    r_sketch = ratio * sketch.min_radius_of_curvature_m
    xs = np.linspace(0.0, 2.0, 801)
    ax.plot(xs, sketch.height_m(xs), 'k', label='rail z(x)')
    sketch_path = wheel_centre_path(sketch, r_sketch, xs)
    ax.plot(xs, sketch_path.centre_z_m, 'b', label='wheel centre path')
    theta = np.linspace(0.0, 2.0 * math.pi, 200)
    for xc in (0.25, 0.5, 1.0, 1.4):
        p = wheel_centre_path(sketch, r_sketch, np.array([xc]))
        zc, xk = p.centre_z_m[0], p.contact_x_m[0]
        ax.plot(xc + r_sketch * np.cos(theta), zc + r_sketch * np.sin(theta), 'g', lw=0.8)
        ax.plot([xc, xk], [zc, sketch.height_m(xk)], 'r-', lw=0.8)
        ax.plot([xk], [sketch.height_m(xk)], 'ro', ms=3)
    ax.set_aspect('equal')
    ax.set_title(f'cf. Fig. 15 left (schematic): contact point and centre, r/ρ = {ratio:.2f}')
    ax.set_xlabel('x/λ')
    ax.set_ylabel('z/λ')
    ax.legend(fontsize=8, loc='lower right')
    k2 = corr.wavenumber_1_m**2
    for ratio in (0.5, 0.9, 0.99, 1.3):
        variant = SinusoidalCorrugation(wavelength_m=lam, amplitude_m=ratio / (r * k2))
        p = wheel_centre_path(variant, r, x)
        axes[0, 1].plot(1e3 * x, (p.centre_z_m - r) / variant.amplitude_m, label=f'r/ρ = {ratio}')
        if not p.bridging:
            axes[1, 0].plot(
                1e3 * x,
                rigid_wheel_acceleration_m_s2(p, args.speed),
                label=f'rigid, r/ρ = {ratio}',
            )
    axes[0, 1].set_title('cf. Fig. 15 right: wheel-centre trajectories (deeper corrugation)')
    axes[0, 1].set_xlabel('x_c [mm]')
    axes[0, 1].set_ylabel('(z_c − r)/a')
    axes[0, 1].legend(fontsize=8)
    axes[1, 0].set_title(f'rigid-wheel vertical acceleration, v = {args.speed:g} m/s')
    axes[1, 0].set_xlabel('x_c [mm]')
    axes[1, 0].set_ylabel('a_z [m/s²]')
    axes[1, 0].set_yscale('symlog', linthresh=100.0)
    axes[1, 0].legend(fontsize=8)
    ax = axes[1, 1]
    for ratio in (0.5, 0.99):
        variant = SinusoidalCorrugation(wavelength_m=lam, amplitude_m=ratio / (r * k2))
        response = elastic_wheel_response(variant, r, args.speed, contact)
        ax.plot(
            1e3 * response.time_s * args.speed,
            response.acceleration_m_s2,
            label=f'elastic, r/ρ = {ratio}',
        )
    ax.set_title(
        f'elastic contact k_c = {contact.contact_stiffness_n_per_m:.3g} N/m: bounded peaks'
    )
    ax.set_xlabel('x_c [mm]')
    ax.set_ylabel('a_z [m/s²]')
    ax.legend(fontsize=8)
    _save(fig, args.plot)
