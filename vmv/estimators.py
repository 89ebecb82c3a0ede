"""The estimators of a scenario by name: streaming ones for the estimator node, all for reports.

| method | streaming | what it is |
|---|---|---|
| raw | yes | alignment = lateral displacement of the wheelset (naive in-service measurement) |
| kinematic | yes | Klingel inversion y_c = y_w + (b r0/γ) dψ/ds (inverse/kinematic.py) |
| wiener | no | multi-channel Wiener deconvolution with the linear wheelset (inverse/wiener.py) |
| kalman | yes | augmented-state Kalman filter with fixed-lag smoothing (estimator.kalman_lag_m) |
| kalman_rts | no | the same filter with the full Rauch–Tung–Striebel smoother over the run |
| kalman_full | no | steady-state Kalman/RTS on the vehicle's full linearised state space (inverse/kalman_state_space.py) |
| unscented_rts | no | unscented Kalman/RTS smoother on the nonlinear lateral half car (inverse/unscented.py, vmv/unscented_run.py) |

A method's batch result is what its streaming form publishes (the streaming estimator is run over
the recorded measurement), so a report's recomputed methods compare like with like. Every method
reports gauge as not observable (NaN). The estimator's model of the sensor is the scenario's
sensor noise; its model of the vehicle follows ``scenario.vehicle_model``:

* ``linear_wheelset``: the scenario's ``vehicle`` (conicity, b, r0 and the linear wheelset's
  transfer functions), as always;
* ``half_car``: the half car of the run (vmv/half_car_run.half_car_model).
  kinematic — b and r0 of the centred contact, γ the equivalent conicity of the contact table at
  the amplitude estimated from the data (inverse/kinematic.py, :class:`ConicityCurve`);
  wiener — the transfer functions of the half car linearised at the run's speed, including the
  trailing wheelset's delayed input (sim_core/half_car_linear.py);
  kalman, kalman_rts — the filter's model is a single linear wheelset, so it gets the one closest
  to the half car's leading wheelset (:func:`sim_core.half_car_linear.equivalent_linear_wheelset`:
  the half car's wheelset mass and yaw inertia, its primary suspension with the frame held
  straight, the table's Hertz and Kalker values at the static load, and the conicity at
  :data:`KALMAN_AMPLITUDE_M`): consistent, but reduced — the frame, the trailing wheelset,
  gravitational stiffness and spin creep are missing;
  kalman_full — the half car's whole linearisation about its equilibrium (30 states, both
  wheelsets, the trailing one a wheelbase later), the linear baseline with nothing left out but
  the nonlinearity itself. For the nonlinear single wheelset it is the equivalent wheelset's.
* ``full_car``: as ``half_car``, with the half car that corresponds to the full car
  (:attr:`sim_core.full_car.FullCarParams.half_car_params`: the measuring wheelset's bogie under
  half the car body) on the same contact — a reduced model of the full car (the other bogie and
  the car body's yaw are missing), not the vehicle itself.
"""

from dataclasses import dataclass, replace
from functools import lru_cache
from types import SimpleNamespace
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from inverse import EstimatorError, EstimatorParams, KinematicEstimator, estimate_batch
from inverse.kalman import KalmanEstimator, KalmanParams, kalman_smooth, nis_consistency
from inverse.kalman_state_space import (
    StateSpaceKalmanParams,
    TrackInputVehicle,
    state_space_smooth,
)
from inverse.kinematic import ConicityCurve
from inverse.wiener import LinearVehicleModel, WienerParams, vehicle_response, wiener_batch
from sim_core.linear_wheelset import LinearWheelset

__all__ = [
    'KALMAN_AMPLITUDE_M',
    'METHOD_NAMES',
    'STREAMING',
    'BatchEstimate',
    'StreamingEstimator',
    'alignment_response',
    'batch_estimate',
    'estimator_half_car',
    'kinematic_model',
    'model_description',
    'nis_health',
    'state_space_vehicle',
    'streaming_estimator',
]

METHOD_NAMES = (
    'raw',
    'kinematic',
    'wiener',
    'kalman',
    'kalman_rts',
    'kalman_full',
    'unscented_rts',
)
STREAMING = ('raw', 'kinematic', 'kalman')
#: Amplitude of the wheelset relative to the rails at which the Kalman filter's equivalent linear
#: wheelset takes the half car's conicity [m].
KALMAN_AMPLITUDE_M = 1e-3


