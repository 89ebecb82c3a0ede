"""`vmv stability` and `vmv half-car`: the seed-002 half car (or the full car) from a scenario.

Both read a scenario file (vmv/scenario.py, the format of every command) whose ``vehicle_model`` is
``half_car`` or ``full_car``, on the contact of ``half_car_contact_table`` (a DTU RSGEO file, or
S1002 on 60E1 at 1:40 when empty). `vmv stability` scans the eigenvalues over the ``stability``
section's speeds for the Hopf point and ramps down the hunting branch for the fold; `vmv half-car`
runs the compiled vehicle over the ``track`` for ``run.distance_m`` and classifies the leading
wheelset's response as seed 002 does. ``--set KEY=VALUE`` changes any key for one call, e.g. the
gauge case of a centreline file::

    vmv half-car true_christiansen_30 --set track.alignment_amplitude_m=0 \
        --set track.gauge_wavelength_m=10 --set track.gauge_amplitude_m=0.005

Bad keys and values are refused as ``vmv scenario --check`` refuses them, with the dotted key in
the message, before anything runs.
"""

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sim_core.errors import ParameterError, SimulationError
from sim_core.stability import analyse_stability
from vmv.errors import ScenarioError
from vmv.forced_response import forced_response
from vmv.scenario import Scenario, load_scenario, scenario_from_flat
from vmv.shipped import case_argument, key_value

__all__ = ['add_parsers', 'load_vehicle_case']


def load_vehicle_case(
    path: Path, overrides: Sequence[tuple[str, Any]] = ()
) -> tuple[Scenario, Any]:
    """The scenario of ``path`` with ``overrides`` and its half car or full car (ScenarioError
    for any other vehicle)."""
    from sim_core.vehicles.full_car import FullCarVehicle  # numba only when it is needed
    from sim_core.vehicles.half_car import HalfCarVehicle

    scenario = load_scenario(path)
    if overrides:
        try:
            scenario = scenario_from_flat({**scenario.flat(), **dict(overrides)})
        except ScenarioError as error:
            raise ScenarioError(f'{path} with --set: {error}') from error
    vehicle = scenario.build_vehicle()
    if not isinstance(vehicle, (HalfCarVehicle, FullCarVehicle)):
        raise ScenarioError(
            f'{path}: vehicle_model must be half_car or full_car here, got '
            f'{scenario.vehicle_model!r}'
        )
    return scenario, vehicle


def _fail(command: str, error: Exception) -> int:
    print(f'vmv {command}: error: {error}', file=sys.stderr)
    return 2


def _finite(value: float | None) -> float | None:
    return None if value is None or not math.isfinite(value) else float(value)


