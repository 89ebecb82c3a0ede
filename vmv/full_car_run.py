"""The full car as the vehicle of a pipeline run (``vehicle_model: full_car``).

DYTSI's full car (sim_core/full_car.py: car body, two Cooperrider bogies, four wheelsets; section
``full_car``) runs compiled over the scenario's track on the contact of ``half_car_contact_table``
(a RSGEO file, or S1002 on 60E1 at 1:40). The axle sensor sits on wheelset
``full_car.measuring_wheelset`` (1 … 4, leading first): the run is placed so that this wheelset
is at s on the scenario's grid, and its lateral displacement, yaw and vertical displacement
become the run's states; health comes from its wheels. As the half car, the full car has no
vertical track input (a level is refused) and a run that derails, climbs or lifts a wheel is
published up to the event.
"""

import dataclasses
import math
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from sim_core import RunRecord
from sim_core.contact_geometry import build_contact_geometry
from sim_core.contact_table import load_rsgeo_table
from sim_core.full_car import STATE_NAMES, FullCarModel, FullCarParams, static_equilibrium
from sim_core.full_car_fast import simulate_fast
from sim_core.half_car import RailTrack, contact_from_geometry, contact_from_rsgeo
from sim_core.profiles import rail_60e1, wheel_s1002
from sim_core.stability import linear_critical_speed
from sim_core.track import RailGeometry
from vmv.half_car_run import (
    grid,
    lateral_track,
    measured_record,
    record_length,
    wheelset_health,
)

__all__ = ['full_car_critical_speed_m_s', 'full_car_model', 'simulate_full_car']

_LATERAL = [k for k, name in enumerate(STATE_NAMES) if name.endswith('/lateral')]


def _columns(wheelset: int) -> list[int]:
    """State indices of the measuring wheelset: y, ψ, ẏ, ψ̇ (the sensor's) and z, ż."""
    names = ('lateral', 'yaw', 'lateral_rate', 'yaw_rate', 'vertical', 'vertical_rate')
    return [STATE_NAMES.index(f'wheelset_{wheelset}/{name}') for name in names]


def full_car_model(scenario: 'Scenario') -> FullCarModel:  # type: ignore[name-defined]  # noqa: F821
    """The full car of the scenario on its contact (a RSGEO table file, or S1002 on 60E1 1:40)."""
    return _model(_vehicle(scenario.full_car), scenario.half_car_contact_table)


def _vehicle(params: FullCarParams) -> FullCarParams:
    """The parameters without the sensor's place (one cached model for every wheelset)."""
    return dataclasses.replace(params, measuring_wheelset=1)


@lru_cache(maxsize=8)
def _model(params: FullCarParams, table: str) -> FullCarModel:
    # cached: a study runs the same vehicle in every task of a worker process
    if table:
        contact = contact_from_rsgeo(load_rsgeo_table(table))
    else:
        geometry = build_contact_geometry(wheel_s1002(), rail_60e1())
        contact = contact_from_geometry(geometry, params.half_car_params)
    return FullCarModel.build(params, contact)


def full_car_critical_speed_m_s(scenario: 'Scenario') -> float:  # type: ignore[name-defined]  # noqa: F821
    """Linear (Hopf) critical speed of the scenario's full car [m/s]; inf if none below 250."""
    return _critical_speed_m_s(_vehicle(scenario.full_car), scenario.half_car_contact_table)


@lru_cache(maxsize=8)
def _critical_speed_m_s(params: FullCarParams, table: str) -> float:
    critical, _, _, _ = linear_critical_speed(_model(params, table), np.linspace(10.0, 250.0, 25))
    return math.inf if critical is None else float(critical)


class _Ahead:
    """A track seen ``offset_m`` ahead: the full car's leading wheelset at s meets track(s + d)."""

    def __init__(self, track: RailTrack, offset_m: float) -> None:
        self.track, self.offset_m = track, offset_m

    def sample(self, s_m: NDArray[np.float64]) -> RailGeometry:
        return self.track.sample(np.asarray(s_m + self.offset_m, dtype=np.float64))


def simulate_full_car(scenario: 'Scenario') -> RunRecord:  # type: ignore[name-defined]  # noqa: F821
    """Run the full car over the scenario's track; the sensor on its measuring wheelset."""
    track = lateral_track(scenario)
    run = scenario.run
    model = full_car_model(scenario)
    wheelset = scenario.full_car.measuring_wheelset
    offset = model.wheelset_offsets_m[wheelset - 1]
    x0 = static_equilibrium(model, run.speed_m_s)
    x0[_LATERAL] += run.initial_lateral_m  # every body: the suspension stays unstrained
    n = run.samples
    step_m = run.speed_m_s * run.period_ns * 1e-9
    result = simulate_fast(
        model, _Ahead(track, offset), speed_m_s=run.speed_m_s, distance_m=(n - 1) * step_m,
        x0=x0, spacing_m=step_m,
    )  # fmt: skip
    n, stopped = record_length(result, n, 'full car')
    columns = _columns(wheelset)
    rows = result.states[:n]
    states, vertical_states = rows[:, columns[:4]], rows[:, columns[4:]]
    rails = track.sample(grid(run, n)[1])
    assert result.loads is not None  # the compiled run evaluates them at every row
    health = wheelset_health(
        run, rails, states, result.loads[:n, wheelset - 1],
        scenario.full_car.friction_coefficient, full_car_critical_speed_m_s(scenario),
    )  # fmt: skip
    return measured_record(scenario, states, vertical_states, rails, health, stopped)