class StreamingEstimator(Protocol):
    """What the estimator node and the offline pipeline feed sample by sample."""

    @property
    def delay_m(self) -> float: ...

    def push(
        self, stamp_ns: int, s_m: float, lateral_m: float, yaw_rad: float, vertical_m: float
    ) -> list[Any]: ...

    def flush(self) -> list[Any]: ...


@dataclass(frozen=True, slots=True, kw_only=True)
class BatchEstimate:
    """Estimates over a whole run, each (n,); std and NIS where the method gives them."""

    alignment_m: NDArray[np.float64]
    level_m: NDArray[np.float64]
    alignment_std_m: NDArray[np.float64] | None = None
    nis: NDArray[np.float64] | None = None


@lru_cache(maxsize=8)
def _half_car_models(params: Any, table: str) -> tuple[Any, ConicityCurve, LinearWheelset]:
    """(half-car response, conicity curve, equivalent linear wheelset) of a half-car scenario."""
    from sim_core.half_car import HalfCarModel
    from sim_core.half_car_linear import (
        HalfCarResponse,
        equivalent_conicity_curve,
        equivalent_linear_wheelset,
    )
    from vmv.half_car_run import half_car_model

    scenario = SimpleNamespace(half_car=params, half_car_contact_table=table)
    model: HalfCarModel = half_car_model(scenario)
    amplitude, conicity = equivalent_conicity_curve(model.contact)
    return (
        HalfCarResponse(model=model),
        ConicityCurve(amplitude_m=amplitude, conicity=conicity),
        equivalent_linear_wheelset(model, KALMAN_AMPLITUDE_M),
    )


def _is_half_car(scenario: Any) -> bool:
    """True for the vehicles on the half car's contact table (half car, wheelset, full car)."""
    return getattr(scenario, 'vehicle_model', 'linear_wheelset') in (
        'half_car',
        'nonlinear_wheelset',
        'full_car',
    )


def _half_car_params(scenario: Any) -> Any:
    """The half car of the scenario (for ``full_car``, the one corresponding to the full car)."""
    if getattr(scenario, 'vehicle_model', '') == 'full_car':
        return scenario.full_car.half_car_params
    return scenario.half_car


def _linear_model(scenario: Any) -> LinearWheelset | LinearVehicleModel:
    """The Wiener estimator's vehicle: the linear wheelset, the linearised half car, or for the
    nonlinear single wheelset (frame held on the centreline) its equivalent linear wheelset."""
    if getattr(scenario, 'vehicle_model', '') in ('half_car', 'full_car'):
        response: LinearVehicleModel = _half_car_models(*estimator_half_car(scenario))[0]
        return response
    return equivalent_wheelset(scenario)


def alignment_response(scenario: Any, omega_rad_m: NDArray[np.float64]) -> NDArray[np.complex128]:
    """[H_y, H_ψ] (n, 2) of the scenario's linear vehicle model (Wiener's and kalman_full's)."""
    return vehicle_response(_linear_model(scenario), scenario.run.speed_m_s, omega_rad_m)


def equivalent_wheelset(scenario: Any) -> LinearWheelset:
    """The linear wheelset of the scenario, or the half car's equivalent one (at 1 mm)."""
    if _is_half_car(scenario):
        equivalent: LinearWheelset = _half_car_models(*estimator_half_car(scenario))[2]
        return equivalent
    e = scenario.estimator
    vehicle: LinearWheelset = scenario.vehicle
    return replace(
        vehicle,
        mass_kg=vehicle.mass_kg * (1.0 + e.model_mass_error),
        lateral_stiffness_n_per_m=vehicle.lateral_stiffness_n_per_m
        * (1.0 + e.model_stiffness_error),
        yaw_stiffness_n_m_per_rad=vehicle.yaw_stiffness_n_m_per_rad
        * (1.0 + e.model_stiffness_error),
        friction_coefficient=vehicle.friction_coefficient * (1.0 + e.model_friction_error),
    )


_PRIMARY_STIFFNESSES = (
    'primary_lateral_stiffness_n_per_m',
    'primary_longitudinal_stiffness_n_per_m',
    'primary_vertical_stiffness_n_per_m',
)


