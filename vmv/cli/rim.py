"""`vmv rim …`: wheel-rim rotor dynamics of seed 001 (statics, waves, moving load, corrugation)."""

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from sim_core.rim.corrugation import (
    DEFAULT_WHEEL_RADIUS_M,
    ElasticContact,
    SinusoidalCorrugation,
    elastic_wheel_response,
    rigid_wheel_acceleration_m_s2,
    trough_acceleration_m_s2,
    wheel_centre_path,
)
from sim_core.rim.errors import RimError
from sim_core.rim.moving_load import (
    MovingLoad,
    critical_speed,
    load_point_amplitude,
    propagating_wavenumbers,
    solution_region,
)
from sim_core.rim.params import SEED_CONTACT_FORCE_N, SEED_FOUNDATION_N_PER_M2, RimParameters
from sim_core.rim.statics import rim_deflection_m
from sim_core.rim.waves import dispersion
from vmv.cli import rim_plots

__all__ = ['add_parsers']


def _listed(values: NDArray[np.float64]) -> list[float | None]:
    """JSON-safe list: NaN (no real wave) becomes null."""
    return [None if not math.isfinite(v) else float(v) for v in values]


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


def _plotted(plot: Callable[[], None]) -> int:
    """Draw a figure whose own parameters may be refused (then the command's error)."""
    try:
        plot()
    except RimError as error:
        return _fail(error)
    return 0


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
        rim_plots.plot_deflection(args.plot, phi, cases)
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
    return _plotted(lambda: rim_plots.plot_dispersion(args, params, k)) if args.plot else 0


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
        rim_plots.plot_moving_load(args.plot)
    return 0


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
    return _plotted(lambda: rim_plots.plot_corrugation(args, corr, contact)) if args.plot else 0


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
