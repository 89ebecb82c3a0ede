"""The full car as a vehicle of a run (``vehicle_model: full_car``).

DYTSI's full car (sim_core/full_car.py: car body, two Cooperrider bogies, four wheelsets) runs
compiled over the track on the contact of a RSGEO table (or S1002 on 60E1 at 1:40). The axle sensor
sits on wheelset ``measuring_wheelset`` (1 … 4, leading first): the run is placed so that this
wheelset is at s on the grid, and its lateral displacement, yaw and vertical displacement become
the run's states; health comes from its wheels. The estimators' model is the half car that
corresponds to the full car (:attr:`~sim_core.full_car.FullCarParams.half_car_params`: the
measuring wheelset's bogie under half the car body) on the same contact — a reduced model of the
full car (the other bogie and the car body's yaw are missing), not the vehicle itself.
"""

import dataclasses
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim_core.full_car import STATE_NAMES, FullCarModel, FullCarParams, static_equilibrium
from sim_core.half_car import HalfCarRun
from sim_core.run import RunParams, RunRecord
from sim_core.sensor import AxleSensor
from sim_core.track.sinusoidal import RailGeometry
from sim_core.vehicles.half_car import (
    HalfCarLinearisation,
    half_car_linearisation,
    hopf_speed_m_s,
    with_model_error,
)
from sim_core.vehicles.model import CriticalSpeeds, ModelError
from sim_core.vehicles.rail_vehicle import (
    body_acceleration,
    grid,
    measured_record,
    rail_contact,
    record_length,
    wheelset_health,
)

__all__ = ['FullCarVehicle', 'full_car_model']

_LATERAL = [k for k, name in enumerate(STATE_NAMES) if name.endswith('/lateral')]


def _columns(wheelset: int) -> list[int]:
    """State indices of the measuring wheelset: y, ψ, ẏ, ψ̇ (the sensor's) and z, ż."""
    names = ('lateral', 'yaw', 'lateral_rate', 'yaw_rate', 'vertical', 'vertical_rate')
    return [STATE_NAMES.index(f'wheelset_{wheelset}/{name}') for name in names]


def _vehicle(params: FullCarParams) -> FullCarParams:
    """The parameters without the sensor's place (one cached model for every wheelset)."""
    return dataclasses.replace(params, measuring_wheelset=1)


def full_car_model(params: FullCarParams, table: str) -> FullCarModel:
    """The full car on a RSGEO table file's contact ('': S1002 on 60E1 at 1:40)."""
    return _model(_vehicle(params), table)


@lru_cache(maxsize=8)
def _model(params: FullCarParams, table: str) -> FullCarModel:
    # cached: a study runs the same vehicle in every task of a worker process
    return FullCarModel.build(params, rail_contact(params.half_car_params, table))


@lru_cache(maxsize=8)
def _critical_speed_m_s(params: FullCarParams, table: str) -> float:
    return hopf_speed_m_s(_model(params, table))


class _Ahead:
    """A track seen ``offset_m`` ahead: the full car's leading wheelset at s meets track(s + d)."""

    def __init__(self, track: Any, offset_m: float) -> None:
        self.track, self.offset_m = track, offset_m

    def sample(self, s_m: NDArray[np.float64]) -> RailGeometry:
        sampled: RailGeometry = self.track.sample(
            np.asarray(s_m + self.offset_m, dtype=np.float64)
        )
        return sampled


@dataclass(frozen=True, slots=True)
class FullCarVehicle:
    """The full car ``params`` on the contact of ``contact_table`` ('': S1002 on 60E1)."""

    params: FullCarParams
    contact_table: str

    @property
    def model(self) -> FullCarModel:
        return full_car_model(self.params, self.contact_table)

    def compiled_run(self, run: RunParams, track: Any) -> HalfCarRun:
        """The compiled run over the run's grid, the measuring wheelset at s, from the static
        equilibrium with every body displaced by ``run.initial_lateral_m``."""
        from sim_core.full_car_fast import simulate_fast  # numba only when it is needed

        model = self.model
        offset = model.wheelset_offsets_m[self.params.measuring_wheelset - 1]
        x0 = static_equilibrium(model, run.speed_m_s)
        x0[_LATERAL] += run.initial_lateral_m  # the suspension stays unstrained
        step_m = run.speed_m_s * run.period_ns * 1e-9
        return simulate_fast(
            model, _Ahead(track, offset), speed_m_s=run.speed_m_s,
            distance_m=(run.samples - 1) * step_m, x0=x0, spacing_m=step_m,
        )  # fmt: skip

    def simulate(self, run: RunParams, track: Any, sensor: AxleSensor) -> RunRecord:
        wheelset = self.params.measuring_wheelset
        result = self.compiled_run(run, track)
        n, stopped = record_length(result, run.samples, 'full car')
        columns = _columns(wheelset)
        rows = result.states[:n]
        states, vertical_states = rows[:, columns[:4]], rows[:, columns[4:]]
        rails = track.sample(grid(run, n)[1])
        assert result.loads is not None  # the compiled run evaluates them at every row
        health = wheelset_health(
            run, rails, states, result.loads[:n, wheelset - 1],
            self.params.friction_coefficient, self.critical_speeds().linear_m_s,
            self.model.contact.nadal_limit(self.params.friction_coefficient),
        )  # fmt: skip
        extra = None
        if sensor.extra_sensors:
            # the gyro on the frame of the measuring wheelset's bogie (wheelsets 1, 2: frame 1)
            frame = STATE_NAMES.index(f'frame_{(wheelset + 1) // 2}/yaw_rate')
            acceleration = body_acceleration(
                self.model, rows, columns[0], result.loads[:n, wheelset - 1]
            )
            extra = np.column_stack([rows[:, frame], acceleration])
        return measured_record(run, sensor, states, vertical_states, rails, health, stopped, extra)

    def critical_speeds(self) -> CriticalSpeeds:
        return CriticalSpeeds(_critical_speed_m_s(_vehicle(self.params), self.contact_table))

    def estimator_vehicle(self, error: ModelError) -> HalfCarLinearisation:
        return half_car_linearisation(
            with_model_error(self.params.half_car_params, error),
            error.contact_table or self.contact_table,
        )
