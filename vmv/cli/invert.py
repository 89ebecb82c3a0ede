"""`vmv invert`: nonlinear model-based inversion of a window of a half-car run, with its verdict.

The scenario (vmv/scenario.py, ``vehicle_model: half_car``) is simulated as ``vmv run`` would;
the leading wheelset's measured y and ψ (with the scenario's sensor noise, whose std is also the
σ of the fit unless overridden) over one window are inverted by :mod:`inverse.nonlinear`, and
every distinct solution that explains them within the noise is printed. For a sinusoidal track
the true window parameters and their cost are printed too, so the verdict can be checked.
"""

import argparse
import json
import time
from pathlib import Path
from typing import Any

from inverse.nonlinear import InversionOptions, WindowProblem, invert_window
from inverse.nonlinear_verdict import InversionError, InversionResult
from inverse.nonlinear_window import AxleMeasurement, window_parameters
from sim_core.bogie.half_car import HalfCarModel
from vmv.errors import ScenarioError
from vmv.scenario import Scenario, load_scenario
from vmv.shipped import case_argument

__all__ = ['add_parsers', 'invert_scenario']


def _noise(scenario: Scenario, lateral: float | None, yaw: float | None) -> tuple[float, float]:
    sensor = scenario.sensor
    if sensor.lateral_bias_m != 0.0 or sensor.yaw_bias_rad != 0.0:
        raise ScenarioError(
            'sensor.lateral_bias_m and sensor.yaw_bias_rad must be 0 for vmv invert (a bias is '
            f'not fitted), got {sensor.lateral_bias_m!r}, {sensor.yaw_bias_rad!r}'
        )
    sigma_y = sensor.lateral_noise_std_m if lateral is None else lateral
    sigma_psi = sensor.yaw_noise_std_rad if yaw is None else yaw
    if not sigma_y > 0.0 or not sigma_psi > 0.0:
        raise ScenarioError(
            'the χ² verdict needs the noise: sensor.lateral_noise_std_m and '
            'sensor.yaw_noise_std_rad must be > 0, or give --lateral-std-m and --yaw-std-rad '
            f'(got {sigma_y!r}, {sigma_psi!r})'
        )
    return sigma_y, sigma_psi


def _truth(
    scenario: Scenario,
    model: HalfCarModel,
    measurement: AxleMeasurement,
    options: InversionOptions,
    result: InversionResult,
) -> tuple[dict[str, Any] | None, int]:
    """The scenario's own track as window parameters and its cost, if the family holds it."""
    if scenario.track_model != 'sinusoidal':
        return None, 0
    try:
        params = window_parameters(scenario.track, result.s_centre_m, options.components)
    except InversionError:  # components of different wavelengths: not in the family
        return None, 0
    problem = WindowProblem(
        model=model, measurement=measurement, options=options, s_start_m=result.s_start_m
    )
    cost = problem.cost(params)
    return {
        'params_m': dict(zip(result.names, map(float, params), strict=True)),
        'cost': cost,
        'delta_chi2_to_best': 2.0 * (cost - result.best.cost),
    }, problem.calls


def invert_scenario(
    path: Path,
    options: InversionOptions,
    *,
    start_m: float | None = None,
    wavelengths_m: tuple[float, ...] | None = None,
    lateral_std_m: float | None = None,
    yaw_std_rad: float | None = None,
) -> dict[str, Any]:
    """Simulate the scenario, invert one window and return the JSON-ready report."""
    from sim_core.vehicles.half_car import HalfCarVehicle  # numba only when it is needed

    scenario = load_scenario(path)
    vehicle = scenario.build_vehicle()
    if not isinstance(vehicle, HalfCarVehicle):  # the window inversion runs the half car itself
        raise ScenarioError(
            f'vehicle_model must be half_car for vmv invert, got {scenario.vehicle_model!r}'
        )
    sigma_y, sigma_psi = _noise(scenario, lateral_std_m, yaw_std_rad)
    wall = time.perf_counter()
    record = scenario.simulate()
    measurement = AxleMeasurement(
        s_m=record.s_m, lateral_m=record.measured[:, 0], yaw_rad=record.measured[:, 1],
        lateral_std_m=sigma_y, yaw_std_rad=sigma_psi, speed_m_s=scenario.run.speed_m_s,
    )  # fmt: skip
    model = vehicle.model
    result = invert_window(
        model, measurement, options, s_start_m=start_m, wavelengths_m=wavelengths_m
    )
    truth, calls = _truth(scenario, model, measurement, options, result)
    report: dict[str, Any] = {'scenario': scenario.name, 'speed_m_s': scenario.run.speed_m_s}
    report |= result.as_dict()
    report['truth'] = truth
    report['simulator_calls'] = result.simulator_calls + calls
    report['wall_s'] = time.perf_counter() - wall
    return report


