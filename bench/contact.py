"""Benchmark: building the S1002/60E1 (1:40) contact table and one interpolated lookup.

``table_build_s`` is the best of ``--repeat`` builds of the table at 0.05 mm over ±12 mm (the
issue asks for <= 2 s); ``lookup_us`` is the time of one ``ContactGeometry.lookup`` of all the
contact quantities the vehicle right-hand side needs, at scattered displacements inside the
valid range (the issue asks for <= 1 µs); ``vector_lookup_us`` is one vectorised
``interpolate`` of one column at 2 displacements, for comparison.
"""

import argparse
import json
import timeit

import numpy as np

from sim_core.contact.geometry import build_contact_geometry
from sim_core.contact.profiles import CANT_1_IN_40, rail_60e1, wheel_s1002


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; with --json the last line is one JSON object of figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--lookups', type=int, default=200_000)
    parser.add_argument('--json', action='store_true')
    args = parser.parse_args(argv)
    wheel, rail = wheel_s1002(), rail_60e1(cant_rad=CANT_1_IN_40)
    builds = timeit.repeat(
        lambda: build_contact_geometry(wheel, rail, y_max_m=0.012, step_m=5e-5),
        number=1,
        repeat=args.repeat,
    )
    geometry = build_contact_geometry(wheel, rail, y_max_m=0.012, step_m=5e-5)
    low, high = geometry.valid_range_m
    rng = np.random.default_rng(1)
    points = rng.uniform(low, high, 1000).tolist()
    lookup = geometry.lookup

    def sweep() -> None:
        for y in points:
            lookup(y)

    loops = max(args.lookups // len(points), 1)
    sweep_s = min(timeit.repeat(sweep, number=loops, repeat=5))
    lookup_us = sweep_s / (loops * len(points)) * 1e6
    pair = np.array(points[:2])
    vector_s = min(
        timeit.repeat(lambda: geometry.interpolate(pair, 'r_left_m'), number=2000, repeat=5)
    )
    figures = {
        'table_build_s': min(builds),
        'table_rows': int(geometry.y_m.size),
        'lookup_us': lookup_us,
        'vector_lookup_us': vector_s / 2000 * 1e6,
    }
    print(f'table build (481 rows, ±12 mm at 0.05 mm): {figures["table_build_s"]:.3f} s')
    print(f'one lookup of {len(geometry.lookup(0.0))} contact quantities: {lookup_us:.3f} µs')
    vector_us = figures['vector_lookup_us']
    print(f'one vectorised interpolate of one column at 2 points: {vector_us:.2f} µs')
    if args.json:
        print(json.dumps(figures))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
