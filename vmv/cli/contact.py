"""`vmv contact` and `vmv conicity`: wheel–rail contact geometry and equivalent conicity."""

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim_core.contact.conicity import equivalent_conicity
from sim_core.contact.geometry import (
    ContactGeometry,
    TrackDimensions,
    WheelsetDimensions,
    build_contact_geometry,
)
from sim_core.contact.profile_files import load_profile
from sim_core.errors import ConicityError, ContactError, ProfileError

__all__ = ['add_parsers']

_ERRORS = (ProfileError, ContactError, ConicityError)

# Columns of `vmv contact --json` (the names the issue fixes) and of the printed table.
_TABLE_FIELDS = (
    'y_m',
    'delta_r_m',
    'r_left_m',
    'r_right_m',
    'contact_angle_left_rad',
    'contact_angle_right_rad',
    'roll_rad',
)


def _fail(command: str, error: Exception) -> int:
    print(f'vmv {command}: error: {error}', file=sys.stderr)
    return 2


def _finite_or_none(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def _cant_rad(text: str) -> float:
    """'40' → atan(1/40) (1:40), '20' → 1:20, 'none' or '0' → upright."""
    if text.strip().lower() in ('none', '0', 'upright'):
        return 0.0
    try:
        ratio = float(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(
            f'cant must be N (for 1:N) or none, got {text!r}'
        ) from exc
    if not 5.0 <= ratio <= 200.0:
        raise argparse.ArgumentTypeError(f'cant 1:N needs 5 <= N <= 200, got {text!r}')
    return math.atan(1.0 / ratio)


def _dimensions_from_mm(args: argparse.Namespace) -> tuple[TrackDimensions, WheelsetDimensions]:
    """Track and wheelset dimensions from the millimetre options of the command line."""
    track = TrackDimensions(gauge_m=args.gauge_mm * 1e-3)
    wheelset = WheelsetDimensions(
        flange_back_distance_m=args.flange_back_mm * 1e-3,
        nominal_radius_m=args.r0_mm * 1e-3,
        radius_difference_m=args.radius_difference_mm * 1e-3,
    )
    return track, wheelset


def _geometry(args: argparse.Namespace) -> ContactGeometry:
    track, wheelset = _dimensions_from_mm(args)
    wheel = load_profile(args.wheel, kind='wheel')
    cant = args.cant
    if cant is None:
        cant = math.atan(1.0 / 40.0) if str(args.rail).lower() == '60e1' else 0.0
    rail = load_profile(args.rail, kind='rail', cant_rad=cant)
    wheel_right = load_profile(args.wheel_right, kind='wheel') if args.wheel_right else None
    return build_contact_geometry(
        wheel,
        rail,
        track=track,
        wheelset=wheelset,
        y_max_m=args.y_max_mm * 1e-3,
        step_m=args.step_mm * 1e-3,
        wheel_right=wheel_right,
    )


def _pyplot() -> Any:
    # Imported here: plotting is optional (the plot extra) and only needed for --plot.
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    return plt


def _contact(args: argparse.Namespace) -> int:
    try:
        geometry = _geometry(args)
    except _ERRORS as error:
        return _fail('contact', error)
    columns = {name: getattr(geometry, name) for name in _TABLE_FIELDS}
    low, high = geometry.valid_range_m
    summary = {
        'flange_contact_left_y_m': _finite_or_none(geometry.flange_contact_left_y_m),
        'flange_contact_right_y_m': _finite_or_none(geometry.flange_contact_right_y_m),
        'valid_y_m': [low, high],
        'jump_y_m': list(geometry.jump_y_m),
    }
    if args.json:
        print(json.dumps({**{k: v.tolist() for k, v in columns.items()}, **summary}))
    else:
        text = _table_text(columns, summary)
        if args.output:
            args.output.write_text(text + '\n')
            print(f'wrote {args.output}')
        else:
            print(text)
    if args.plot:
        _plot_contact(geometry, args.plot)
    return 0


def _table_text(columns: dict[str, NDArray[np.float64]], summary: dict[str, Any]) -> str:
    left, right = summary['flange_contact_left_y_m'], summary['flange_contact_right_y_m']
    lines = [
        f'# flange contact at y = {left} m (left), {right} m (right); valid '
        f'{summary["valid_y_m"][0]:.6g}..{summary["valid_y_m"][1]:.6g} m; contact point jumps '
        f'at {summary["jump_y_m"]} m',
        '# ' + ' '.join(f'{name:>24s}' for name in columns),
    ]
    rows = np.column_stack(list(columns.values()))
    lines += ['  ' + ' '.join(f'{v:24.12e}' for v in row) for row in rows]
    return '\n'.join(lines)


def _plot_contact(geometry: ContactGeometry, path: Path) -> None:
    plt = _pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(6.4, 6.0))
    y_mm = 1e3 * geometry.y_m
    top.plot(y_mm, 1e3 * geometry.delta_r_m)
    top.set_ylabel('Δr = r_left - r_right [mm]')
    bottom.plot(y_mm, np.degrees(geometry.contact_angle_left_rad), label='left')
    bottom.plot(y_mm, np.degrees(geometry.contact_angle_right_rad), '--', label='right')
    bottom.set_ylabel('contact angle [deg]')
    bottom.set_xlabel('wheelset lateral displacement y [mm] (left positive)')
    bottom.legend()
    for ax in (top, bottom):
        ax.grid(True, lw=0.4)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f'wrote {path}')


