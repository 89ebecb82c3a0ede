"""The half car of seed 002 as a vehicle of a run (``vehicle_model: half_car``).

The compiled half car (sim_core/half_car_fast.py) runs over the track from its static equilibrium
(every body displaced by ``run.initial_lateral_m``); the leading wheelset's lateral displacement,
yaw and vertical displacement become the run's states on the sample grid. The estimators' model is
the half car with the scenario's model errors: its linearisation about the centred equilibrium
(sim_core/half_car_linear.py), the equivalent linear wheelset at :data:`EQUIVALENT_AMPLITUDE_M`
and the contact's equivalent conicity curve.
"""

import math
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim_core.half_car import (
    STATE_NAMES,
    HalfCarModel,
    HalfCarParams,
    HalfCarRun,
    static_equilibrium,
)
from sim_core.half_car_linear import (
    TRACK_COMPONENTS,
    HalfCarResponse,
    equivalent_conicity_curve,
    equivalent_linear_wheelset,
    linearise_track_input,
)
from sim_core.linear_wheelset import LinearWheelset
from sim_core.run import RunParams, RunRecord
from sim_core.sensor import AxleSensor
from sim_core.stability import linear_critical_speed
from sim_core.vehicles.model import CriticalSpeeds, LinearTrackInput, ModelError
from sim_core.vehicles.rail_vehicle import (
    body_acceleration,
    grid,
    measured_record,
    rail_contact,
    record_length,
    wheelset_health,
)

__all__ = [
    'EQUIVALENT_AMPLITUDE_M',
    'HalfCarLinearisation',
    'HalfCarVehicle',
    'half_car_model',
    'hopf_speed_m_s',
    'with_model_error',
]

#: Amplitude of the wheelset relative to the rails at which the equivalent linear wheelset takes
#: the contact's conicity [m].
EQUIVALENT_AMPLITUDE_M = 1e-3
#: Speeds scanned for the Hopf point [m/s] (none below the last: inf).
_HOPF_SCAN_M_S = np.linspace(10.0, 250.0, 25)

_COLUMNS = [
    STATE_NAMES.index(f'wheelset_1/{name}')
    for name in ('lateral', 'yaw', 'lateral_rate', 'yaw_rate', 'vertical', 'vertical_rate')
]
_LATERAL = [
    STATE_NAMES.index(f'{body}/lateral') for body in ('wheelset_1', 'wheelset_2', 'frame', 'car')
]
_FRAME_YAW_RATE = STATE_NAMES.index('frame/yaw_rate')
_PRIMARY_STIFFNESSES = (
    'primary_lateral_stiffness_n_per_m',
    'primary_longitudinal_stiffness_n_per_m',
    'primary_vertical_stiffness_n_per_m',
)


@lru_cache(maxsize=8)
def half_car_model(params: HalfCarParams, table: str) -> HalfCarModel:
    """The half car on a RSGEO table file's contact ('': S1002 on 60E1 at 1:40)."""
    return HalfCarModel.build(params, rail_contact(params, table))


def hopf_speed_m_s(model: Any) -> float:
    """Linear (Hopf) critical speed of a half or full car [m/s]; inf if none below 250."""
    critical, _, _, _ = linear_critical_speed(model, _HOPF_SCAN_M_S)
    return math.inf if critical is None else float(critical)


@lru_cache(maxsize=8)
def _critical_speed_m_s(params: HalfCarParams, table: str) -> float:
    return hopf_speed_m_s(half_car_model(params, table))


def with_model_error(params: HalfCarParams, error: ModelError) -> HalfCarParams:
    """The half car's parameters as a model with ``error`` (stiffness, friction, mass) sees them."""
    stiffness = 1.0 + error.stiffness
    return replace(
        params,
        **{name: getattr(params, name) * stiffness for name in _PRIMARY_STIFFNESSES},
        friction_coefficient=params.friction_coefficient * (1.0 + error.friction),
        wheelset_mass_kg=params.wheelset_mass_kg * (1.0 + error.mass),
    )


