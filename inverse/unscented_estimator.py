"""The unscented smoothers (``unscented_rts`` and its streaming fixed-lag form ``unscented``)
built from an estimator context: model, refusals, estimate.

The estimator's vehicle is the reduced nonlinear lateral half car
(:mod:`inverse.half_car_lateral`) of the half car the estimators model (the context's
:class:`~sim_core.vehicles.half_car.HalfCarLinearisation`: the simulator's, with the scenario's
model errors; for the full car the half car that corresponds to it), its track prior the German
spectrum of the context's :class:`~inverse.registry.TrackPrior`. What it cannot represent is refused
before it starts: a vehicle without the half car's contact table (the linear wheelset) or with
a single wheelset, a creep law it does not model, a track spectrum other than the German one. A
divergence ends the estimate: the method is then reported unavailable with the reason and the
distance, never a NaN estimate.

On a random track the prior and the model noise follow the track's class: the German spectrum
of its level scaled by its alignment scale (amplitude A scale²), and the wheelsets'
rate noise — the reduced model's error, which grows with the motion — by the same scale (at
0.05 of the default, the smoother agrees with ``kalman_full`` on a 0.1 mm sinusoid where the
half car is linear; at the default it shrinks such a track toward zero).
"""

import math
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from inverse.errors import EstimatorError
from inverse.half_car_lateral import LateralHalfCar
from inverse.kalman_model import SensorBiasWalks
from inverse.kalman_state_space import modelled_extra_noise
from inverse.registry import EstimatorContext
from inverse.shaping import GERMAN_HIGH_A, GERMAN_LOW_A
from inverse.unscented import UnscentedParams, UnscentedResult, unscented_smooth
from inverse.unscented_lag import UnscentedLagEstimator
from inverse.wiener import modelled_noise
from sim_core.vehicles.half_car import HalfCarLinearisation

__all__ = ['unscented_estimate', 'unscented_lag_estimator', 'unscented_params']


def unscented_params(
    context: EstimatorContext,
    method: str = 'unscented_rts',
    extra_sensors: tuple[str, ...] = (),
) -> UnscentedParams:
    """The smoother's parameters for ``context`` (with the extra sensors ``extra_sensors``, the
    frame yaw rate at most); EstimatorError (naming ``method``) for what it cannot represent."""
    if not isinstance(context.vehicle, HalfCarLinearisation):
        raise EstimatorError(
            f'{method} models the half car on its contact table (vehicle_model half_car '
            'or full_car); this vehicle is not one'
        )
    a, scale = GERMAN_LOW_A, 1.0
    prior = context.track_prior
    if prior is not None:
        if prior.spectrum != 'german':
            raise EstimatorError(
                f"{method}'s track prior is the German spectrum; random_track.spectrum "
                f'{prior.spectrum!r} cannot be represented'
            )
        a = GERMAN_HIGH_A if prior.level == 'high' else GERMAN_LOW_A
        scale = prior.alignment_scale * math.sqrt(a / GERMAN_LOW_A)
        a *= prior.alignment_scale**2
        if scale <= 0.0:
            raise EstimatorError(f'random_track.alignment_scale must be > 0 for {method}')
    speed = context.speed_m_s
    model = context.vehicle.model
    walks = SensorBiasWalks.from_sensor(context.sensor, speed)
    lateral_noise, yaw_noise = modelled_noise(context.sensor)
    defaults = UnscentedParams(
        vehicle=LateralHalfCar.from_half_car(model, speed),
        spacing_m=context.spacing_m,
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
        extra_sensors=extra_sensors,
        extra_noise_std=modelled_extra_noise(context.sensor, extra_sensors),
    )


def unscented_estimate(
    context: EstimatorContext,
    lateral_m: NDArray[np.float64],
    yaw_rad: NDArray[np.float64],
    frame_yaw_rate_rad_s: NDArray[np.float64] | None = None,
) -> UnscentedResult:
    """The smoothed estimate of the whole record (with the measured frame yaw rate if given);
    EstimatorError if it diverged."""
    sensors = () if frame_yaw_rate_rad_s is None else ('frame_yaw_rate',)
    result = unscented_smooth(
        unscented_params(context, extra_sensors=sensors), lateral_m, yaw_rad, frame_yaw_rate_rad_s
    )
    if result.stop_reason:
        raise EstimatorError(
            f'unscented_rts stopped at s = {result.stop_s_m:.1f} m of the record: '
            f'{result.stop_reason}'
        )
    return result


def unscented_lag_estimator(context: EstimatorContext) -> UnscentedLagEstimator:
    """The streaming fixed-lag smoother (``unscented``) over ``estimator.unscented_lag_m``."""
    lag = round(context.options.unscented_lag_m / context.spacing_m)
    return UnscentedLagEstimator(unscented_params(context, 'unscented'), lag, 'unscented')
