"""Benchmark: wall time and peak memory of an offline run against its length (issue 17).

Each run is ``vmv run --offline`` of a shipped scenario with ``run.distance_m`` set (bag, report
and figures written into a scratch folder, deleted after the run), in a fresh subprocess, so its
peak resident set (``ru_maxrss`` of that child alone, from ``os.wait4``) is its own. Vehicles:
``linear_wheelset`` (the demo scenario, config/demo.yaml) and ``half_car`` (the seed-002 half
car driving the pipeline, config/cases/true_christiansen_pipeline.yaml). Figures per run:
``wall_s``, ``cpu_s`` (the child's user + system time: the fairer figure on a shared machine)
and ``peak_rss_mb``; per vehicle the least-squares slopes ``rss_mb_per_km`` and
``wall_s_per_km`` over the distances run. Issue 17 asks for 100 km of the demo in <= 3 minutes
and <= 1 GB, and a memory slope under 1 MB per km.

    python bench/scale.py --json                                   # 1, 10, 100 km, both vehicles
    python bench/scale.py --distances-km 1 10 --vehicles half_car --json

The half car at 100 km simulates 3333 s of a 30 m/s run; it takes minutes (its record is
simulated whole, the report section by section).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

_ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {
    'linear_wheelset': _ROOT / 'config' / 'demo.yaml',
    'half_car': _ROOT / 'config' / 'cases' / 'true_christiansen_pipeline.yaml',
}

_CHILD = """
import sys
from pathlib import Path
from vmv.offline import run_offline
from vmv.scenario import load_scenario, scenario_from_flat
flat = load_scenario(Path(sys.argv[1])).flat()
flat['run.distance_m'] = float(sys.argv[2])
run_offline(scenario_from_flat(flat), Path(sys.argv[3]))
"""


def run_once(vehicle: str, distance_km: float) -> dict[str, Any]:
    """One offline run in a fresh process: its wall time and peak RSS."""
    env = os.environ | {
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
        'OPENBLAS_NUM_THREADS': '1',
    }
    with tempfile.TemporaryDirectory(prefix='vmv-scale-') as scratch:
        command = [
            sys.executable,
            '-c',
            _CHILD,
            str(SCENARIOS[vehicle]),
            str(distance_km * 1e3),
            scratch,
        ]
        start = time.perf_counter()
        child = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL)
        _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - start
        child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode != 0:
        raise SystemExit(f'scale: {vehicle} at {distance_km} km failed (exit {child.returncode})')
    return {
        'vehicle': vehicle,
        'distance_km': distance_km,
        'wall_s': wall,
        'cpu_s': usage.ru_utime + usage.ru_stime,
        'peak_rss_mb': usage.ru_maxrss / 1024.0,  # kB on Linux
    }


def slopes(runs: list[dict[str, Any]], key: str) -> dict[str, float | None]:
    """Least-squares slope of ``key`` against distance, per vehicle (None with one distance)."""
    out: dict[str, float | None] = {}
    for vehicle in dict.fromkeys(r['vehicle'] for r in runs):
        mine = [r for r in runs if r['vehicle'] == vehicle]
        km = np.array([r['distance_km'] for r in mine])
        if np.unique(km).size < 2:
            out[vehicle] = None
            continue
        out[vehicle] = float(np.polyfit(km, [r[key] for r in mine], 1)[0])
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--distances-km', type=float, nargs='+', default=[1.0, 10.0, 100.0])
    parser.add_argument(
        '--vehicles', nargs='+', choices=sorted(SCENARIOS), default=list(SCENARIOS)
    )
    parser.add_argument('--json', action='store_true', help='print one JSON object last')
    args = parser.parse_args(argv)
    runs = []
    for vehicle in args.vehicles:
        for distance in args.distances_km:
            run = run_once(vehicle, distance)
            runs.append(run)
            if not args.json:
                print(
                    f'{vehicle:16s} {distance:7.1f} km  {run["wall_s"]:8.1f} s  '
                    f'{run["cpu_s"]:8.1f} s CPU  {run["peak_rss_mb"]:7.0f} MB',
                    flush=True,
                )
    result = {
        'runs': runs,
        'rss_mb_per_km': slopes(runs, 'peak_rss_mb'),
        'wall_s_per_km': slopes(runs, 'wall_s'),
        'cpu_s_per_km': slopes(runs, 'cpu_s'),
        'load_average_1min': os.getloadavg()[0],
    }
    print(json.dumps(result) if args.json else json.dumps(result, indent=2))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