def estimator_half_car(scenario: Any) -> tuple[Any, str]:
    """The half car the estimators model: the simulator's, with the scenario's model errors
    (``estimator.model_*``: primary stiffnesses, friction, wheelset mass, contact table)."""
    e, params = scenario.estimator, _half_car_params(scenario)
    stiffness = 1.0 + e.model_stiffness_error
    params = replace(
        params,
        **{name: getattr(params, name) * stiffness for name in _PRIMARY_STIFFNESSES},
        friction_coefficient=params.friction_coefficient * (1.0 + e.model_friction_error),
        wheelset_mass_kg=params.wheelset_mass_kg * (1.0 + e.model_mass_error),
    )
    return params, e.model_contact_table or scenario.half_car_contact_table


def model_description(scenario: Any) -> str:
    """Which vehicle model the estimators used, for the report."""
    e = scenario.estimator
    errors = [
        f'{label} {value:+.0%}'
        for label, value in (
            ('primary stiffness', e.model_stiffness_error),
            ('friction coefficient', e.model_friction_error),
            ('wheelset mass', e.model_mass_error),
        )
        if value
    ]
    if e.model_contact_table:
        errors.append(f'contact table {e.model_contact_table}')
    return (
        "the simulated vehicle's own parameters"
        if not errors
        else ("the simulated vehicle's parameters with " + ', '.join(errors))
    )


def kinematic_model(scenario: Any, method: str) -> tuple[EstimatorParams, ConicityCurve | None]:
    """Kinematic-family parameters and, for the half car, its contact's conicity curve."""
    params = scenario.estimator_params(method)
    if not _is_half_car(scenario):
        return params, None
    _, curve, wheelset = _half_car_models(*estimator_half_car(scenario))
    params = replace(
        params,
        contact_semi_distance_m=wheelset.contact_semi_distance_m,
        rolling_radius_m=wheelset.rolling_radius_m,
        conicity=float(curve.conicity[0]),
    )
    return params, curve


def _kalman_params(scenario: Any, lag_samples: int) -> KalmanParams:
    return KalmanParams.from_parts(
        vehicle=equivalent_wheelset(scenario),
        speed_m_s=scenario.run.speed_m_s,
        spacing_m=scenario.estimator_params('kinematic').spacing_m,
        sensor=scenario.sensor,
        estimate_conicity=scenario.estimator.estimate_conicity,
        lag_samples=lag_samples,
    )


def state_space_vehicle(scenario: Any) -> TrackInputVehicle:
    """The scenario's vehicle as a linear state space with the alignment as input."""
    speed = scenario.run.speed_m_s
    if getattr(scenario, 'vehicle_model', '') in ('half_car', 'full_car'):
        from sim_core.half_car import STATE_NAMES
        from sim_core.half_car_linear import TRACK_COMPONENTS, linearise_track_input

        response = _half_car_models(*estimator_half_car(scenario))[0]
        linear = linearise_track_input(response.model, speed)
        weights = np.array(TRACK_COMPONENTS['alignment'])
        return TrackInputVehicle(
            state_matrix=linear.state_matrix,
            lead_input=linear.rail_input[:, :2] @ weights,
            trail_input=linear.rail_input[:, 2:] @ weights,
            trail_delay_m=linear.wheelbase_m,
            lateral_index=STATE_NAMES.index('wheelset_1/lateral'),
            yaw_index=STATE_NAMES.index('wheelset_1/yaw'),
            speed_m_s=speed,
        )
    A, B = equivalent_wheelset(scenario).state_matrices(speed)
    return TrackInputVehicle(
        state_matrix=A,
        lead_input=B,
        trail_input=np.zeros_like(B),
        trail_delay_m=0.0,
        lateral_index=0,
        yaw_index=1,
        speed_m_s=speed,
    )


def streaming_estimator(scenario: Any, method: str | None = None) -> StreamingEstimator:
    """The streaming estimator ``method`` (default: the scenario's) for the node."""
    method = method or scenario.estimator.method
    if method in ('raw', 'kinematic'):
        return KinematicEstimator(*kinematic_model(scenario, method))
    if method == 'kalman':
        spacing = scenario.estimator_params('kinematic').spacing_m
        lag = round(scenario.estimator.kalman_lag_m / spacing)
        return KalmanEstimator(_kalman_params(scenario, lag))
    raise EstimatorError(
        f'estimator.method {method!r} has no streaming form (one of {STREAMING}); '
        'it is computed offline in every report'
    )


