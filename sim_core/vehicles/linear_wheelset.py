"""The linear wheelset as a vehicle of a run (``vehicle_model: linear_wheelset``).

The linear wheelset (sim_core/wheelset/linear.py) runs laterally over the alignment and the
vertical wheelset (sim_core/wheelset/vertical.py) over the level; it starts centred. The
estimators' model is the wheelset itself with the model errors (its mass, its primary stiffnesses
and its friction coefficient; a conical wheel has no contact table to differ).
"""

from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import Any

from sim_core.run import RunParams, RunRecord, simulate_run, simulate_run_chunks
from sim_core.sensor import AxleSensor
from sim_core.vehicles.model import CriticalSpeeds, ModelError, WheelsetLinearisation
from sim_core.wheelset.linear import LinearWheelset
from sim_core.wheelset.vertical import VerticalWheelset

__all__ = ['LinearWheelsetVehicle']


@dataclass(frozen=True, slots=True)
class LinearWheelsetVehicle:
    """The lateral wheelset ``wheelset`` and the vertical one ``vertical``."""

    wheelset: LinearWheelset
    vertical: VerticalWheelset

    def simulate(self, run: RunParams, track: Any, sensor: AxleSensor) -> RunRecord:
        return simulate_run(run, track, self.wheelset, sensor, self.vertical)

    def simulate_chunks(
        self, run: RunParams, track: Any, sensor: AxleSensor, chunk_samples: int
    ) -> Iterator[RunRecord]:
        return simulate_run_chunks(run, track, self.wheelset, sensor, self.vertical, chunk_samples)

    def critical_speeds(self) -> CriticalSpeeds:
        return CriticalSpeeds(self.wheelset.critical_speed_m_s())

    def estimator_vehicle(self, error: ModelError) -> WheelsetLinearisation:
        w = self.wheelset
        stiffness = 1.0 + error.stiffness
        return WheelsetLinearisation(
            replace(
                w,
                mass_kg=w.mass_kg * (1.0 + error.mass),
                lateral_stiffness_n_per_m=w.lateral_stiffness_n_per_m * stiffness,
                yaw_stiffness_n_m_per_rad=w.yaw_stiffness_n_m_per_rad * stiffness,
                friction_coefficient=w.friction_coefficient * (1.0 + error.friction),
            )
        )
