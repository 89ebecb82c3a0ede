"""`vmv rim …`: wheel-rim rotor dynamics of seed 001 (statics, waves, moving load, corrugation)."""

import argparse
import json
import math
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim_core.corrugation import (
    DEFAULT_WHEEL_RADIUS_M,
    ElasticContact,
    SinusoidalCorrugation,
    elastic_wheel_response,
    rigid_wheel_acceleration_m_s2,
    trough_acceleration_m_s2,
    wheel_centre_path,
)
from sim_core.rim import SEED_CONTACT_FORCE_N, SEED_FOUNDATION_N_PER_M2, RimParameters
from sim_core.rim_errors import RimError
from sim_core.rim_moving_load import (
    MovingLoad,
    critical_speed,
    load_point_amplitude,
    propagating_wavenumbers,
    resonance_curve,
    solution_region,
    steady_state_response,
)
from sim_core.rim_statics import rim_deflection_m
from sim_core.rim_waves import dispersion, free_group_velocity, free_phase_velocity

__all__ = ['add_parsers']


def _listed(values: NDArray[np.float64]) -> list[float | None]:
    """JSON-safe list: NaN (no real wave) becomes null."""
    return [None if not math.isfinite(v) else float(v) for v in values]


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


def _rim(args: argparse.Namespace, **changes: float) -> RimParameters:
    values: dict[str, float] = {
        'radius_m': args.radius,
        'normal_force_n': args.normal_force,
    }
    values.update(changes)
    return RimParameters(**values)


def _fail(error: RimError) -> int:
    print(f'vmv rim: error: {error}', file=sys.stderr)
    return 2


# --- deflection (Figs. 2–4) -----------------------------------------------------------------


def _deflection(args: argparse.Namespace) -> int:
    try:
        phi = np.linspace(-math.pi, math.pi, args.points)
        cases = []
        for c in args.foundation:
            params = _rim(args, foundation_n_per_m2=c)
            cases.append(
                {
                    'foundation_n_per_m2': c,
                    'curved_m': rim_deflection_m(params, args.force, phi),
                    'straight_m': rim_deflection_m(params, args.force, phi, curved=False),
                }
            )
    except RimError as error:
        return _fail(error)
    if args.json:
        out = {
            'angle_rad': _listed(phi),
            'cases': [
                {k: (_listed(v) if isinstance(v, np.ndarray) else v) for k, v in case.items()}
                for case in cases
            ],
        }
        print(json.dumps(out))
    else:
        centre = int(np.argmin(np.abs(phi)))
        for case in cases:
            print(
                f'c = {case["foundation_n_per_m2"]:.3g} N/m²: w(0) curved '
                f'{1e3 * case["curved_m"][centre]:.4f} mm, straight '
                f'{1e3 * case["straight_m"][centre]:.4f} mm'
            )
    if args.plot:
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
        _save(fig, args.plot)
    return 0


# --- dispersion (Figs. 5–7) -----------------------------------------------------------------


def _dispersion(args: argparse.Namespace) -> int:
    k = np.linspace(args.k_min, args.k_max, args.points)
    try:
        params = _rim(args, foundation_n_per_m2=args.foundation)
        curve = dispersion(params, k)
    except RimError as error:
        return _fail(error)
    if args.json:
        print(
            json.dumps(
                {
                    'wavenumber_1_m': _listed(curve.wavenumber_1_m),
                    'phase_velocity_m_s': _listed(curve.phase_velocity_m_s),
                    'group_velocity_m_s': _listed(curve.group_velocity_m_s),
                    'critical_phase_velocity_m_s': curve.critical_phase_velocity_m_s,
                    'critical_wavenumber_1_m': curve.critical_wavenumber_1_m,
                }
            )
        )
    else:
        print(
            f'critical phase velocity {curve.critical_phase_velocity_m_s:.2f} m/s '
            f'at k = {curve.critical_wavenumber_1_m:.4f} 1/m ({params!r})'
        )
    if args.plot:
        try:
            _plot_dispersion(args, params, k)
        except RimError as error:
            return _fail(error)
    return 0


def _plot_dispersion(
    args: argparse.Namespace, params: RimParameters, k: NDArray[np.float64]
) -> None:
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


# --- moving load (Figs. 8–11) ---------------------------------------------------------------


