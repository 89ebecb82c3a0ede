"""Benchmark and peer comparison: the full car (DYTSI's Cooperrider case) beside DTU's DYTSI.

Speed: the compiled run (:func:`sim_core.full_car_fast.simulate_fast`) of DYTSI's shipped
transient at ``--speed-m-s`` on a sinusoidal centreline (2 mm, 20 m) over ``--distance-m``, best of
``--repeat``; ``sim_s_per_wall_s`` (goal >= 200) and ``sim_s_per_cpu_s`` (process CPU time: the
fairer figure on a shared machine), and the largest lateral difference from the solve_ivp
reference over ``--reference-distance-m``.

Comparison (``--compare``): DYTSI's numbers are read from tests/sim_core/dytsi_full_car.json (a
peer's output, with the commands that produced it); the project's column is computed here with
the same protocols and measures (:mod:`sim_core.full_car_peer`, :mod:`sim_core.analysis.oscillation`), for
the project's model ('ours') and for it with DYTSI's wheelset moments and car pitch inertia
('ours, DYTSI moments', :class:`~sim_core.full_car.FullCarParams` ``dytsi_wheelset_moments``).
The fold is the lowest speed of DYTSI's stepped ramp (2 m/s steps, 6 s holds) at which the
leading wheelset still hunts, and, for the project, also the ramp-and-hold fold of
:func:`sim_core.stability.analyse_stability`. A markdown table goes to stdout.
"""

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from sim_core.contact.table import load_rsgeo_table
from sim_core.full_car import FullCarModel, FullCarParams, simulate_reference
from sim_core.full_car_fast import _integrate, simulate_fast, warm_up
from sim_core.full_car_peer import shipped_state, stepped_branch, transient
from sim_core.half_car import contact_from_rsgeo
from sim_core.stability import analyse_stability, linear_critical_speed
from sim_core.track.sinusoidal import SinusoidalTrack

_ROOT = Path(__file__).resolve().parents[1]
_TABLE = _ROOT / 'data' / 'dtu-rsgeo' / 'RSGEO_1o40.dat'
_DYTSI = _ROOT / 'tests' / 'sim_core' / 'dytsi_full_car.json'


def _speed(model: FullCarModel, args: argparse.Namespace) -> dict[str, float | int | str | bool]:
    x0 = shipped_state(model, args.speed_m_s)
    track = SinusoidalTrack(
        alignment_wavelength_m=20.0, alignment_amplitude_m=0.002, run_in_m=20.0
    )
    hits_before = sum(_integrate.stats.cache_hits.values())
    warm_up_s = warm_up(model, x0)
    from_cache = sum(_integrate.stats.cache_hits.values()) > hits_before
    kwargs: dict[str, object] = {'speed_m_s': args.speed_m_s, 'x0': x0}
    walls, cpus = [], []
    for _ in range(max(args.repeat, 1)):
        start, start_cpu = time.perf_counter(), time.process_time()
        run = simulate_fast(model, track, distance_m=args.distance_m, **kwargs)  # type: ignore[arg-type]
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - start_cpu)
    short_run = {'distance_m': args.reference_distance_m, **kwargs}
    reference = simulate_reference(model, track, **short_run)
    short = simulate_fast(model, track, **short_run)
    lateral = [0, 4, 8, 12]
    difference = float(np.max(np.abs(short.states[:, lateral] - reference.states[:, lateral])))
    return {
        'sim_s_per_wall_s': run.stop_t_s / min(walls),
        'sim_s_per_cpu_s': run.stop_t_s / min(cpus),
        'simulated_s': run.stop_t_s,
        'steps': run.steps,
        'evaluations': run.evaluations,
        'us_per_evaluation': 1e6 * min(cpus) / run.evaluations,
        'max_lateral_difference_m': difference,
        'warm_up_s': warm_up_s,
        'warm_up_from_cache': from_cache,
        'stop_reason': run.stop_reason,
    }