def batch_estimate(
    scenario: Any,
    method: str,
    lateral_m: NDArray[np.float64],
    yaw_rad: NDArray[np.float64],
    vertical_m: NDArray[np.float64],
) -> BatchEstimate:
    """Estimates of ``method`` from a whole recorded measurement (the smoother for Kalman)."""
    if method in ('raw', 'kinematic'):
        kinematic, curve = kinematic_model(scenario, method)
        alignment, level = estimate_batch(kinematic, lateral_m, yaw_rad, vertical_m, curve)
        return BatchEstimate(alignment_m=alignment, level_m=level)
    if method == 'wiener':
        params = WienerParams.from_parts(
            vehicle=_linear_model(scenario),
            speed_m_s=scenario.run.speed_m_s,
            spacing_m=scenario.estimator_params('kinematic').spacing_m,
            sensor=scenario.sensor,
            pass_wavelength_m=scenario.estimator.pass_wavelength_m,
            stop_wavelength_m=scenario.estimator.stop_wavelength_m,
        )
        alignment, level, std = wiener_batch(params, lateral_m, yaw_rad, vertical_m)
        return BatchEstimate(alignment_m=alignment, level_m=level, alignment_std_m=std)
    if method == 'kalman':
        return _replay(
            streaming_estimator(scenario, 'kalman'), scenario, lateral_m, yaw_rad, vertical_m
        )
    if method in ('kalman_rts', 'kalman_full', 'unscented_rts'):
        result: Any
        if method == 'unscented_rts':  # the nonlinear smoother (vmv/unscented_run.py)
            from vmv.unscented_run import unscented_estimate

            result = unscented_estimate(scenario, lateral_m, yaw_rad)
        elif method == 'kalman_rts':
            result = kalman_smooth(_kalman_params(scenario, 0), lateral_m, yaw_rad)
        else:
            state_space = StateSpaceKalmanParams.from_parts(
                vehicle=state_space_vehicle(scenario),
                spacing_m=scenario.estimator_params('kinematic').spacing_m,
                sensor=scenario.sensor,
            )
            result = state_space_smooth(state_space, lateral_m, yaw_rad)
        _, level = estimate_batch(
            scenario.estimator_params('kinematic'), lateral_m, yaw_rad, vertical_m
        )
        return BatchEstimate(
            alignment_m=result.alignment_m,
            level_m=level,
            alignment_std_m=result.alignment_std_m,
            nis=result.nis,
        )
    raise EstimatorError(f'unknown estimator {method!r}; known: {METHOD_NAMES}')


def _replay(
    estimator: StreamingEstimator,
    scenario: Any,
    lateral_m: NDArray[np.float64],
    yaw_rad: NDArray[np.float64],
    vertical_m: NDArray[np.float64],
) -> BatchEstimate:
    """Run a streaming estimator over whole arrays on the scenario's sample grid."""
    period_ns = scenario.run.period_ns
    spacing_m = scenario.estimator_params('kinematic').spacing_m
    out: list[Any] = []
    for k, sample in enumerate(zip(lateral_m, yaw_rad, vertical_m, strict=True)):
        out += estimator.push(k * period_ns, k * spacing_m, *(float(v) for v in sample))
    out += estimator.flush()
    return BatchEstimate(
        alignment_m=np.array([e.alignment_m for e in out]),
        level_m=np.array([e.level_m for e in out]),
        alignment_std_m=np.array([e.alignment_std_m for e in out]),
        nis=np.array([e.nis for e in out]),
    )


def nis_health(nis: NDArray[np.float64]) -> dict[str, Any]:
    """Truth-free health of a Kalman run: the normalised innovation squared test (2 dof)."""
    test = nis_consistency(nis[np.isfinite(nis)], dof=2)
    return {
        'nis_mean': float(test.mean),
        'nis_mean_bounds': [float(test.mean_low), float(test.mean_high)],
        'nis_fraction_inside_95': float(test.fraction_inside),
        'consistent': bool(test.consistent),
    }
