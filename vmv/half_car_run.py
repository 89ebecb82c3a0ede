"""The half car of seed 002 as the vehicle of a pipeline run (``vehicle_model: half_car``).

The compiled half car (sim_core/half_car_fast.py) runs over the scenario's track; the leading
wheelset's lateral displacement, yaw and vertical displacement become the run's states on the
sample grid, so the simulator node, the offline pipeline and every report work unchanged. The
half car has no vertical track input, so a longitudinal level is refused; a run that derails,
climbs or lifts a wheel is published up to the event, and its record says where and why.
"""

import math
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim_core import RunRecord, VehicleHealth
from sim_core.contact_geometry import build_contact_geometry
from sim_core.contact_table import load_rsgeo_table
from sim_core.errors import SimulationError
from sim_core.half_car import (
    STATE_NAMES,
    HalfCarModel,
    HalfCarParams,
    HalfCarRun,
    contact_from_geometry,
    contact_from_rsgeo,
    static_equilibrium,
)
from sim_core.half_car_fast import simulate_fast
from sim_core.profiles import rail_60e1, wheel_s1002
from sim_core.stability import linear_critical_speed
from sim_core.track import RailGeometry
from vmv.errors import ScenarioError

__all__ = [
    'grid',
    'half_car_critical_speed_m_s',
    'half_car_model',
    'lateral_track',
    'measured_record',
    'record_length',
    'simulate_half_car',
    'wheelset_health',
]

_COLUMNS = [
    STATE_NAMES.index(name)
    for name in (
        'wheelset_1/lateral',
        'wheelset_1/yaw',
        'wheelset_1/lateral_rate',
        'wheelset_1/yaw_rate',
        'wheelset_1/vertical',
        'wheelset_1/vertical_rate',
    )
]


_LATERAL = [
    STATE_NAMES.index(f'{body}/lateral') for body in ('wheelset_1', 'wheelset_2', 'frame', 'car')
]


def half_car_model(scenario: 'Scenario') -> HalfCarModel:  # type: ignore[name-defined]  # noqa: F821
    """The half car of the scenario on its contact (a RSGEO table file, or S1002 on 60E1 1:40)."""
    return _model(scenario.half_car, scenario.half_car_contact_table)


@lru_cache(maxsize=8)
def _model(params: HalfCarParams, table: str) -> HalfCarModel:
    # cached: a study runs the same vehicle in every task of a worker process
    if table:
        contact = contact_from_rsgeo(load_rsgeo_table(table))
    else:
        contact = contact_from_geometry(build_contact_geometry(wheel_s1002(), rail_60e1()), params)
    return HalfCarModel.build(params, contact)


def half_car_critical_speed_m_s(scenario: 'Scenario') -> float:  # type: ignore[name-defined]  # noqa: F821
    """Linear (Hopf) critical speed of the scenario's half car [m/s]; inf if none below 250."""
    return _critical_speed_m_s(scenario.half_car, scenario.half_car_contact_table)


@lru_cache(maxsize=8)
def _critical_speed_m_s(params: HalfCarParams, table: str) -> float:
    critical, _, _, _ = linear_critical_speed(_model(params, table), np.linspace(10.0, 250.0, 25))
    return math.inf if critical is None else float(critical)


def lateral_track(scenario: 'Scenario') -> Any:  # type: ignore[name-defined]  # noqa: F821
    """The scenario's track for a vehicle without vertical track input (a level is refused)."""
    if scenario.track_model == 'sinusoidal' and scenario.track.level_amplitude_m > 0:
        raise ScenarioError(
            f'track.level_amplitude_m must be 0 with vehicle_model {scenario.vehicle_model} (it '
            f'has no vertical track input), got {scenario.track.level_amplitude_m!r}'
        )
    track = scenario.track_input()
    if np.any(track.level_m(grid(scenario.run, scenario.run.samples)[1]) != 0.0):
        raise ScenarioError(
            f'the track has a longitudinal level, and vehicle_model {scenario.vehicle_model} '
            'has no vertical track input: set random_track.level_scale to 0'
        )
    return track


