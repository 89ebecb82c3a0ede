"""`vmv stability` and `vmv half-car`: the seed-002 half car (or the full car) from a case file.

A case file (config/cases/) is a ROS 2 params file whose ``/**: ros__parameters:`` hold
``scenario`` (a name) and a ``half_car`` section, or a ``full_car`` section with the same keys whose
``vehicle`` holds fields of :class:`sim_core.full_car.FullCarParams` (DYTSI's full car: car body,
two bogies, four wheelsets; config/cases/dytsi_full_car.yaml)::

    half_car:
      speed_m_s: 30.0            # run speed
      distance_m: 3000.0         # run length (100 s at 30 m/s)
      spacing_m: 0.25            # output spacing
      contact:                   # tabulated wheel–rail contact
        table: rsgeo             # rsgeo (a DTU RSGEO file) or s1002_60e1 (built from profiles)
        path: ../../data/dtu-rsgeo/RSGEO_1o40.dat   # rsgeo only; relative to the file
      vehicle: {}                # any field of sim_core.half_car.HalfCarParams
      track: {...}               # any field of sim_core.track.SinusoidalTrack (the base case)
      variants:                  # named track overrides of the base case, e.g. centreline, gauge
        gauge: {gauge_amplitude_m: 0.01, alignment_amplitude_m: 0.0}
      stability:                 # optional: eigenvalue scan and ramp of `vmv stability`
        scan_speeds_m_s: [10.0, 200.0, 20]    # first, last, count
        ramp_m_s2: -0.5

Unknown keys, wrong types and non-physical values are refused with the dotted key in the message
(``half_car.vehicle.wheelset_mass_kg must be > 0, got -1.0``); a gauge amplitude whose half
exceeds the flange clearance of the contact table is refused too.
"""

import argparse
import dataclasses
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from sim_core import full_car, full_car_fast, half_car, half_car_fast
from sim_core.contact_geometry import build_contact_geometry
from sim_core.contact_table import load_rsgeo_table
from sim_core.errors import ContactError, ParameterError, ProfileError, SimulationError
from sim_core.full_car import FullCarModel, FullCarParams
from sim_core.half_car import (
    HalfCarContact,
    HalfCarModel,
    HalfCarParams,
    HalfCarRun,
    contact_from_geometry,
    contact_from_rsgeo,
)
from sim_core.profiles import rail_60e1, wheel_s1002
from sim_core.response import classify_response
from sim_core.stability import analyse_stability
from sim_core.track import SinusoidalTrack
from vmv.errors import ScenarioError
from vmv.params_yaml import load_params_yaml
from vmv.shipped import case_argument

__all__ = ['HalfCarCase', 'add_parsers', 'load_half_car_case']

_SECTION_KEYS = {
    'speed_m_s', 'distance_m', 'spacing_m', 'contact', 'vehicle', 'track', 'variants',
    'stability',
}  # fmt: skip
_TABLES = ('rsgeo', 's1002_60e1')


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class HalfCarCase:
    """A validated case: the vehicle (``half_car`` or ``full_car``), its model, run settings and
    the named track variants."""

    name: str
    vehicle: str
    model: HalfCarModel | FullCarModel
    speed_m_s: float
    distance_m: float
    spacing_m: float
    tracks: dict[str, SinusoidalTrack]
    scan_speeds_m_s: tuple[float, float, int]
    ramp_m_s2: float


def _number(key: str, value: Any, *, positive: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f'{key} must be a number, got {value!r}')
    if not math.isfinite(value) or (positive and value <= 0.0):
        raise ScenarioError(f'{key} must be finite{" and > 0" if positive else ""}, got {value!r}')
    return float(value)


def _mapping(key: str, value: Any) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ScenarioError(f'{key} must be a mapping, got {type(value).__name__}')
    return value


def _fields(key: str, cls: Any, values: dict[str, Any]) -> Any:
    names = {f.name for f in dataclasses.fields(cls)}
    for name in values:
        if name not in names:
            raise ScenarioError(f'unknown key {key}.{name} (known: {", ".join(sorted(names))})')
    try:
        return cls(**values)
    except (ParameterError, ContactError, TypeError) as error:
        raise ScenarioError(f'{key}.{error}') from error


