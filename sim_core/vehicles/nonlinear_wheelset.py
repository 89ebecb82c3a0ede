"""The nonlinear single wheelset as a vehicle of a run (``vehicle_model: nonlinear_wheelset``).

The compiled nonlinear wheelset (sim_core/nonlinear_wheelset_fast.py) runs over the track; its
lateral displacement and yaw become the run's states. Its parameters are the leading wheelset of a
half car (:meth:`~sim_core.nonlinear_wheelset.NonlinearWheelsetParams.from_half_car`) on the half
car's contact. Vertical motion follows the contact quasi-statically, so the vertical states are
zero. The estimators' model is the half car's equivalent linear wheelset (with the model errors)
and the contact's conicity curve: the frame is held on the centreline.
"""

from dataclasses import dataclass
from typing import Any

import numpy as np

from sim_core.half_car import HalfCarParams
from sim_core.nonlinear_wheelset import NonlinearWheelset, NonlinearWheelsetParams, wheel_loads
from sim_core.run import RunParams, RunRecord, VehicleHealth
from sim_core.sensor import AxleSensor
from sim_core.vehicles.half_car import half_car_linearisation, with_model_error
from sim_core.vehicles.model import CriticalSpeeds, ModelError, WheelsetLinearisation
from sim_core.vehicles.rail_vehicle import grid, measured_record, rail_contact, record_length

__all__ = ['NonlinearWheelsetVehicle']


@dataclass(frozen=True, slots=True)
class NonlinearWheelsetVehicle:
    """The leading wheelset of the half car ``params`` on ``contact_table`` ('': S1002)."""

    params: HalfCarParams
    contact_table: str

    @property
    def model(self) -> NonlinearWheelset:
        return NonlinearWheelset(
            params=NonlinearWheelsetParams.from_half_car(self.params),
            contact=rail_contact(self.params, self.contact_table),
        )

    def simulate(self, run: RunParams, track: Any, sensor: AxleSensor) -> RunRecord:
        from sim_core.nonlinear_wheelset_fast import simulate_fast  # numba when it is needed

        model = self.model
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
            critical_speed_m_s=self.critical_speeds().linear_m_s,
            nadal_limit=model.nadal_limit,
        )
        extra = None
        if sensor.extra_sensors:
            # no frame (held on the centreline); ÿ = (Y_right - Y_left - k_y y - c_y ẏ)/m
            p = model.params
            force = (
                y_force[:, 1]
                - y_force[:, 0]
                - p.lateral_stiffness_n_per_m * states[:, 0]
                - p.lateral_damping_n_s_per_m * states[:, 2]
            )
            extra = np.column_stack([np.full(n, np.nan), force / p.mass_kg])
        return measured_record(run, sensor, states, vertical_states, rails, health, stopped, extra)

    def critical_speeds(self) -> CriticalSpeeds:
        from sim_core.nonlinear_wheelset_stability import linear_critical_speed

        return CriticalSpeeds(linear_critical_speed(self.model))

    def estimator_vehicle(self, error: ModelError) -> WheelsetLinearisation:
        half_car = half_car_linearisation(
            with_model_error(self.params, error), error.contact_table or self.contact_table
        )
        return WheelsetLinearisation(half_car.equivalent_wheelset, half_car.conicity_curve)
