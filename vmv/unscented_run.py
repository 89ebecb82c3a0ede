"""The unscented smoother (``unscented_rts``) of a scenario: its model, its refusals, its estimate.

The estimator's vehicle is the reduced nonlinear lateral half car
(:mod:`inverse.half_car_lateral`) of the half car the estimators model
(:func:`vmv.estimators.estimator_half_car`: the simulator's, with the scenario's model errors),
its track prior the German spectrum of the scenario's level. What it cannot represent is refused
before it starts: a vehicle without the half car's contact table (the linear wheelset) or with
a single wheelset, a creep law it does not model, a track spectrum other than the German one. A
divergence ends the estimate: the method is then reported unavailable with the reason and the
distance, never a NaN estimate.

On a random track the prior and the model noise follow the track's class: the German spectrum
of its level scaled by ``random_track.alignment_scale`` (amplitude A scale²), and the wheelsets'
rate noise — the reduced model's error, which grows with the motion — by the same scale (at
0.05 of the default, the smoother agrees with ``kalman_full`` on a 0.1 mm sinusoid where the
half car is linear; at the default it shrinks such a track toward zero).
"""

import math
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from inverse.errors import EstimatorError
from inverse.half_car_lateral import LateralHalfCar
from inverse.kalman_model import SensorBiasWalks
from inverse.shaping import GERMAN_HIGH_A, GERMAN_LOW_A
from inverse.unscented import UnscentedParams, UnscentedResult, unscented_smooth
from inverse.wiener import modelled_noise

__all__ = ['unscented_estimate', 'unscented_params']

_MODELLED_VEHICLES = ('half_car', 'full_car')


def unscented_params(scenario: Any) -> UnscentedParams:
    """The smoother's parameters for ``scenario``; EstimatorError for what it cannot represent."""
    vehicle = getattr(scenario, 'vehicle_model', 'linear_wheelset')
    if vehicle not in _MODELLED_VEHICLES:
        raise EstimatorError(
            f'unscented_rts models the half car on its contact table; vehicle_model {vehicle!r} '
            f'is not one (use one of {_MODELLED_VEHICLES})'
        )
    a, scale = GERMAN_LOW_A, 1.0
    if scenario.track_model == 'random':
        spectrum = scenario.random_track.spectrum
        if spectrum != 'german':
            raise EstimatorError(
                f"unscented_rts's track prior is the German spectrum; random_track.spectrum "
                f'{spectrum!r} cannot be represented'
            )
        a = GERMAN_HIGH_A if scenario.random_track.level == 'high' else GERMAN_LOW_A
        scale = scenario.random_track.alignment_scale * math.sqrt(a / GERMAN_LOW_A)
        a *= scenario.random_track.alignment_scale**2
        if scale <= 0.0:
            raise EstimatorError('random_track.alignment_scale must be > 0 for unscented_rts')
    from vmv.estimators import _half_car_models, estimator_half_car

    speed = scenario.run.speed_m_s
    model = _half_car_models(*estimator_half_car(scenario))[0].model
    walks = SensorBiasWalks.from_sensor(scenario.sensor, speed)
    lateral_noise, yaw_noise = modelled_noise(scenario.sensor)
    defaults = UnscentedParams(
        vehicle=LateralHalfCar.from_half_car(model, speed),
        spacing_m=scenario.estimator_params('kinematic').spacing_m,
        lateral_noise_std_m=lateral_noise,
        yaw_noise_std_rad=yaw_noise,
    )
    return replace(
        defaults,
        lateral_rate_noise_m_s=defaults.lateral_rate_noise_m_s * scale,
        yaw_rate_noise_rad_s=defaults.yaw_rate_noise_rad_s * scale,
        spectrum_a=a,
        yaw_bias_walk_rad_per_sqrt_m=walks.yaw_walk_rad_per_sqrt_m,
        yaw_bias_std_rad=walks.yaw_std_rad,
        lateral_bias_walk_m_per_sqrt_m=(
            walks.lateral_walk_m_per_sqrt_m if walks.lateral_drifts else None
        ),
        lateral_bias_std_m=walks.lateral_std_m,
    )


def unscented_estimate(
    scenario: Any, lateral_m: NDArray[np.float64], yaw_rad: NDArray[np.float64]
) -> UnscentedResult:
    """The smoothed estimate of the whole record; EstimatorError if it diverged."""
    result = unscented_smooth(unscented_params(scenario), lateral_m, yaw_rad)
    if result.stop_reason:
        raise EstimatorError(
            f'unscented_rts stopped at s = {result.stop_s_m:.1f} m of the record: '
            f'{result.stop_reason}'
        )
    return result
