"""What the nonlinear vehicles on a contact table share as vehicles of a run.

The half car, the full car and the nonlinear wheelset run over a lateral track (they have no
vertical track input, so a longitudinal level is refused), on the contact of a RSGEO table file or
S1002 on 60E1 at 1:40; a run that derails, climbs or lifts a wheel is published up to the event.
Their measuring wheelset's states become the run record on the scenario's sample grid, with the
sensor applied and the health of the measuring wheelset's wheels. The extra sensors' true values
come from the state at each sample: the frame's yaw rate is a state, the wheelset's lateral
acceleration its equation of motion evaluated there (:func:`body_acceleration`).
"""

from functools import lru_cache
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from sim_core.contact.geometry import build_contact_geometry
from sim_core.contact.profiles import rail_60e1, wheel_s1002
from sim_core.contact.table import load_rsgeo_table
from sim_core.errors import SimulationError
from sim_core.half_car import (
    HalfCarContact,
    HalfCarParams,
    contact_from_geometry,
    contact_from_rsgeo,
)
from sim_core.run import RunParams, RunRecord, VehicleHealth
from sim_core.sensor import AxleSensor
from sim_core.track.sinusoidal import RailGeometry

__all__ = [
    'SimulatedRun',
    'body_acceleration',
    'check_contact_table',
    'check_gauge_clearance',
    'check_lateral_track',
    'grid',
    'measured_record',
    'rail_contact',
    'record_length',
    'wheelset_health',
]


class SimulatedRun(Protocol):
    """The result of a compiled run: rows on the grid up to an event."""

    @property
    def completed(self) -> bool: ...

    @property
    def message(self) -> str: ...

    @property
    def s_m(self) -> NDArray[np.float64]: ...


def rail_contact(params: HalfCarParams, table: str) -> HalfCarContact:
    """The contact of a RSGEO table file, or S1002 on 60E1 at 1:40 ('': the project profiles)."""
    return _table_contact(table) if table else _profile_contact(params)


# cached: a study runs the same vehicles in every task of a worker process
@lru_cache(maxsize=8)
def _table_contact(table: str) -> HalfCarContact:
    return contact_from_rsgeo(load_rsgeo_table(table))


@lru_cache(maxsize=8)
def _profile_contact(params: HalfCarParams) -> HalfCarContact:
    return contact_from_geometry(build_contact_geometry(wheel_s1002(), rail_60e1()), params)


def check_contact_table(key: str, table: str) -> None:
    """Refuse a contact table file that cannot be read, before anything runs."""
    if table and not Path(table).is_file():
        raise ValueError(f'{key}: no contact table file {table!r}')


def check_gauge_clearance(track: Any, params: HalfCarParams, table: str) -> None:
    """Refuse a gauge variation whose half exceeds the contact's flange clearance: the wheelset
    could not fit between the rails (both flanges at once), which no contact table holds."""
    contact = rail_contact(params, table)
    clearance = min(contact.climb_left_m, -contact.climb_right_m)
    if 0.5 * track.gauge_amplitude_m >= clearance:
        raise ValueError(
            f'track.gauge_amplitude_m = {track.gauge_amplitude_m!r}: half of it must stay below '
            f'the flange clearance {clearance:.4g} m of the contact table'
        )


def check_lateral_track(vehicle: str, run: RunParams, track: Any, sinusoidal: Any) -> None:
    """Refuse a track with a longitudinal level: ``vehicle`` has no vertical track input.

    ``sinusoidal`` is the scenario's sinusoidal track section when the track is that one (its
    level key is named in the message), else None.
    """
    if sinusoidal is not None and sinusoidal.level_amplitude_m > 0:
        raise ValueError(
            f'track.level_amplitude_m must be 0 with vehicle_model {vehicle} (it has no vertical '
            f'track input), got {sinusoidal.level_amplitude_m!r}'
        )
    if np.any(track.level_m(grid(run, run.samples)[1]) != 0.0):
        raise ValueError(
            f'the track has a longitudinal level, and vehicle_model {vehicle} has no vertical '
            'track input: set random_track.level_scale to 0'
        )