def _read_dr_table_mm(path: Path) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Two-column text file y, Δr in **millimetres** → (y [m], Δr [m])."""
    try:
        lines = path.read_text(encoding='utf-8', errors='replace').splitlines()
    except OSError as exc:
        raise ConicityError(f'cannot read Δr table {path}: {exc}') from exc
    points = []
    for number, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text[0] in '#!%':
            continue
        parts = text.replace(',', ' ').split()
        try:
            y, dr = float(parts[0]), float(parts[1])
        except (IndexError, ValueError) as exc:
            raise ConicityError(
                f'{path}:{number}: expected two numbers y Δr, got {text!r}'
            ) from exc
        if not (math.isfinite(y) and math.isfinite(dr)):
            raise ConicityError(f'{path}:{number}: value is not finite: {text!r}')
        points.append((y, dr))
    if len(points) < 3:
        raise ConicityError(f'{path}: expected at least 3 rows y Δr, got {len(points)}')
    table = np.array(points) * 1e-3
    return table[:, 0], table[:, 1]


def _conicity(args: argparse.Namespace) -> int:
    try:
        if args.dr_table:
            y, delta_r = _read_dr_table_mm(args.dr_table)
        else:
            geometry = _geometry(args)
            low, high = geometry.valid_range_m  # Δr past flange climb is not contact
            inside = (geometry.y_m >= low) & (geometry.y_m <= high)
            y, delta_r = geometry.y_m[inside], geometry.delta_r_m[inside]
        given = args.amplitudes_mm is not None
        amplitudes_mm = args.amplitudes_mm if given else [0.5 * k for k in range(2, 21)]
        amplitudes = np.asarray(amplitudes_mm, dtype=np.float64) * 1e-3
        tan_e = []
        for amplitude in amplitudes:
            try:
                value = float(equivalent_conicity(y, delta_r, amplitude, r0_m=args.r0_mm * 1e-3))
            except ConicityError:
                if given:
                    raise
                break  # the default amplitudes stop where the Δr range ends
            tan_e.append(value)
    except _ERRORS as error:
        return _fail('conicity', error)
    amplitudes = amplitudes[: len(tan_e)]
    if args.json:
        print(json.dumps({'amplitude_m': amplitudes.tolist(), 'tan_gamma_e': tan_e}))
    else:
        print('# amplitude [mm]   tan γe')
        for amplitude, value in zip(amplitudes, tan_e, strict=True):
            print(f'  {1e3 * amplitude:14.2f}   {value:.4f}')
    if args.plot:
        plt = _pyplot()
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        ax.plot(1e3 * amplitudes, tan_e, 'o-')
        ax.set_xlabel('amplitude ŷ [mm]')
        ax.set_ylabel('equivalent conicity tan γe (EN 15302)')
        ax.grid(True, lw=0.4)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        plt.close(fig)
        print(f'wrote {args.plot}')
    return 0


def _pair_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--wheel', default='s1002', help='s1002 or a .prw / two-column mm file')
    parser.add_argument('--rail', default='60e1', help='60e1 or a .prr / two-column mm file')
    parser.add_argument('--wheel-right', help='right wheel profile if different (mirrored)')
    parser.add_argument(
        '--cant', type=_cant_rad, metavar='N|none',
        help='rail inclination 1:N toward the track centre (default: 1:40 for 60e1, none for '
        'a rail file, which is taken as it is)',
    )  # fmt: skip
    parser.add_argument('--gauge-mm', type=float, default=1435.0, help='track gauge [mm]')
    parser.add_argument(
        '--flange-back-mm', type=float, default=1360.0, help='flange-back distance [mm]'
    )
    parser.add_argument('--r0-mm', type=float, default=460.0, help='nominal rolling radius [mm]')
    parser.add_argument(
        '--radius-difference-mm', type=float, default=0.0,
        help='tape-circle radius difference r0_left - r0_right [mm]',
    )  # fmt: skip
    parser.add_argument('--y-max-mm', type=float, default=12.0, help='table half range [mm]')
    parser.add_argument('--step-mm', type=float, default=0.05, help='table step [mm]')


def add_parsers(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Register ``vmv contact`` and ``vmv conicity`` on the ``vmv`` subcommand parser."""
    contact = subparsers.add_parser(
        'contact', help='rigid contact geometry table of a wheel/rail pair (Δr, angles, roll)'
    )
    _pair_options(contact)
    contact.add_argument('--json', action='store_true', help='print the table as JSON arrays')
    contact.add_argument(
        '--table-file',
        dest='output',
        type=Path,
        metavar='FILE',
        help='write the text table to FILE',
    )
    contact.add_argument('--plot', type=Path, metavar='FILE.png', help='plot Δr and angles')
    contact.set_defaults(func=_contact)

    conicity = subparsers.add_parser(
        'conicity', help='EN 15302 equivalent conicity against amplitude (pair or Δr table)'
    )
    _pair_options(conicity)
    conicity.add_argument(
        '--dr-table', type=Path, metavar='FILE',
        help='two-column text file y Δr in mm instead of a wheel/rail pair',
    )  # fmt: skip
    conicity.add_argument(
        '--amplitudes-mm', type=float, nargs='+',
        help='amplitudes ŷ [mm] (default 1 to 10 mm in 0.5 mm steps, as far as Δr reaches)',
    )  # fmt: skip
    conicity.add_argument('--json', action='store_true', help='print amplitude_m, tan_gamma_e')
    conicity.add_argument('--plot', type=Path, metavar='FILE.png', help='plot tan γe against ŷ')
    conicity.set_defaults(func=_conicity)
