"""The nonlinear single wheelset as the vehicle of a pipeline run (``vehicle_model: nonlinear_wheelset``).

The compiled nonlinear wheelset (sim_core/nonlinear_wheelset_fast.py) runs over the scenario's
track on the scenario's sample grid; its lateral displacement and yaw become the run's states.
Its parameters are the leading wheelset of the ``half_car`` section
(:meth:`~sim_core.nonlinear_wheelset.NonlinearWheelsetParams.from_half_car`) on the contact of
``half_car_contact_table`` (a RSGEO file, or S1002 on 60E1 at 1:40). Vertical motion follows the
contact quasi-statically, so a longitudinal level is refused and the vertical states are zero; a
run that climbs a flange or derails stops with the diagnostic (where and why) before anything is
published.
"""

import numpy as np

from sim_core import RunRecord, VehicleHealth
from sim_core.nonlinear_wheelset import NonlinearWheelset, NonlinearWheelsetParams, wheel_loads
from sim_core.nonlinear_wheelset_fast import simulate_fast
from sim_core.nonlinear_wheelset_stability import linear_critical_speed
from vmv.half_car_run import (
    grid,
    half_car_model,
    lateral_track,
    measured_record,
    record_length,
)

__all__ = ['nonlinear_wheelset_model', 'simulate_nonlinear_wheelset']


def nonlinear_wheelset_model(scenario: 'Scenario') -> NonlinearWheelset:  # type: ignore[name-defined]  # noqa: F821
    """The leading wheelset of the scenario's half car on the half car's contact."""
    contact = half_car_model(scenario).contact
    params = NonlinearWheelsetParams.from_half_car(scenario.half_car)
    return NonlinearWheelset(params=params, contact=contact)


def simulate_nonlinear_wheelset(scenario: 'Scenario') -> RunRecord:  # type: ignore[name-defined]  # noqa: F821
    """Run the nonlinear wheelset over the scenario's track on the scenario's sample grid."""
    track = lateral_track(scenario)
    run = scenario.run
    model = nonlinear_wheelset_model(scenario)
    n = run.samples
    step_m = run.speed_m_s * run.period_ns * 1e-9
    result = simulate_fast(
        model, track, speed_m_s=run.speed_m_s, distance_m=(n - 1) * step_m,
        x0=np.array([run.initial_lateral_m, 0.0, 0.0, 0.0]), spacing_m=step_m, rtol=1e-6,
        atol=1e-9,
    )  # fmt: skip
    n, stopped = record_length(result, n, 'nonlinear wheelset')
    states = np.ascontiguousarray(result.states[:n])
    vertical_states = np.zeros((n, 2))
    rails = track.sample(grid(run, n)[1])
    loads = wheel_loads(model, track, result)[:n]  # (n, wheel, [u, N, Y, Q])
    normal, y_force, q_force = loads[..., 1], loads[..., 2], loads[..., 3]
    mu = model.params.friction_coefficient
    health = VehicleHealth(
        flange_gap_m=run.flange_clearance_m
        + 0.5 * rails.gauge_m
        - np.abs(states[:, 0] - rails.alignment_m),
        derailment_quotient=np.max(y_force / np.maximum(q_force, 1.0), axis=1),
        creep_utilisation=np.max(np.abs(y_force) / np.maximum(mu * normal, 1.0), axis=1),
        contact_force_ratio=q_force.sum(axis=1) / model.params.axle_load_n,
        critical_speed_m_s=linear_critical_speed(model),
    )
    return measured_record(scenario, states, vertical_states, rails, health, stopped)
