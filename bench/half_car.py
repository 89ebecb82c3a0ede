"""Benchmark: the seed-002 half car at 30 m/s on a sinusoidal centreline, compiled vs reference.

The compiled run (:func:`sim_core.bogie.half_car_fast.simulate_fast`, ``--method``, at its default
tolerances unless ``--rtol`` / ``--atol`` / ``--atol-rate`` are given) covers ``--distance-m``
(best of ``--repeat`` runs, after a warm-up that compiles the loop or loads it from numba's
cache, reported separately as ``warm_up_s``); the solve_ivp reference
(:func:`sim_core.bogie.half_car.simulate_reference`, rtol 1e-6, atol 1e-9 on positions and 1e-6 on
rates: :func:`sim_core.bogie.half_car.state_atol`) runs the first ``--reference-distance-m`` (300 m:
10 s, the issue's stretch). Figures: ``sim_s_per_wall_s`` (simulated seconds per wall second of
the compiled run; issue 17 asks for >= 1000), ``ratio_to_reference`` (its speed over the
reference's, per simulated second), ``max_lateral_difference_m`` between the two on the
reference stretch (wheelset lateral displacements; <= 1e-6 asked), and the step statistics;
``sim_s_per_cpu_s`` uses the process CPU time instead (the loop is single-threaded), the fairer
figure on a shared machine, and ``load_average_1min`` says how shared it was.
"""

import argparse
import json
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from sim_core.bogie import half_car_imex, half_car_loops
from sim_core.bogie.half_car import (
    HalfCarModel,
    HalfCarParams,
    contact_from_rsgeo,
    simulate_reference,
    state_atol,
    static_equilibrium,
)
from sim_core.bogie.half_car_fast import METHODS, _integrate, simulate_fast, warm_up
from sim_core.contact.table import load_rsgeo_table
from sim_core.track.sinusoidal import SinusoidalTrack

_TABLE = Path(__file__).resolve().parents[1] / 'data' / 'dtu-rsgeo' / 'RSGEO_1o40.dat'


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; with --json the last line is one JSON object of figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--table', type=Path, default=_TABLE, help='DTU RSGEO contact table')
    parser.add_argument('--speed-m-s', type=float, default=30.0)
    parser.add_argument('--distance-m', type=float, default=600.0)
    parser.add_argument('--reference-distance-m', type=float, default=300.0)
    parser.add_argument('--method', choices=METHODS, default=METHODS[0])
    parser.add_argument('--rtol', type=float, help='compiled run (default: its own)')
    parser.add_argument('--atol', type=float, help='compiled run, positions [m, rad]')
    parser.add_argument('--atol-rate', type=float, help='compiled run, rates [m/s, rad/s]')
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--json', action='store_true')
    args = parser.parse_args(argv)
    model = HalfCarModel.build(HalfCarParams(), contact_from_rsgeo(load_rsgeo_table(args.table)))
    x0 = static_equilibrium(model, args.speed_m_s)
    track = SinusoidalTrack(
        alignment_wavelength_m=20.0, alignment_amplitude_m=0.002, run_in_m=20.0
    )
    loops: dict[str, Any] = {
        'dormand_prince': _integrate,
        'rosenbrock_w': half_car_loops.integrate_rosw_run,
        'imex': half_car_imex.integrate_imex_run,
    }
    loop = loops[args.method]
    hits_before = sum(loop.stats.cache_hits.values())
    warm_up_s = warm_up(model, x0, args.method)
    from_cache = sum(loop.stats.cache_hits.values()) > hits_before
    kwargs: dict[str, Any] = {'speed_m_s': args.speed_m_s, 'x0': x0, 'method': args.method}
    if args.rtol is not None:
        kwargs['rtol'] = args.rtol
    if args.atol is not None or args.atol_rate is not None:
        kwargs['atol'] = state_atol(args.atol or 1e-9, args.atol_rate or 1e-6)
    walls, cpus = [], []
    for _ in range(max(args.repeat, 1)):
        start, start_cpu = time.perf_counter(), time.process_time()
        run = simulate_fast(model, track, distance_m=args.distance_m, **kwargs)
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - start_cpu)
    fast_wall = min(walls)
    simulated = run.stop_t_s
    start = time.perf_counter()
    reference = simulate_reference(
        model, track, speed_m_s=args.speed_m_s, distance_m=args.reference_distance_m, x0=x0,
        rtol=1e-6, atol=state_atol(1e-9, 1e-6),
    )  # fmt: skip
    reference_wall = time.perf_counter() - start
    short = simulate_fast(model, track, distance_m=args.reference_distance_m, **kwargs)
    difference = float(np.max(np.abs(short.states[:, [0, 4]] - reference.states[:, [0, 4]])))
    figures = {
        'sim_s_per_wall_s': simulated / fast_wall,
        'sim_s_per_cpu_s': simulated / min(cpus),
        'ratio_to_reference': (simulated / fast_wall) / (reference.stop_t_s / reference_wall),
        'reference_sim_s_per_wall_s': reference.stop_t_s / reference_wall,
        'max_lateral_difference_m': difference,
        'simulated_s': simulated,
        'wall_s': fast_wall,
        'steps': run.steps,
        'evaluations': run.evaluations,
        'mean_step_ms': 1e3 * simulated / run.steps,
        'us_per_evaluation': 1e6 * fast_wall / run.evaluations,
        'warm_up_s': warm_up_s,
        'warm_up_from_cache': from_cache,
        'stop_reason': run.stop_reason,
        'method': args.method,
        'reference_simulated_s': reference.stop_t_s,
        'load_average_1min': os.getloadavg()[0],
    }
    print(
        f'half car at {args.speed_m_s:g} m/s, {args.distance_m:g} m ({simulated:.1f} s simulated), '
        f'{args.method}, tolerances {"default" if args.rtol is None else args.rtol}'
    )
    print(
        f'compiled: {fast_wall:.3f} s wall = {figures["sim_s_per_wall_s"]:.0f}x real time; '
        f'{run.steps} steps ({figures["mean_step_ms"]:.2f} ms mean), '
        f'{figures["us_per_evaluation"]:.2f} us per evaluation'
    )
    print(
        f'reference (solve_ivp RK45, {args.reference_distance_m:g} m): {reference_wall:.2f} s wall '
        f'= {figures["reference_sim_s_per_wall_s"]:.2f}x real time; ratio '
        f'{figures["ratio_to_reference"]:.0f}; max lateral difference {difference:.2e} m'
    )
    print(f'warm-up (compile or cache load): {warm_up_s:.2f} s, from cache: {from_cache}')
    print(f'load average (1 min): {figures["load_average_1min"]:.2f}')
    if args.json:
        print(json.dumps(figures))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
