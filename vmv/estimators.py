"""The estimators of a scenario: its context for the registry, streaming ones for the node, all
for reports.

The estimators are those of :mod:`inverse.registry` (the project's own in :mod:`inverse.builtin`,
any other registered beside them). Each is built from the scenario's
:class:`~inverse.registry.EstimatorContext`: the vehicle as the estimators model it (the
simulated vehicle's :meth:`~sim_core.vehicles.VehicleModel.estimator_vehicle` with the scenario's
model errors ``estimator.model_*``), the run's speed and grid, the sensor's noise and the
estimator section. A method's batch result is what its streaming form publishes, so a report's
recomputed methods compare like with like.
"""

from typing import Any

import numpy as np
from numpy.typing import NDArray

import inverse.builtin  # noqa: F401  (registers the project's estimators)
from inverse import EstimatorError
from inverse.kalman import nis_consistency
from inverse.registry import (
    BatchEstimate,
    EstimatorContext,
    StreamingEstimator,
    TrackPrior,
    estimator_kind,
    estimator_names,
    run_batch,
    scored_names,
    streaming_names,
)
from inverse.wiener import vehicle_response
from sim_core.sensor import EXTRA_SENSORS
from sim_core.vehicles import ModelError

__all__ = [
    'BatchEstimate',
    'StreamingEstimator',
    'alignment_response',
    'batch_estimate',
    'estimator_context',
    'estimator_names',
    'extra_measured',
    'model_description',
    'model_error',
    'nis_health',
    'scored_names',
    'sensor_users',
    'streaming_estimator',
    'streaming_names',
]


def model_error(scenario: Any) -> ModelError:
    """How the scenario's estimators' model differs from its simulated vehicle."""
    e = scenario.estimator
    return ModelError(
        stiffness=e.model_stiffness_error,
        friction=e.model_friction_error,
        mass=e.model_mass_error,
        contact_table=e.model_contact_table,
    )


def estimator_context(scenario: Any) -> EstimatorContext:
    """What the scenario's estimators are built from."""
    track = scenario.random_track
    return EstimatorContext(
        vehicle=scenario.build_vehicle().estimator_vehicle(model_error(scenario)),
        speed_m_s=scenario.run.speed_m_s,
        period_ns=scenario.run.period_ns,
        sensor=scenario.sensor,
        options=scenario.estimator,
        track_prior=TrackPrior(
            spectrum=track.spectrum, level=track.level, alignment_scale=track.alignment_scale
        )
        if scenario.track_model == 'random'
        else None,
    )


def alignment_response(scenario: Any, omega_rad_m: NDArray[np.float64]) -> NDArray[np.complex128]:
    """[H_y, H_ψ] (n, 2) of the estimators' linear vehicle model (Wiener's and kalman_full's)."""
    vehicle = estimator_context(scenario).vehicle.alignment_model
    return vehicle_response(vehicle, scenario.run.speed_m_s, omega_rad_m)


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


def streaming_estimator(scenario: Any, method: str | None = None) -> StreamingEstimator:
    """The streaming estimator ``method`` (default: the scenario's) for the node."""
    method = method or scenario.estimator.method
    kind = estimator_kind(method)
    if kind.streaming is None:
        raise EstimatorError(
            f'estimator.method {method!r} has no streaming form (one of {streaming_names()}); '
            'it is computed offline in every report'
        )
    return kind.streaming(estimator_context(scenario))


def batch_estimate(
    scenario: Any,
    method: str,
    lateral_m: NDArray[np.float64],
    yaw_rad: NDArray[np.float64],
    vertical_m: NDArray[np.float64],
    extra: dict[str, NDArray[np.float64]] | None = None,
) -> BatchEstimate:
    """Estimates of ``method`` from a whole recorded measurement (the smoother for Kalman);
    ``extra`` the measured extra sensors by name, for a method that uses them."""
    kind = estimator_kind(method)
    return run_batch(kind, estimator_context(scenario), lateral_m, yaw_rad, vertical_m, extra)


def extra_measured(scenario: Any, extra: NDArray[np.float64] | None) -> dict[str, Any]:
    """The scenario's enabled extra sensors by name from a measured (n, 2) array of
    sim_core.sensor.EXTRA_SENSORS' columns (none without one)."""
    if extra is None:
        return {}
    return {n: extra[:, EXTRA_SENSORS.index(n)] for n in scenario.sensor.extra_sensors}


def sensor_users(scenario: Any) -> dict[str, tuple[str, ...]]:
    """Per method, the scenario's enabled extra sensors that it uses (methods using none left
    out)."""
    enabled = scenario.sensor.extra_sensors
    out = {}
    for method in estimator_names():
        used = tuple(n for n in enabled if n in estimator_kind(method).sensors)
        if used:
            out[method] = used
    return out


def nis_health(nis: NDArray[np.float64]) -> dict[str, Any]:
    """Truth-free health of a Kalman run: the normalised innovation squared test (2 dof)."""
    test = nis_consistency(nis[np.isfinite(nis)], dof=2)
    return {
        'nis_mean': float(test.mean),
        'nis_mean_bounds': [float(test.mean_low), float(test.mean_high)],
        'nis_fraction_inside_95': float(test.fraction_inside),
        'consistent': bool(test.consistent),
    }