def _moving_load(args: argparse.Namespace) -> int:
    try:
        load = MovingLoad(
            speed=args.speed,
            frequency=args.frequency,
            inverse_radius=args.inverse_radius,
            normal_force=args.normal_force_b,
            damping=args.damping,
        )
        kappa, cg = propagating_wavenumbers(load)
        region = int(solution_region(load.speed, load.frequency, load.softening))
        amplitude = float(
            load_point_amplitude(
                load.speed, load.frequency, softening=load.softening, damping=load.damping
            )
        )
        v_cr = critical_speed(load.softening)
    except RimError as error:
        return _fail(error)
    summary = {
        'speed': load.speed,
        'frequency': load.frequency,
        'softening': load.softening,
        'critical_speed': v_cr,
        'region': region,
        'propagating_wavenumbers': _listed(kappa),
        'group_velocity_relative': _listed(cg),
        'load_point_amplitude': amplitude if math.isfinite(amplitude) else None,
    }
    if args.json:
        print(json.dumps(summary))
    else:
        waves = ', '.join(
            f'κ = {k:+.4f} ({"ahead" if c > 0 else "behind"})'
            for k, c in zip(kappa, cg, strict=True)
        )
        print(
            f'V = {load.speed:g}, Ω = {load.frequency:g}, e = {load.softening:g}: '
            f'region {region}, '
            f'critical speed {v_cr:.4f}, |W(0)| = {amplitude:.4g}; waves: {waves or "none"}'
        )
    if args.plot:
        _plot_moving_load(args.plot)
    return 0


def _resonance(ax: Any, e: float, label: str, style: str = '-') -> None:
    kappa = np.geomspace(1e-3, 6.0, 2000)
    v, w = resonance_curve(kappa, e)
    ax.plot(v, w, style, label=label)


def _plot_moving_load(path: str) -> None:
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


# --- corrugation (Fig. 15) ------------------------------------------------------------------


def _corrugation(args: argparse.Namespace) -> int:
    try:
        corr = SinusoidalCorrugation(wavelength_m=args.wavelength, amplitude_m=args.amplitude)
        contact = ElasticContact(
            unsprung_mass_kg=args.mass,
            contact_stiffness_n_per_m=args.stiffness,
            static_load_n=args.static_load,
        )
        rho = corr.min_radius_of_curvature_m
        path = wheel_centre_path(corr, args.wheel_radius, np.linspace(0, corr.wavelength_m, 801))
        rigid = rigid_wheel_acceleration_m_s2(path, args.speed)
        elastic = elastic_wheel_response(corr, args.wheel_radius, args.speed, contact)
        trough = (
            trough_acceleration_m_s2(corr, args.wheel_radius, args.speed)
            if not path.bridging
            else None
        )
    except RimError as error:
        return _fail(error)
    summary = {
        'radius_of_curvature_m': rho,
        'radius_ratio': args.wheel_radius / rho,
        'bridging': path.bridging,
        'rigid_trough_acceleration_m_s2': trough,
        'rigid_peak_acceleration_m_s2': float(np.max(np.abs(rigid))),
        'elastic_peak_acceleration_m_s2': float(np.max(np.abs(elastic.acceleration_m_s2))),
        'min_contact_force_n': float(np.min(elastic.contact_force_n)),
        'loses_contact': elastic.loses_contact,
    }
    if args.json:
        print(json.dumps(summary))
    else:
        for key, value in summary.items():
            print(f'{key}: {value:.6g}' if isinstance(value, float) else f'{key}: {value}')
    if args.plot:
        try:
            _plot_corrugation(args, corr, contact)
        except RimError as error:
            return _fail(error)
    return 0


def _plot_corrugation(
    args: argparse.Namespace, corr: SinusoidalCorrugation, contact: ElasticContact
) -> None:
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


# --- registration ---------------------------------------------------------------------------


def _count(text: str) -> int:
    value = int(text)
    if value < 3:
        raise argparse.ArgumentTypeError(f'must be an integer >= 3, got {text!r}')
    return value


def _common_rim(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        '--radius-m',
        dest='radius',
        type=float,
        default=0.4325,
        help='rim radius R [m] (seed: 0.4325)',
    )
    parser.add_argument(
        '--normal-force-n',
        dest='normal_force',
        type=float,
        default=0.0,
        help='residual normal force N0 [N], tension > 0',
    )
    parser.add_argument('--json', action='store_true', help='print a JSON object instead of text')
    parser.add_argument('--plot', metavar='FILE.png', help='write the seed figures to this PNG')