def record_length(result: SimulatedRun, samples: int, vehicle: str) -> tuple[int, str]:
    """Samples to publish of a run and why it stopped early ('' if it did not).

    A run stopped by an event (flange climb, wheel lift, derailment, a non-finite state) is
    published up to the event; one with fewer than 2 samples cannot be, and is refused.
    """
    if result.completed and result.s_m.size >= samples:
        return samples, ''
    if result.completed or result.s_m.size < 2:
        raise SimulationError(f'{vehicle}: {result.message}')
    return min(result.s_m.size, samples), f'{vehicle}: {result.message}'


def grid(run: RunParams, samples: int) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Stamps [ns] and distances [m] of the first ``samples`` samples of the run's grid."""
    stamps_ns = np.arange(samples, dtype=np.int64) * run.period_ns
    return stamps_ns, np.asarray(run.speed_m_s * stamps_ns * 1e-9, dtype=np.float64)


def measured_record(
    run: RunParams,
    sensor: AxleSensor,
    states: NDArray[np.float64],
    vertical_states: NDArray[np.float64],
    rails: RailGeometry,
    health: VehicleHealth,
    stopped: str,
    extra_states: NDArray[np.float64] | None = None,
) -> RunRecord:
    """The run record of a measuring wheelset: the sensor applied to its states on the first
    ``len(states)`` samples of the run's grid; ``extra_states`` (n, 2) the true values of the
    extra sensors (needed when the sensor has one enabled)."""
    stamps_ns, s_m = grid(run, states.shape[0])
    extra_measured = None
    if sensor.extra_sensors:
        if extra_states is None:
            raise SimulationError('the vehicle gives no values for the extra sensors')
        extra_measured = sensor.measure_extra(extra_states)
    else:
        extra_states = None
    measured, vertical_measured = sensor.measure(
        states, vertical_states, step_s=run.period_ns * 1e-9
    )
    measured_s_m, measured_speed_m_s = sensor.odometry(s_m, run.speed_m_s)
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
        extra_states=extra_states,
        extra_measured=extra_measured,
        stopped=stopped,
    )


class MultibodyModel(Protocol):
    """A vehicle M q̈ = Q0 - K q - C q̇ + contact forces (the half car's, the full car's)."""

    @property
    def mass(self) -> NDArray[np.float64]: ...

    @property
    def stiffness(self) -> NDArray[np.float64]: ...

    @property
    def damping(self) -> NDArray[np.float64]: ...

    @property
    def static_load(self) -> NDArray[np.float64]: ...


def body_acceleration(
    model: MultibodyModel, rows: NDArray[np.float64], dof: int, loads: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Lateral acceleration q̈_dof (n,) [m/s²] of a wheelset at the state rows (n, states): its
    row of the equations of motion, the suspension (Q0 - K q - C q̇) plus the lateral contact
    forces of its wheels, from ``loads`` (n, wheel (left, right), [Y, Q, N]) with Y the rail's
    lateral force toward the track centre (:func:`sim_core.half_car.reference_rhs`'s
    convention: the wheelset's lateral force is Y_right - Y_left)."""
    n_dof = model.mass.size
    q, rates = rows[:, :n_dof], rows[:, n_dof : 2 * n_dof]
    force = (
        model.static_load[dof]
        - q @ model.stiffness[dof]
        - rates @ model.damping[dof]
        + loads[:, 1, 0]
        - loads[:, 0, 0]
    )
    return np.asarray(force / model.mass[dof], dtype=np.float64)


def wheelset_health(
    run: RunParams,
    rails: RailGeometry,
    states: NDArray[np.float64],
    loads: NDArray[np.float64],
    friction_coefficient: float,
    critical_speed_m_s: float,
    nadal_limit: float,
) -> VehicleHealth:
    """Health of the measured wheelset from its states (n, 4) and wheel loads (n, wheel,
    [Y, Q, N]): flange gap, Nadal quotient, creep utilisation, wheel-load ratio; the vehicle's
    critical speed and Nadal limit."""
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
        nadal_limit=nadal_limit,
    )
