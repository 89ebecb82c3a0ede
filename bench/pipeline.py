"""Benchmark: the highest real-time factor at which the three-process DDS pipeline loses nothing.

Runs the pipeline on the default scenario (0.25 m spacing, 30 m/s) at increasing real-time
factors and reports, for each, the dropped samples and the wall time; the figure
``loss_free_real_time_factor`` is the highest real-time factor the comparator actually recorded
at (first message to last sample) in a run without any loss; 0 = unpaced, as fast as the
simulator can publish, is tried last. Also times the offline pipeline on the same scenario.
``--method`` picks the live estimator node's method (the comparator waits for every estimate).

``--repeat N`` runs the factors N times in a row and reports the minimum and median of
``loss_free_real_time_factor`` over the passes (``loss_free_real_time_factor`` is then the
minimum: issue 17 asks for >= 20 in every one of five consecutive unpaced runs), the losses of
every pass (``lost_total``) and the load average before and after, because the machine's other
work shares the two cores with the three nodes.
"""

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from vmv import Scenario, scenario_to_yaml
from vmv.estimators import streaming_names
from vmv.offline import run_offline
from vmv.pipeline import dds_environment, run_dds
from vmv.scenario import scenario_from_flat


def _scenario(distance_m: float, rtf: float, method: str) -> Scenario:
    return scenario_from_flat(
        {
            'scenario': 'bench',
            'run.distance_m': distance_m,
            'pipeline.real_time_factor': rtf,
            'estimator.method': method,
        }
    )


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; with --json the last line is one JSON object of figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--distance-m', type=float, default=600.0)
    parser.add_argument(
        '--factors', type=float, nargs='+', default=[1.0, 2.0, 4.0, 8.0, 16.0, 0.0]
    )
    parser.add_argument(
        '--method', default='kinematic', choices=streaming_names(), help='the live estimator node'
    )
    parser.add_argument('--repeat', type=int, default=1, help='passes over the factors')
    parser.add_argument('--json', action='store_true')
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error('--repeat must be >= 1')
    # this process and the nodes run_dds starts: loopback and a private domain (vmv itself uses
    # the caller's, or ROS's default 0, as ros2 run does)
    os.environ.setdefault('ROS_DOMAIN_ID', str(101 + os.getpid() % 100))
    os.environ.update(dds_environment())
    figures: dict[str, float | list[float]] = {'load_average_1min_before': os.getloadavg()[0]}
    passes: list[float] = []
    lost_total = 0
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        start = time.perf_counter()
        run_offline(_scenario(args.distance_m, 0.0, args.method), root / 'offline')
        offline_s = time.perf_counter() - start
        simulated_s = args.distance_m / 30.0
        figures['offline_sim_s_per_wall_s'] = simulated_s / offline_s
        for index in range(args.repeat):
            best = 0.0
            for rtf in args.factors:
                scenario = _scenario(args.distance_m, rtf, args.method)
                path = root / f'rtf{rtf:g}.yaml'
                path.write_text(scenario_to_yaml(scenario))
                start = time.perf_counter()
                with open(root / 'log.txt', 'a') as log:
                    _, report = run_dds(path, scenario, root / f'runs{index}-{rtf:g}', sink=log)
                wall = time.perf_counter() - start
                lost = report['dropped'] + report['duplicated'] + report['out_of_order']
                lost_total += lost
                # the comparator measures from its first message to the last sample recorded
                achieved = report['throughput']['real_time_factor']
                print(
                    f'pass {index + 1}: requested real-time factor {rtf:g}: lost {lost}, '
                    f'recorded at {achieved:.2f}x real time ({wall:.1f} s wall including '
                    f'start-up), load average {os.getloadavg()[0]:.2f}'
                )
                figures[f'achieved_at_rtf_{rtf:g}'] = achieved  # of the last pass
                if lost == 0:
                    best = max(best, achieved)
            passes.append(best)
    figures['loss_free_real_time_factor'] = min(passes)
    figures['loss_free_real_time_factor_median'] = statistics.median(passes)
    figures['loss_free_real_time_factors'] = passes
    figures['lost_total'] = lost_total
    figures['load_average_1min_after'] = os.getloadavg()[0]
    if args.json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f'{key}: {value}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