def _contact(
    key: str, section: dict[str, Any], base: Path, params: HalfCarParams
) -> HalfCarContact:
    for name in section:
        if name not in ('table', 'path'):
            raise ScenarioError(f'unknown key {key}.{name} (known: path, table)')
    table = section.get('table', 'rsgeo')
    if table not in _TABLES:
        raise ScenarioError(f'{key}.table must be one of {list(_TABLES)}, got {table!r}')
    try:
        if table == 's1002_60e1':
            return contact_from_geometry(
                build_contact_geometry(wheel_s1002(), rail_60e1()), params
            )
        if 'path' not in section or not isinstance(section['path'], str):
            raise ScenarioError(f'{key}.path must name the RSGEO file (relative to the case file)')
        return contact_from_rsgeo(load_rsgeo_table((base / section['path']).resolve()))
    except (ProfileError, ContactError, ParameterError) as error:
        raise ScenarioError(f'{key}: {error}') from error


def load_half_car_case(path: Path) -> HalfCarCase:
    """Read and validate a half-car or full-car case file (module docstring); ScenarioError on
    bad input."""
    path = Path(path)
    try:
        tree = load_params_yaml(path.read_text(encoding='utf-8'))
    except OSError as error:
        raise ScenarioError(f'cannot read case {path}: {error.strerror}') from error
    except yaml.YAMLError as error:
        raise ScenarioError(f'{path} is not valid YAML: {error}') from error
    if not isinstance(tree, dict) or not isinstance(tree.get('/**'), dict):
        raise ScenarioError(f'{path}: expected a ROS 2 params file (/**: ros__parameters: ...)')
    parameters = _mapping('/**.ros__parameters', tree['/**'].get('ros__parameters'))
    name = parameters.get('scenario', path.stem)
    vehicles = [key for key in ('half_car', 'full_car') if key in parameters]
    if len(vehicles) != 1:
        raise ScenarioError(f'{path}: needs one half_car or full_car section, got {vehicles}')
    vehicle = vehicles[0]
    section = _mapping(vehicle, parameters[vehicle])
    for key in section:
        if key not in _SECTION_KEYS:
            raise ScenarioError(
                f'unknown key {vehicle}.{key} (known: {", ".join(sorted(_SECTION_KEYS))})'
            )
    params_class = FullCarParams if vehicle == 'full_car' else HalfCarParams
    params = _fields(
        f'{vehicle}.vehicle', params_class, _mapping(f'{vehicle}.vehicle', section.get('vehicle'))
    )
    contact = _contact(
        f'{vehicle}.contact',
        _mapping(f'{vehicle}.contact', section.get('contact')),
        path.parent,
        params.half_car_params if vehicle == 'full_car' else params,
    )
    base_track = _mapping(f'{vehicle}.track', section.get('track'))
    tracks = {'base': _fields(f'{vehicle}.track', SinusoidalTrack, base_track)}
    for variant, overrides in _mapping(f'{vehicle}.variants', section.get('variants')).items():
        key = f'{vehicle}.variants.{variant}'
        tracks[str(variant)] = _fields(
            key, SinusoidalTrack, {**base_track, **_mapping(key, overrides)}
        )
    clearance = min(contact.climb_left_m, -contact.climb_right_m)
    for variant, track in tracks.items():
        if 0.5 * track.gauge_amplitude_m >= clearance:
            raise ScenarioError(
                f'{vehicle}.{"track" if variant == "base" else "variants." + variant}.'
                f'gauge_amplitude_m = {track.gauge_amplitude_m!r}: half of it must stay below the '
                f'flange clearance {clearance:.4g} m of the contact table'
            )
    stability = _mapping(f'{vehicle}.stability', section.get('stability'))
    for key in stability:
        if key not in ('scan_speeds_m_s', 'ramp_m_s2'):
            raise ScenarioError(
                f'unknown key {vehicle}.stability.{key} (known: ramp_m_s2, scan_speeds_m_s)'
            )
    scan = stability.get('scan_speeds_m_s', [10.0, 250.0, 25])
    if not (isinstance(scan, list) and len(scan) == 3):
        raise ScenarioError(
            f'{vehicle}.stability.scan_speeds_m_s must be [first, last, count], got {scan!r}'
        )
    first = _number(f'{vehicle}.stability.scan_speeds_m_s[0]', scan[0])
    last = _number(f'{vehicle}.stability.scan_speeds_m_s[1]', scan[1])
    count = scan[2]
    if not isinstance(count, int) or isinstance(count, bool) or count < 2 or last <= first:
        raise ScenarioError(
            f'{vehicle}.stability.scan_speeds_m_s needs last > first and count >= 2, got {scan!r}'
        )
    ramp = _number(
        f'{vehicle}.stability.ramp_m_s2', stability.get('ramp_m_s2', -0.5), positive=False
    )
    if ramp >= 0.0:
        raise ScenarioError(f'{vehicle}.stability.ramp_m_s2 must be < 0, got {ramp!r}')
    return HalfCarCase(
        name=str(name),
        vehicle=vehicle,
        model=(FullCarModel if vehicle == 'full_car' else HalfCarModel).build(params, contact),
        speed_m_s=_number(f'{vehicle}.speed_m_s', section.get('speed_m_s', 30.0)),
        distance_m=_number(f'{vehicle}.distance_m', section.get('distance_m', 3000.0)),
        spacing_m=_number(f'{vehicle}.spacing_m', section.get('spacing_m', 0.25)),
        tracks=tracks,
        scan_speeds_m_s=(first, last, count),
        ramp_m_s2=ramp,
    )