def add_parsers(subparsers: 'argparse._SubParsersAction[argparse.ArgumentParser]') -> None:
    """Register ``rim`` with ``deflection``, ``dispersion``, ``moving-load``, ``corrugation``."""
    rim = subparsers.add_parser('rim', help='wheel-rim rotor dynamics (seed 001)')
    sub = rim.add_subparsers(dest='rim_command', required=True)

    p = sub.add_parser('deflection', help='rim deflection, curved vs straight beam (Figs. 2–4)')
    _common_rim(p)
    p.add_argument(
        '--foundation-n-per-m2',
        dest='foundation',
        type=float,
        nargs='+',
        default=list(SEED_FOUNDATION_N_PER_M2),
        help='Winkler stiffness c [N/m²] (seed: 2.26e8 2.26e7 2.26e6)',
    )
    p.add_argument(
        '--force-n',
        dest='force',
        type=float,
        default=SEED_CONTACT_FORCE_N,
        help='contact force F [N]',
    )
    p.add_argument('--points', type=_count, default=721, help='angles over [−π, π]')
    p.set_defaults(func=_deflection)

    p = sub.add_parser('dispersion', help='phase and group velocity, eq. 3.4 (Figs. 5–7)')
    _common_rim(p)
    p.add_argument(
        '--foundation-n-per-m2',
        dest='foundation',
        type=float,
        default=SEED_FOUNDATION_N_PER_M2[0],
        help='c [N/m²]',
    )
    p.add_argument(
        '--k-min-per-m', dest='k_min', type=float, default=0.5, help='smallest wavenumber [1/m]'
    )
    p.add_argument(
        '--k-max-per-m', dest='k_max', type=float, default=20.0, help='largest wavenumber [1/m]'
    )
    p.add_argument('--points', type=_count, default=200, help='number of wavenumbers')
    p.set_defaults(func=_dispersion)

    p = sub.add_parser('moving-load', help='moving oscillating load, eq. 3.6 (Figs. 8–11)')
    p.add_argument(
        '--speed-ratio', dest='speed', type=float, default=0.5, help='dimensionless speed V'
    )
    p.add_argument(
        '--frequency-ratio',
        dest='frequency',
        type=float,
        default=0.5,
        help='dimensionless frequency Ω',
    )
    p.add_argument('--inverse-radius', type=float, default=0.0, help='curvature 1/R_B')
    p.add_argument('--normal-force-b', type=float, default=0.0, help='residual force N_B')
    p.add_argument('--damping', type=float, default=0.0, help='damping μ')
    p.add_argument('--json', action='store_true', help='print a JSON object instead of text')
    p.add_argument('--plot', metavar='FILE.png', help='write Figs. 8–11 to this PNG')
    p.set_defaults(func=_moving_load)

    p = sub.add_parser('corrugation', help='wheel on sinusoidal corrugation (Fig. 15)')
    p.add_argument(
        '--wavelength-m',
        dest='wavelength',
        type=float,
        default=0.05,
        help='corrugation wavelength [m]',
    )
    p.add_argument(
        '--amplitude-m',
        dest='amplitude',
        type=float,
        default=50e-6,
        help='corrugation amplitude [m]',
    )
    p.add_argument(
        '--wheel-radius-m',
        dest='wheel_radius',
        type=float,
        default=DEFAULT_WHEEL_RADIUS_M,
        help='wheel radius [m]',
    )
    p.add_argument(
        '--speed-m-s', dest='speed', type=float, default=30.0, help='vehicle speed [m/s]'
    )
    p.add_argument(
        '--mass-kg', dest='mass', type=float, default=900.0, help='unsprung mass per wheel [kg]'
    )
    p.add_argument(
        '--stiffness-n-per-m',
        dest='stiffness',
        type=float,
        default=1.4e9,
        help='contact stiffness [N/m]',
    )
    p.add_argument(
        '--static-load-n',
        dest='static_load',
        type=float,
        default=SEED_CONTACT_FORCE_N,
        help='static wheel load [N]',
    )
    p.add_argument('--json', action='store_true', help='print a JSON object instead of text')
    p.add_argument('--plot', metavar='FILE.png', help='write Fig. 15 to this PNG')
    p.set_defaults(func=_corrugation)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``rim …`` stand-alone (the product wires :func:`add_parsers` into ``vmv``)."""
    parser = argparse.ArgumentParser(prog='vmv')
    add_parsers(parser.add_subparsers(dest='command', required=True))
    args = parser.parse_args(argv)
    return int(args.func(args))
