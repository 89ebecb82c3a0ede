"""Benchmark: one Kalman filter step, the Kalman smoother and the Wiener deconvolution of 1 km.

``kalman_step_us`` is the best-of-``--repeat`` time of one predict + update of the 8-state
extended Kalman filter (yaw bias and conicity estimated; the issue asks for <= 50 µs);
``kalman_step_fixed_us`` the same for the 7-state linear filter (conicity fixed);
``kalman_push_lag40_us`` one streaming push with fixed-lag smoothing over 40 samples (10 m);
``kalman_smooth_1km_s`` the forward filter and RTS smoother over a 1 km run at 0.25 m;
``wiener_1km_s`` the Wiener deconvolution of the same run; ``kalman_build_ms`` building the
filter (its Φ, ∂Φ/∂γ and Q tables); ``unscented_rts_s_per_km`` the unscented filter and
smoother on the nonlinear half car (inverse/unscented.py) per simulated kilometre, on 1 km of
the shipped ``german_low_30_half_car_s1002`` case, one core (goal <= 10 s/km);
``unscented_push_us`` one push of its streaming fixed-lag form (``unscented``, the scenario's
``estimator.unscented_lag_m``) on the same kilometre and ``unscented_real_time_factor`` the
simulated time it covers per wall second (>= 1: the estimator node keeps up; 120 samples per
simulated second at 30 m/s and 0.25 m).
"""

import argparse
import json
import timeit
from dataclasses import replace

from inverse.kalman import KalmanEstimator, KalmanFilter, KalmanParams, kalman_smooth
from inverse.unscented import unscented_smooth
from inverse.wiener import WienerParams, deconvolve
from vmv.scenario import scenario_from_flat


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; with --json the last line is one JSON object of figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--repeat', type=int, default=5)
    parser.add_argument('--steps', type=int, default=4000)
    parser.add_argument('--json', action='store_true')
    args = parser.parse_args(argv)
    scenario = scenario_from_flat(
        {
            'run.distance_m': 1000.0,
            'sensor.lateral_noise_std_m': 1e-4,
            'sensor.yaw_noise_std_rad': 5e-5,
        }
    )
    record = scenario.simulate()
    y, psi = record.measured[:, 0], record.measured[:, 1]
    spacing = scenario.estimator_params().spacing_m
    pieces = {
        'vehicle': scenario.vehicle,
        'speed_m_s': scenario.run.speed_m_s,
        'spacing_m': spacing,
        'sensor': scenario.sensor,
    }
    params = KalmanParams.from_parts(**pieces)  # type: ignore[arg-type]
    figures: dict[str, float] = {}
    build = timeit.repeat(lambda: KalmanFilter(params), number=1, repeat=args.repeat)
    figures['kalman_build_ms'] = min(build) * 1e3
    for name, p in (
        ('kalman_step_us', params),
        ('kalman_step_fixed_us', replace(params, estimate_conicity=False)),
    ):
        f = KalmanFilter(p)
        samples = list(zip(y.tolist(), psi.tolist(), strict=True))[: args.steps]

        def run(f: KalmanFilter = f, samples: list[tuple[float, float]] = samples) -> None:
            for lateral, yaw in samples:
                f.predict()
                f.update(lateral, yaw)

        best = min(timeit.repeat(run, number=1, repeat=args.repeat))
        figures[name] = best / len(samples) * 1e6
    lagged = replace(params, lag_samples=40)

    def push_all() -> None:
        estimator = KalmanEstimator(lagged)
        for k in range(1000):
            estimator.push(int(record.stamps_ns[k]), float(record.s_m[k]), y[k], psi[k], 0.0)

    figures['kalman_push_lag40_us'] = min(timeit.repeat(push_all, number=1, repeat=3)) / 1e3 * 1e6
    figures['kalman_smooth_1km_s'] = min(
        timeit.repeat(lambda: kalman_smooth(params, y, psi), number=1, repeat=3)
    )
    wiener = WienerParams.from_parts(**pieces)  # type: ignore[arg-type]
    figures['wiener_1km_s'] = min(
        timeit.repeat(lambda: deconvolve(wiener, y, psi), number=1, repeat=args.repeat)
    )
    figures.update(_unscented_figures())
    print(f'Kalman filter build (Φ, ∂Φ/∂γ, Q tables): {figures["kalman_build_ms"]:.1f} ms')
    print(f'one EKF step, 8 states (goal <= 50 µs): {figures["kalman_step_us"]:.1f} µs')
    print(f'one KF step, 7 states, fixed conicity: {figures["kalman_step_fixed_us"]:.1f} µs')
    print(f'one streaming push, fixed lag 40: {figures["kalman_push_lag40_us"]:.1f} µs')
    print(
        f'filter + RTS smoother, 1 km ({y.size} samples): {figures["kalman_smooth_1km_s"]:.3f} s'
    )
    print(f'Wiener deconvolution, 1 km: {figures["wiener_1km_s"] * 1e3:.1f} ms')
    print(
        f'unscented RTS smoother, half car (goal <= 10 s/km): {figures["unscented_rts_s_per_km"]:.2f} s/km'
    )
    print(
        f'unscented fixed-lag push: {figures["unscented_push_us"]:.0f} µs, '
        f'{figures["unscented_real_time_factor"]:.1f}x real time (goal >= 1)'
    )
    if args.json:
        print(json.dumps(figures))
    return 0


def _unscented_figures() -> dict[str, float]:
    """The unscented smoother on 1 km of the S1002 half car (best of 2): batch seconds per
    simulated km, one streaming push [µs] and the streaming form's real-time factor."""
    from inverse.unscented_estimator import unscented_params
    from vmv.estimators import estimator_context, streaming_estimator
    from vmv.scenario import load_scenario
    from vmv.shipped import resolve_case

    base = load_scenario(resolve_case('german_low_30_half_car_s1002'))
    scenario = scenario_from_flat({**base.flat(), 'run.distance_m': 1000.0})
    record = scenario.simulate()
    y, psi = record.measured[:, 0], record.measured[:, 1]
    params = unscented_params(estimator_context(scenario))
    unscented_smooth(params, y[:50], psi[:50])  # compile the kernels outside the timing
    seconds = min(timeit.repeat(lambda: unscented_smooth(params, y, psi), number=1, repeat=2))
    samples = list(
        zip(record.stamps_ns.tolist(), record.s_m.tolist(), y.tolist(), psi.tolist(), strict=True)
    )

    def stream() -> None:
        estimator = streaming_estimator(scenario, 'unscented')
        for stamp, s_m, lateral, yaw in samples:
            estimator.push(stamp, s_m, lateral, yaw, 0.0)
        estimator.flush()

    streaming = min(timeit.repeat(stream, number=1, repeat=2))
    simulated_s = len(samples) * scenario.run.period_ns * 1e-9
    return {
        'unscented_rts_s_per_km': seconds / (scenario.run.distance_m / 1000.0),
        'unscented_push_us': streaming / len(samples) * 1e6,
        'unscented_real_time_factor': simulated_s / streaming,
    }


if __name__ == '__main__':
    raise SystemExit(main())
