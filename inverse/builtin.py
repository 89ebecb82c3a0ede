"""The project's estimators, registered in :mod:`inverse.registry` (import this module to have them).

| method | streaming | what it is |
|---|---|---|
| raw | yes | alignment = lateral displacement of the wheelset (naive in-service measurement) |
| kinematic | yes | Klingel inversion y_c = y_w + (b r0/γ) dψ/ds (inverse/kinematic.py) |
| wiener | no | multi-channel Wiener deconvolution with the vehicle's transfer functions (inverse/wiener.py) |
| kalman | yes | augmented-state Kalman filter on the equivalent wheelset, fixed-lag smoothing (estimator.kalman_lag_m) |
| kalman_rts | no | the same filter with the full Rauch–Tung–Striebel smoother over the run |
| kalman_full | no | steady-state Kalman/RTS on the vehicle's full linearised state space (inverse/kalman_state_space.py), with the extra sensors where enabled |
| unscented_rts | no | unscented Kalman/RTS smoother on the nonlinear lateral half car (inverse/unscented.py, inverse/unscented_estimator.py), with the frame yaw rate where enabled |
| unscented | yes | the same filter with fixed-lag smoothing (estimator.unscented_lag_m; inverse/unscented_lag.py); scored where it is the live method only |

Each is built from the vehicle as the estimators model it
(:class:`~sim_core.vehicles.EstimatorVehicle`): kinematic takes b and r0 of the equivalent wheelset
and, on a nonlinear contact, γ the equivalent conicity at the amplitude estimated from the data
(:class:`~inverse.kinematic.ConicityCurve`); wiener the vehicle's transfer functions (for the half
car its linearisation, the trailing wheelset's delayed input included); kalman and kalman_rts the
single equivalent linear wheelset (consistent, but reduced for the half car: the frame, the
trailing wheelset, gravitational stiffness and spin creep are missing); kalman_full the whole
linearisation. Every method reports gauge as not observable (NaN); level is the low-passed vertical
displacement of the wheelset.
"""

from typing import Any

from inverse.kalman import KalmanEstimator, KalmanParams, kalman_smooth
from inverse.kalman_state_space import (
    StateSpaceKalmanParams,
    TrackInputVehicle,
    state_space_smooth,
)
from inverse.kinematic import ConicityCurve, EstimatorParams, KinematicEstimator, estimate_batch
from inverse.registry import (
    Array,
    BatchEstimate,
    EstimatorContext,
    EstimatorKind,
    StreamingEstimator,
    register_estimator,
)
from inverse.wiener import WienerParams, wiener_batch
from sim_core.sensor import EXTRA_SENSORS

__all__ = ['kinematic_model']


def kinematic_model(
    context: EstimatorContext, method: str
) -> tuple[EstimatorParams, ConicityCurve | None]:
    """Kinematic-family parameters and, on a nonlinear contact, its conicity curve."""
    wheelset, curve = context.vehicle.equivalent_wheelset, context.vehicle.conicity_curve
    conicity = wheelset.conicity if curve is None else float(curve[1][0])
    params = EstimatorParams(
        method=method,
        spacing_m=context.spacing_m,
        contact_semi_distance_m=wheelset.contact_semi_distance_m,
        rolling_radius_m=wheelset.rolling_radius_m,
        conicity=conicity,
        pass_wavelength_m=context.options.pass_wavelength_m,
        stop_wavelength_m=context.options.stop_wavelength_m,
    )
    if curve is None:
        return params, None
    return params, ConicityCurve(amplitude_m=curve[0], conicity=curve[1])


def _kinematic_family(method: str) -> EstimatorKind:
    def batch(
        context: EstimatorContext, lateral: Array, yaw: Array, vertical: Array
    ) -> BatchEstimate:
        params, curve = kinematic_model(context, method)
        alignment, level = estimate_batch(params, lateral, yaw, vertical, curve)
        return BatchEstimate(alignment_m=alignment, level_m=level)

    def streaming(context: EstimatorContext) -> StreamingEstimator:
        return KinematicEstimator(*kinematic_model(context, method))

    description = {
        'raw': 'alignment = lateral displacement of the wheelset',
        'kinematic': "Klingel's kinematic inversion y_c = y_w + (b r0/γ) dψ/ds",
    }[method]
    return EstimatorKind(method, description, batch, streaming)


def _smoothed(
    result: Any, context: EstimatorContext, lateral: Array, yaw: Array, vertical: Array
) -> BatchEstimate:
    """A smoother's alignment, std and NIS with the level every method reports (the low-passed
    vertical displacement)."""
    params, _ = kinematic_model(context, 'kinematic')
    return BatchEstimate(
        alignment_m=result.alignment_m,
        level_m=estimate_batch(params, lateral, yaw, vertical)[1],
        alignment_std_m=result.alignment_std_m,
        nis=result.nis,
    )