@dataclass(frozen=True, slots=True, eq=False)
class HalfCarLinearisation:
    """The half car as the estimators see it (an :class:`~sim_core.vehicles.EstimatorVehicle`)."""

    model: HalfCarModel
    equivalent_wheelset: LinearWheelset
    conicity_curve: tuple[NDArray[np.float64], NDArray[np.float64]]

    @property
    def alignment_model(self) -> HalfCarResponse:
        return HalfCarResponse(model=self.model)

    def track_input(self, speed_m_s: float) -> LinearTrackInput:
        linear = linearise_track_input(self.model, speed_m_s)
        weights = np.array(TRACK_COMPONENTS['alignment'])
        return LinearTrackInput(
            state_matrix=linear.state_matrix,
            lead_input=linear.rail_input[:, :2] @ weights,
            trail_input=linear.rail_input[:, 2:] @ weights,
            trail_delay_m=linear.wheelbase_m,
            lateral_index=_COLUMNS[0],
            yaw_index=_COLUMNS[1],
            lateral_rate_index=_COLUMNS[2],
            frame_yaw_rate_index=_FRAME_YAW_RATE,
        )


@lru_cache(maxsize=8)
def half_car_linearisation(params: HalfCarParams, table: str) -> HalfCarLinearisation:
    """The linear descriptions of a half car (cached: every report of a study asks for them)."""
    model = half_car_model(params, table)
    return HalfCarLinearisation(
        model=model,
        equivalent_wheelset=equivalent_linear_wheelset(model, EQUIVALENT_AMPLITUDE_M),
        conicity_curve=equivalent_conicity_curve(model.contact),
    )


@dataclass(frozen=True, slots=True)
class HalfCarVehicle:
    """The half car ``params`` on the contact of ``contact_table`` ('': S1002 on 60E1)."""

    params: HalfCarParams
    contact_table: str

    @property
    def model(self) -> HalfCarModel:
        return half_car_model(self.params, self.contact_table)

    def compiled_run(self, run: RunParams, track: Any) -> HalfCarRun:
        """The compiled run over the run's grid from the static equilibrium, every body displaced
        by ``run.initial_lateral_m`` (the suspension stays unstrained)."""
        from sim_core.half_car_fast import simulate_fast  # numba only when it is needed

        model = self.model
        x0 = static_equilibrium(model, run.speed_m_s)
        x0[_LATERAL] += run.initial_lateral_m
        step_m = run.speed_m_s * run.period_ns * 1e-9
        return simulate_fast(
            model, track, speed_m_s=run.speed_m_s, distance_m=(run.samples - 1) * step_m, x0=x0,
            spacing_m=step_m,
        )  # fmt: skip

    def simulate(self, run: RunParams, track: Any, sensor: AxleSensor) -> RunRecord:
        result = self.compiled_run(run, track)
        n, stopped = record_length(result, run.samples, 'half car')
        rows = result.states[:n]
        states, vertical_states = rows[:, _COLUMNS[:4]], rows[:, _COLUMNS[4:]]
        rails = track.sample(grid(run, n)[1])
        assert result.loads is not None  # the compiled run evaluates them at every row
        health = wheelset_health(
            run, rails, states, result.loads[:n, 0], self.params.friction_coefficient,
            self.critical_speeds().linear_m_s, self.model.nadal_limit,
        )  # fmt: skip
        extra = None
        if sensor.extra_sensors:
            acceleration = body_acceleration(self.model, rows, _COLUMNS[0], result.loads[:n, 0])
            extra = np.column_stack([rows[:, _FRAME_YAW_RATE], acceleration])
        return measured_record(run, sensor, states, vertical_states, rails, health, stopped, extra)

    def critical_speeds(self) -> CriticalSpeeds:
        return CriticalSpeeds(_critical_speed_m_s(self.params, self.contact_table))

    def estimator_vehicle(self, error: ModelError) -> HalfCarLinearisation:
        return half_car_linearisation(
            with_model_error(self.params, error), error.contact_table or self.contact_table
        )