def _column(model: FullCarModel, speeds: np.ndarray, fold_ramp: bool) -> dict[str, float]:
    out: dict[str, float] = {}
    v_lin, f_lin, _, _ = linear_critical_speed(model, np.array([100.0, 115.0]))
    out['linear critical speed [m/s]'] = math.nan if v_lin is None else v_lin
    out['Hopf frequency [Hz]'] = math.nan if f_lin is None else f_lin
    for speed in (30, 60):
        for w in (1, 3):
            sigma, frequency, _, _ = transient(model, float(speed), wheelset=w)
            out[f'{speed} m/s transient, wheelset {w}: decay rate [1/s]'] = sigma
            out[f'{speed} m/s transient, wheelset {w}: frequency [Hz]'] = frequency
    branch = stepped_branch(model, speeds)
    for v in (100.0, 80.0, 60.0):
        k = np.flatnonzero(branch.speed_m_s == v)
        for w in range(4):
            a = branch.amplitude_m[k[0], w] * 1e3 if k.size else math.nan
            f = branch.frequency_hz[k[0], w] if k.size else math.nan
            out[f'{v:.0f} m/s cycle, wheelset {w + 1}: amplitude [mm]'] = a
            out[f'{v:.0f} m/s cycle, wheelset {w + 1}: frequency [Hz]'] = f
    lowest = branch.lowest_hunting_speed_m_s
    out['stepped ramp: lowest hunting speed [m/s]'] = math.nan if lowest is None else lowest
    if fold_ramp:
        result = analyse_stability(model, speeds_m_s=np.arange(60.0, 161.0, 10.0))
        fold = result.nonlinear_critical_speed_m_s
        out['ramp and holds: nonlinear critical speed [m/s]'] = math.nan if fold is None else fold
    return out


def _dytsi_column(reference: dict[str, object], keys: list[str]) -> dict[str, float]:
    linear = reference['linear']
    transients = reference['transient']
    branch = reference['stepped_branch']
    assert isinstance(linear, dict)
    assert isinstance(transients, dict)
    assert isinstance(branch, dict)
    out = dict.fromkeys(keys, math.nan)
    out['linear critical speed [m/s]'] = linear['linear_critical_speed_m_s']
    out['Hopf frequency [Hz]'] = linear['hopf_frequency_hz']
    for name, values in transients.items():
        v, w = name.split('/wheelset_')
        out[f'{v} m/s transient, wheelset {w}: decay rate [1/s]'] = values['decay_rate_per_s']
        out[f'{v} m/s transient, wheelset {w}: frequency [Hz]'] = values['frequency_hz']
    hunting = []
    for v, row in branch.items():
        speed = float(v)
        if row['hunting']:
            hunting.append(speed)
        if speed in (100.0, 80.0, 60.0):
            for w in range(4):
                out[f'{speed:.0f} m/s cycle, wheelset {w + 1}: amplitude [mm]'] = (
                    row['amplitude_m'][w] * 1e3
                )
                out[f'{speed:.0f} m/s cycle, wheelset {w + 1}: frequency [Hz]'] = row[
                    'frequency_hz'
                ][w]
    complete = min(float(v) for v in branch) <= 40.0
    out['stepped ramp: lowest hunting speed [m/s]'] = min(hunting) if complete else math.nan
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; with --json the last line is one JSON object of figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--table', type=Path, default=_TABLE, help='DTU RSGEO contact table')
    parser.add_argument('--speed-m-s', type=float, default=30.0)
    parser.add_argument('--distance-m', type=float, default=600.0)
    parser.add_argument('--reference-distance-m', type=float, default=15.0)
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--compare', action='store_true', help='the table beside DYTSI')
    parser.add_argument('--json', action='store_true')
    args = parser.parse_args(argv)
    contact = contact_from_rsgeo(load_rsgeo_table(args.table))
    model = FullCarModel.build(FullCarParams(), contact)
    figures: dict[str, object] = dict(_speed(model, args))
    if args.compare:
        reference = json.loads(_DYTSI.read_text())
        speeds = np.arange(120.0, 39.0, -2.0)
        ours = _column(model, speeds, fold_ramp=True)
        variant = FullCarModel.build(
            FullCarParams(dytsi_wheelset_moments=True, car_pitch_inertia_kg_m2=2.8e5), contact
        )
        ours_dytsi = _column(variant, speeds, fold_ramp=False)
        dytsi = _dytsi_column(reference, list(ours))
        print('| quantity | DYTSI | ours | diff | ours, DYTSI moments | diff |')
        print('|---|---|---|---|---|---|')
        for key, value in ours.items():
            d, o2 = float(dytsi[key]), float(ours_dytsi.get(key, math.nan))
            print(
                f'| {key} | {d:.4g} | {value:.4g} | {100 * (value / d - 1):+.1f} % '
                f'| {o2:.4g} | {100 * (o2 / d - 1):+.1f} % |'
            )
        figures['comparison'] = {'dytsi': dytsi, 'ours': ours, 'ours_dytsi_moments': ours_dytsi}
    if args.json:
        print(json.dumps(figures, allow_nan=True))
    else:
        for name, figure in figures.items():
            if name != 'comparison':
                print(f'{name}: {figure}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