def _fail(command: str, error: Exception) -> int:
    print(f'vmv {command}: error: {error}', file=sys.stderr)
    return 2


def _finite(value: float | None) -> float | None:
    return None if value is None or not math.isfinite(value) else float(value)


def _stability(args: argparse.Namespace) -> int:
    try:
        case = load_half_car_case(Path(args.scenario))
        first, last, count = case.scan_speeds_m_s
        result = analyse_stability(
            case.model, speeds_m_s=np.linspace(first, last, count), ramp_m_s2=case.ramp_m_s2
        )
    except (ScenarioError, ParameterError, SimulationError) as error:
        return _fail('stability', error)
    branch = result.branch
    v_lin, v_nl = result.linear_critical_speed_m_s, result.nonlinear_critical_speed_m_s
    report = {
        'scenario': case.name,
        'linear_critical_speed_m_s': _finite(v_lin),
        'hopf_frequency_hz': _finite(result.hopf_frequency_hz),
        'nonlinear_critical_speed_m_s': _finite(v_nl),
        'speed_m_s': case.speed_m_s,
        'speed_regime': _regime(case.speed_m_s, v_lin, v_nl),
        'eigenvalue_scan': {
            'speed_m_s': result.scan_speed_m_s.tolist(),
            'growth_rate_per_s': result.growth_rate_per_s.tolist(),
            'frequency_hz': result.frequency_hz.tolist(),
        },
        'hunting_branch': {
            'start_speed_m_s': branch.start_speed_m_s,
            'stop_reason': branch.stop_reason,
            'speed_m_s': branch.speed_m_s.tolist(),
            'amplitude_m': branch.amplitude_m.tolist(),
        },
    }
    if args.json:
        print(json.dumps(report))
        return 0
    print(f'{case.name}: {case.vehicle.replace("_", " ")} on {case.model.contact.name}')
    print(
        f'  linear critical speed (Hopf): {_text(v_lin)} m/s at {_text(result.hopf_frequency_hz)} Hz'
    )
    print(f'  nonlinear critical speed (fold of the hunting branch): {_text(v_nl)} m/s')
    print(f'  {case.speed_m_s:g} m/s: {report["speed_regime"]}')
    return 0


def _text(value: float | None) -> str:
    return 'none found' if value is None else f'{value:.2f}'


def _regime(speed: float, v_lin: float | None, v_nl: float | None) -> str:
    if v_lin is not None and speed >= v_lin:
        return 'above the linear critical speed: the equilibrium is unstable'
    if v_nl is not None and speed >= v_nl:
        return 'between the nonlinear and the linear critical speed: two attractors coexist'
    return 'below the nonlinear critical speed: the equilibrium is the only attractor'