def _mm(value: float | None) -> str:
    return '∞' if value is None else f'{1e3 * value:.4f}'


def _print(report: dict[str, Any]) -> None:
    print(
        f'{report["scenario"]}: window [{report["s_start_m"]:.2f}, '
        f'{report["s_start_m"] + report["window_m"]:.2f}] m at {report["speed_m_s"]:g} m/s, '
        f'N = {report["n_residuals"]} residuals, wavelengths '
        f'{", ".join(f"{w:.3f}" for w in report["wavelengths_m"])} m '
        f'({report["wavelength_source"]}), {report["simulator_calls"]} simulator calls, '
        f'{report["wall_s"]:.1f} s'
    )
    alternatives = report['alternatives']
    verdict = 'unique' if report['unique'] else 'NOT unique'
    print(
        f'verdict: {verdict}: {len(alternatives)} distinct solution(s) within Δχ² = '
        f'{report["delta_chi2"]:.2f} of the best; best fit '
        f'{"consistent" if report["consistent"] else "INCONSISTENT"} with the noise '
        f'(χ² limit {report["consistency_limit"]:.1f})'
    )
    if report['not_determined']:
        print(f'  not determined by the measurement: {", ".join(report["not_determined"])}')
    for rank, sol in enumerate(alternatives, 1):
        origin = 'straight track' if sol['start'] < 0 else f'start {sol["start"]}'
        print(
            f'  #{rank} from λ = {sol["candidate_m"]:.3f} m ({origin}): cost {sol["cost"]:.2f}, '
            f'rms y {1e3 * sol["rms_lateral_m"]:.4f} mm, ψ {1e3 * sol["rms_yaw_rad"]:.4f} mrad'
        )
        for name, value in sol['params_m'].items():
            flag = '' if sol['determined'][name] else '  (not determined)'
            std = sol['std_m'][name]
            if name == 'wavelength_m':
                text = '∞' if std is None else f'{std:.4f}'
                print(f'      {name:16s} {value:9.4f} ± {text} m{flag}')
            else:
                print(f'      {name:16s} {1e3 * value:+9.4f} ± {_mm(std)} mm{flag}')
    truth = report['truth']
    if truth is not None:
        values = ', '.join(
            f'{k} {v:.4f} m' if k == 'wavelength_m' else f'{k} {1e3 * v:+.4f} mm'
            for k, v in truth['params_m'].items()
        )
        print(
            f'  truth: {values}; cost {truth["cost"]:.2f}, 2ΔC to the best '
            f'{truth["delta_chi2_to_best"]:.2f}'
        )


def _invert(args: argparse.Namespace) -> int:
    options = InversionOptions(
        window_m=args.window_m, starts=args.starts, seed=args.seed,
        components=tuple(args.components),
    )  # fmt: skip
    report = invert_scenario(
        Path(args.scenario), options, start_m=args.start_m,
        wavelengths_m=None if args.wavelength_m is None else tuple(args.wavelength_m),
        lateral_std_m=args.lateral_std_m, yaw_std_rad=args.yaw_std_rad,
    )  # fmt: skip
    _print(report)
    if args.json:
        print(json.dumps(report))
    return 0


def add_parsers(subparsers: 'argparse._SubParsersAction[argparse.ArgumentParser]') -> None:
    """Register ``invert``."""
    p = subparsers.add_parser(
        'invert',
        help='nonlinear inversion of a window of a half-car run, with a non-uniqueness verdict',
    )
    p.add_argument(
        'scenario', type=case_argument, help='scenario file (vehicle_model: half_car) or case name'
    )
    p.add_argument('--window-m', type=float, default=40.0, help='window length (default 40 m)')
    p.add_argument('--start-m', type=float, default=None, help='window start (default: run end)')
    p.add_argument('--starts', type=int, default=4, help='starting points per wavelength')
    p.add_argument(
        '--wavelength-m', type=float, nargs='+', default=None,
        help='candidate wavelengths (default: from the measured spectrum)',
    )  # fmt: skip
    p.add_argument(
        '--components', nargs='+', choices=('alignment', 'gauge'),
        default=['alignment', 'gauge'], help='what to fit (default: alignment gauge)',
    )  # fmt: skip
    p.add_argument('--lateral-std-m', type=float, default=None, help='σ of y (default: sensor)')
    p.add_argument('--yaw-std-rad', type=float, default=None, help='σ of ψ (default: sensor)')
    p.add_argument('--seed', type=int, default=0, help='seed of the random starts')
    p.add_argument('--json', action='store_true', help='print one JSON object on the last line')
    p.set_defaults(func=_invert)