def record_length(result: HalfCarRun, samples: int, vehicle: str) -> tuple[int, str]:
    """Samples to publish of a run and why it stopped early ('' if it did not).

    A run stopped by an event (flange climb, wheel lift, derailment, a non-finite state) is
    published up to the event; one with fewer than 2 samples cannot be, and is refused.
    """
    if result.completed and result.s_m.size >= samples:
        return samples, ''
    if result.completed or result.s_m.size < 2:
        raise SimulationError(f'{vehicle}: {result.message}')
    return min(result.s_m.size, samples), f'{vehicle}: {result.message}'


def grid(run: Any, samples: int) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Stamps [ns] and distances [m] of the first ``samples`` samples of the run's grid."""
    stamps_ns = np.arange(samples, dtype=np.int64) * run.period_ns
    return stamps_ns, np.asarray(run.speed_m_s * stamps_ns * 1e-9, dtype=np.float64)


def measured_record(
    scenario: 'Scenario',  # type: ignore[name-defined]  # noqa: F821
    states: NDArray[np.float64],
    vertical_states: NDArray[np.float64],
    rails: RailGeometry,
    health: VehicleHealth,
    stopped: str,
) -> RunRecord:
    """The run record of a nonlinear vehicle's leading wheelset: the sensor applied to its
    states on the first ``len(states)`` samples of the scenario's grid."""
    run = scenario.run
    stamps_ns, s_m = grid(run, states.shape[0])
    measured, vertical_measured = scenario.sensor.measure(
        states, vertical_states, step_s=run.period_ns * 1e-9
    )
    measured_s_m, measured_speed_m_s = scenario.sensor.odometry(s_m, run.speed_m_s)
    return RunRecord(
        params=run,
        stamps_ns=stamps_ns,
        s_m=s_m,
        states=np.ascontiguousarray(states),
        measured=measured,
        vertical_states=np.ascontiguousarray(vertical_states),
        vertical_measured=vertical_measured,
        rails=rails,
        health=health,
        measured_s_m=measured_s_m,
        measured_speed_m_s=measured_speed_m_s,
        stopped=stopped,
    )


def simulate_half_car(scenario: 'Scenario') -> RunRecord:  # type: ignore[name-defined]  # noqa: F821
    """Run the half car over the scenario's track on the scenario's sample grid."""
    track = lateral_track(scenario)
    run = scenario.run
    model = half_car_model(scenario)
    x0 = static_equilibrium(model, run.speed_m_s)
    x0[_LATERAL] += run.initial_lateral_m  # every body: the suspension stays unstrained
    n = run.samples
    step_m = run.speed_m_s * run.period_ns * 1e-9
    result = simulate_fast(
        model, track, speed_m_s=run.speed_m_s, distance_m=(n - 1) * step_m, x0=x0, spacing_m=step_m
    )
    n, stopped = record_length(result, n, 'half car')
    rows = result.states[:n]
    states, vertical_states = rows[:, _COLUMNS[:4]], rows[:, _COLUMNS[4:]]
    rails = track.sample(grid(run, n)[1])
    assert result.loads is not None  # the compiled run evaluates them at every row
    health = wheelset_health(
        run, rails, states, result.loads[:n, 0], scenario.half_car.friction_coefficient,
        half_car_critical_speed_m_s(scenario),
    )  # fmt: skip
    return measured_record(scenario, states, vertical_states, rails, health, stopped)


def wheelset_health(
    run: Any,
    rails: RailGeometry,
    states: NDArray[np.float64],
    loads: NDArray[np.float64],
    friction_coefficient: float,
    critical_speed_m_s: float,
) -> VehicleHealth:
    """Health of the measured wheelset from its states (n, 4) and wheel loads (n, wheel,
    [Y, Q, N]): flange gap, Nadal quotient, creep utilisation, wheel-load ratio."""
    y_force, q_force, n_force = loads[..., 0], loads[..., 1], loads[..., 2]
    return VehicleHealth(
        flange_gap_m=run.flange_clearance_m
        + 0.5 * rails.gauge_m
        - np.abs(states[:, 0] - rails.alignment_m),
        derailment_quotient=np.max(np.abs(y_force) / np.maximum(q_force, 1.0), axis=1),
        creep_utilisation=np.max(
            np.abs(y_force) / np.maximum(friction_coefficient * n_force, 1.0), axis=1
        ),
        contact_force_ratio=q_force.sum(axis=1) / q_force[0].sum(),
        critical_speed_m_s=critical_speed_m_s,
    )