def _half_car(args: argparse.Namespace) -> int:
    try:
        case = load_half_car_case(Path(args.scenario))
        if args.variant not in case.tracks:
            raise ScenarioError(
                f'--variant must be one of {sorted(case.tracks)}, got {args.variant!r}'
            )
        track = case.tracks[args.variant]
        distance = args.distance_m if args.distance_m is not None else case.distance_m
        start = time.perf_counter()
        run = _run(case, track, distance)
        wall = time.perf_counter() - start
    except (ScenarioError, ParameterError, SimulationError) as error:
        return _fail('half-car', error)
    tail = run.states[run.states.shape[0] // 2 :]
    transient_m = (
        0.5 * float(run.s_m[-1]) if args.transient_s is None else args.transient_s * case.speed_m_s
    )
    report = {
        'scenario': case.name,
        'variant': args.variant,
        'speed_m_s': case.speed_m_s,
        'distance_m': float(run.s_m[-1]) if run.s_m.size else 0.0,
        'stop_reason': run.stop_reason,
        'message': run.message,
        'stop_s_m': run.stop_s_m,
        'stop_t_s': run.stop_t_s,
        'wall_s': wall,
        'leading_lateral_amplitude_m': float(0.5 * np.ptp(tail[:, 0])) if tail.size else None,
        'leading_lateral_mean_m': float(np.mean(tail[:, 0])) if tail.size else None,
        'leading_yaw_amplitude_rad': float(0.5 * np.ptp(tail[:, 3])) if tail.size else None,
        'response': _response(run, track, case.spacing_m, transient_m),
    }
    if args.json:
        print(json.dumps(report))
    else:
        print(f'{case.name}/{args.variant}: {run.message}; {wall:.2f} s wall')
        print(
            f'  second half: lateral amplitude {report["leading_lateral_amplitude_m"]:.3e} m, '
            f'mean {report["leading_lateral_mean_m"]:.3e} m'
        )
        response = report['response']
        if response is not None:
            print(
                f'  response after {transient_m:g} m: {response["period_ratio"] or response["kind"]}'
                f', gain {response["gain"]:.3f}, phase {math.degrees(response["phase_rad"]):.1f}'
                f' deg, offset {response["offset_m"]:.3e} m'
            )
    return 0 if run.completed else 1


def _run(case: HalfCarCase, track: SinusoidalTrack, distance_m: float) -> HalfCarRun:
    """The case's compiled run from its static equilibrium (either vehicle)."""
    v, spacing = case.speed_m_s, case.spacing_m
    if isinstance(case.model, FullCarModel):
        x0 = full_car.static_equilibrium(case.model, v)
        return full_car_fast.simulate_fast(
            case.model, track, speed_m_s=v, distance_m=distance_m, x0=x0, spacing_m=spacing
        )
    x0 = half_car.static_equilibrium(case.model, v)
    return half_car_fast.simulate_fast(
        case.model, track, speed_m_s=v, distance_m=distance_m, x0=x0, spacing_m=spacing
    )


def _response(
    run: Any, track: SinusoidalTrack, spacing_m: float, transient_m: float
) -> dict[str, Any] | None:
    """Seed 002's classification of the leading wheelset's motion after the transient, relative
    to the centreline (alignment forcing) or the left rail (gauge forcing); None if unforced."""
    if track.alignment_amplitude_m > 0:
        wavelength = track.alignment_wavelength_m
    elif track.gauge_amplitude_m > 0:
        wavelength = track.gauge_wavelength_m
    else:
        return None
    rails = track.sample(run.s_m)
    forcing = rails.alignment_m if track.alignment_amplitude_m > 0 else rails.left_m
    cycles = math.floor((float(run.s_m[-1]) - transient_m) / wavelength)
    if cycles < 2:
        return None
    result = classify_response(
        run.states[:, 0], forcing, spacing_m=spacing_m, forcing_wavelength_m=wavelength,
        rng=np.random.default_rng(0), reference=rails.alignment_m, transient_m=transient_m,
        max_periods=min(12, cycles // 2),
    )  # fmt: skip
    return {
        'kind': result.kind,
        'period_ratio': result.period_ratio,
        'gain': result.gain,
        'phase_rad': result.phase_rad,
        'amplitude_m': result.amplitude_m,
        'offset_m': result.offset_m,
        'chaos_k': None if math.isnan(result.chaos_k) else result.chaos_k,
        'cycles': result.cycles,
    }


def add_parsers(subparsers: 'argparse._SubParsersAction[argparse.ArgumentParser]') -> None:
    """Register ``stability`` and ``half-car``."""
    p = subparsers.add_parser(
        'stability',
        help='linear (Hopf) and nonlinear (fold) critical speed of the half car or full car',
    )
    p.add_argument(
        'scenario', type=case_argument, help='half-car or full-car case file, or shipped case name'
    )
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.set_defaults(func=_stability)
    p = subparsers.add_parser(
        'half-car', help='run a half-car (or full-car) case with the compiled integrator'
    )
    p.add_argument(
        'scenario', type=case_argument, help='half-car or full-car case file, or shipped case name'
    )
    p.add_argument('--variant', default='base', help='track variant of the case (default: base)')
    p.add_argument('--distance-m', type=float, default=None, help='override the run length')
    p.add_argument(
        '--transient-s',
        type=float,
        default=None,
        help='simulated time before the response is classified (default: half the run)',
    )
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.set_defaults(func=_half_car)