def _stability(args: argparse.Namespace) -> int:
    try:
        scenario, vehicle = load_vehicle_case(Path(args.scenario), args.set)
        scan = scenario.stability
        result = analyse_stability(
            vehicle.model,
            speeds_m_s=np.linspace(scan.scan_first_m_s, scan.scan_last_m_s, scan.scan_count),
            ramp_m_s2=scan.ramp_m_s2,
        )
    except (ScenarioError, ParameterError, SimulationError) as error:
        return _fail('stability', error)
    branch = result.branch
    v_lin, v_nl = result.linear_critical_speed_m_s, result.nonlinear_critical_speed_m_s
    speed = scenario.run.speed_m_s
    report = {
        'scenario': scenario.name,
        'vehicle_model': scenario.vehicle_model,
        'linear_critical_speed_m_s': _finite(v_lin),
        'hopf_frequency_hz': _finite(result.hopf_frequency_hz),
        'nonlinear_critical_speed_m_s': _finite(v_nl),
        'speed_m_s': speed,
        'speed_regime': _regime(speed, v_lin, v_nl),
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
    print(
        f'{scenario.name}: {scenario.vehicle_model.replace("_", " ")} on {vehicle.model.contact.name}'
    )
    print(
        f'  linear critical speed (Hopf): {_text(v_lin)} m/s at {_text(result.hopf_frequency_hz)} Hz'
    )
    print(f'  nonlinear critical speed (fold of the hunting branch): {_text(v_nl)} m/s')
    print(f'  {speed:g} m/s: {report["speed_regime"]}')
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
        overrides = list(args.set)
        if args.distance_m is not None:
            overrides.append(('run.distance_m', args.distance_m))
        scenario, vehicle = load_vehicle_case(Path(args.scenario), overrides)
        track = scenario.track
        start = time.perf_counter()
        run = vehicle.compiled_run(scenario.run, track)
        wall = time.perf_counter() - start
    except (ScenarioError, ParameterError, SimulationError) as error:
        return _fail('half-car', error)
    tail = run.states[run.states.shape[0] // 2 :]
    speed, spacing = scenario.run.speed_m_s, scenario.run.spacing_m
    transient_m = (
        0.5 * float(run.s_m[-1]) if args.transient_s is None else args.transient_s * speed
    )
    first = min(round(transient_m / spacing), max(run.s_m.size - 1, 0))
    rails = track.sample(run.s_m[first:])
    response = forced_response(
        track.forcing(), run.states[first:, 0], rails.alignment_m, rails.left_m, spacing
    )
    report = {
        'scenario': scenario.name,
        'vehicle_model': scenario.vehicle_model,
        'speed_m_s': speed,
        'distance_m': float(run.s_m[-1]) if run.s_m.size else 0.0,
        'stop_reason': run.stop_reason,
        'message': run.message,
        'stop_s_m': run.stop_s_m,
        'stop_t_s': run.stop_t_s,
        'wall_s': wall,
        'leading_lateral_amplitude_m': float(0.5 * np.ptp(tail[:, 0])) if tail.size else None,
        'leading_lateral_mean_m': float(np.mean(tail[:, 0])) if tail.size else None,
        'leading_yaw_amplitude_rad': float(0.5 * np.ptp(tail[:, 3])) if tail.size else None,
        'response': response,
    }
    if args.json:
        print(json.dumps(report))
    else:
        print(f'{scenario.name}: {run.message}; {wall:.2f} s wall')
        print(
            f'  second half: lateral amplitude {report["leading_lateral_amplitude_m"]:.3e} m, '
            f'mean {report["leading_lateral_mean_m"]:.3e} m'
        )
        if response['kind'] is not None:
            print(
                f'  response after {transient_m:g} m: {response["period_ratio"] or response["kind"]}'
                f', gain {response["gain"]:.3f}, phase {math.degrees(response["phase_rad"]):.1f}'
                f' deg, offset {response["offset_m"]:.3e} m'
            )
    return 0 if run.completed else 1


def add_parsers(subparsers: 'argparse._SubParsersAction[argparse.ArgumentParser]') -> None:
    """Register ``stability`` and ``half-car``."""
    p = subparsers.add_parser(
        'stability',
        help='linear (Hopf) and nonlinear (fold) critical speed of the half car or full car',
    )
    _case_arguments(p)
    p.set_defaults(func=_stability)
    p = subparsers.add_parser(
        'half-car', help='run a half-car (or full-car) case with the compiled integrator'
    )
    _case_arguments(p)
    p.add_argument(
        '--distance-m', type=float, default=None, help='run length [m] (run.distance_m)'
    )
    p.add_argument(
        '--transient-s',
        type=float,
        default=None,
        help='simulated time before the response is classified [s] (default: half the run)',
    )
    p.set_defaults(func=_half_car)


def _case_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        'scenario', type=case_argument, help='scenario file (half_car or full_car) or case name'
    )
    p.add_argument(
        '--set',
        type=key_value,
        action='append',
        default=[],
        metavar='KEY=VALUE',
        help='scenario key for this call (typed as in a params file), repeatable',
    )
    p.add_argument('--json', action='store_true', help='print one JSON object')