def _wiener(
    context: EstimatorContext, lateral: Array, yaw: Array, vertical: Array
) -> BatchEstimate:
    params = WienerParams.from_parts(
        vehicle=context.vehicle.alignment_model,
        speed_m_s=context.speed_m_s,
        spacing_m=context.spacing_m,
        sensor=context.sensor,
        pass_wavelength_m=context.options.pass_wavelength_m,
        stop_wavelength_m=context.options.stop_wavelength_m,
    )
    alignment, level, std = wiener_batch(params, lateral, yaw, vertical)
    return BatchEstimate(alignment_m=alignment, level_m=level, alignment_std_m=std)


def _kalman_params(context: EstimatorContext, lag_samples: int) -> KalmanParams:
    return KalmanParams.from_parts(
        vehicle=context.vehicle.equivalent_wheelset,
        speed_m_s=context.speed_m_s,
        spacing_m=context.spacing_m,
        sensor=context.sensor,
        estimate_conicity=context.options.estimate_conicity,
        lag_samples=lag_samples,
    )


def _kalman(context: EstimatorContext) -> StreamingEstimator:
    lag = round(context.options.kalman_lag_m / context.spacing_m)
    return KalmanEstimator(_kalman_params(context, lag))


def _kalman_rts(
    context: EstimatorContext, lateral: Array, yaw: Array, vertical: Array
) -> BatchEstimate:
    result = kalman_smooth(_kalman_params(context, 0), lateral, yaw)
    return _smoothed(result, context, lateral, yaw, vertical)


def track_input_vehicle(context: EstimatorContext) -> TrackInputVehicle:
    """The vehicle's state space with the alignment as input, at the run's speed."""
    linear = context.vehicle.track_input(context.speed_m_s)
    return TrackInputVehicle(
        state_matrix=linear.state_matrix,
        lead_input=linear.lead_input,
        trail_input=linear.trail_input,
        trail_delay_m=linear.trail_delay_m,
        lateral_index=linear.lateral_index,
        yaw_index=linear.yaw_index,
        speed_m_s=context.speed_m_s,
        lateral_rate_index=linear.lateral_rate_index,
        frame_yaw_rate_index=linear.frame_yaw_rate_index,
    )


def _kalman_full_sensors(
    context: EstimatorContext, lateral: Array, yaw: Array, vertical: Array, extra: dict[str, Array]
) -> BatchEstimate:
    params = StateSpaceKalmanParams.from_parts(
        vehicle=track_input_vehicle(context),
        spacing_m=context.spacing_m,
        sensor=context.sensor,
        extra_sensors=tuple(extra),
    )
    result = state_space_smooth(params, lateral, yaw, extra)
    return _smoothed(result, context, lateral, yaw, vertical)


def _kalman_full(
    context: EstimatorContext, lateral: Array, yaw: Array, vertical: Array
) -> BatchEstimate:
    return _kalman_full_sensors(context, lateral, yaw, vertical, {})


def _unscented_rts_sensors(
    context: EstimatorContext, lateral: Array, yaw: Array, vertical: Array, extra: dict[str, Array]
) -> BatchEstimate:
    from inverse.unscented_estimator import unscented_estimate  # numba only when it runs

    result = unscented_estimate(context, lateral, yaw, extra.get('frame_yaw_rate'))
    return _smoothed(result, context, lateral, yaw, vertical)


def _unscented_rts(
    context: EstimatorContext, lateral: Array, yaw: Array, vertical: Array
) -> BatchEstimate:
    return _unscented_rts_sensors(context, lateral, yaw, vertical, {})


def _unscented(context: EstimatorContext) -> StreamingEstimator:
    from inverse.unscented_estimator import unscented_lag_estimator  # numba only when it runs

    return unscented_lag_estimator(context)


register_estimator(_kinematic_family('raw'))
register_estimator(_kinematic_family('kinematic'))
register_estimator(
    EstimatorKind(
        'wiener',
        "multi-channel Wiener deconvolution with the vehicle's transfer functions",
        batch=_wiener,
    )
)
register_estimator(
    EstimatorKind(
        'kalman',
        'augmented-state Kalman filter on the equivalent wheelset with fixed-lag smoothing',
        streaming=_kalman,
    )
)
register_estimator(
    EstimatorKind(
        'kalman_rts', 'the same Kalman filter with the full RTS smoother', batch=_kalman_rts
    )
)
register_estimator(
    EstimatorKind(
        'kalman_full',
        "steady-state Kalman/RTS on the vehicle's full linearised state space",
        batch=_kalman_full,
        sensors=EXTRA_SENSORS,
        extra_batch=_kalman_full_sensors,
    )
)
register_estimator(
    EstimatorKind(
        'unscented_rts',
        'unscented Kalman/RTS smoother on the nonlinear lateral half car and its contact table',
        batch=_unscented_rts,
        sensors=('frame_yaw_rate',),
        extra_batch=_unscented_rts_sensors,
    )
)
register_estimator(
    EstimatorKind(
        'unscented',
        'the same unscented filter with fixed-lag smoothing (streaming)',
        streaming=_unscented,
        always_scored=False,  # unscented_rts is scored in every report; this where it is live
    )
)
