"""What the simulator and estimator publish, as middleware-neutral records (bags/records.py).

The simulator node and the offline pipeline both call these, so a live run and an offline run
of the same scenario record the same content.
"""

import math
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from bags import (
    Joints,
    Odometry,
    Status,
    StatusLevel,
    clock_cdr_many,
    joints_cdr_many,
    odometry_cdr_many,
)
from sim_core import RunParams, RunRecord
from sim_core.sensor import EXTRA_SENSORS

__all__ = [
    'ESTIMATE_JOINTS',
    'EXTRA_JOINTS',
    'RECORDER_STATUS',
    'RUN_STATUS',
    'STEP_TOPICS',
    'TRACK_JOINTS',
    'WHEELSET_JOINTS',
    'RunProgress',
    'estimate_record',
    'estimator_status',
    'estimator_stopped',
    'health_statuses',
    'run_status',
    'step_messages',
    'step_records',
    'stop_status',
    'stopped_samples',
]

#: Joint names of the single instrumented wheelset (i = 1, the leading one).
WHEELSET_JOINTS = ('wheelset_1/lateral', 'wheelset_1/yaw', 'wheelset_1/vertical')
#: Joint names of the extra sensors (sim_core.sensor.EXTRA_SENSORS), published after
#: WHEELSET_JOINTS only when enabled: value in ``position`` (bogie_1/yaw_rate [rad/s], the frame of
#: the instrumented axle's bogie; wheelset_1/lateral_acceleration [m/s²]), ``velocity`` NaN.
EXTRA_JOINTS = dict(
    zip(EXTRA_SENSORS, ('bogie_1/yaw_rate', 'wheelset_1/lateral_acceleration'), strict=True)
)
TRACK_JOINTS = ('alignment', 'gauge', 'left', 'right', 'level')
ESTIMATE_JOINTS = ('alignment', 'gauge', 'level')
#: Topics of one simulation step, in publishing order (/clock first).
STEP_TOPICS = (
    '/clock',
    '/vehicle/measurement',
    '/vehicle/odometry',
    '/vehicle/state',
    '/track/truth',
)


def _extra_columns(
    record: RunRecord,
) -> tuple[tuple[str, ...], NDArray[np.float64], NDArray[np.float64]]:
    """Joint names of the record's extra sensors, their measured and true values (n, k)."""
    sensors = record.extra_sensors
    columns = [EXTRA_SENSORS.index(n) for n in sensors]
    empty = np.empty((record.samples, 0))
    measured = empty if record.extra_measured is None else record.extra_measured[:, columns]
    true = empty if record.extra_states is None else record.extra_states[:, columns]
    return tuple(EXTRA_JOINTS[n] for n in sensors), measured, true


def step_records(record: RunRecord, k: int) -> tuple[Joints, Odometry, Joints, Joints]:
    """Measurement, odometry, state and track truth of sample ``k`` (all with stamp t_k)."""
    stamp = int(record.stamps_ns[k])
    measured, state = record.measured[k], record.states[k]
    vertical, vertical_state = record.vertical_measured[k], record.vertical_states[k]
    rails = record.rails
    extra_names, extra_measured, extra_states = _extra_columns(record)
    extra, extra_true = extra_measured[k].tolist(), extra_states[k].tolist()
    unknown = (math.nan,) * len(extra_names)
    measurement = Joints(
        stamp_ns=stamp,
        names=WHEELSET_JOINTS + extra_names,
        positions=(float(measured[0]), float(measured[1]), float(vertical[0]), *extra),
        velocities=(float(measured[2]), float(measured[3]), float(vertical[1]), *unknown),
    )
    # what the odometry measures (scale error, drift, noise); truth stays on the true s
    speed = record.measured_speed_m_s
    odometry = Odometry(
        stamp_ns=stamp,
        s_m=float(record.odometry_s_m[k]),
        speed_m_s=record.params.speed_m_s if speed is None else float(speed[k]),
    )
    vehicle_state = Joints(
        stamp_ns=stamp,
        names=WHEELSET_JOINTS + extra_names,
        positions=(float(state[0]), float(state[1]), float(vertical_state[0]), *extra_true),
        velocities=(float(state[2]), float(state[3]), float(vertical_state[1]), *unknown),
    )
    truth = Joints(
        stamp_ns=stamp,
        names=TRACK_JOINTS,
        positions=(
            float(rails.alignment_m[k]),
            float(rails.gauge_m[k]),
            float(rails.left_m[k]),
            float(rails.right_m[k]),
            float(rails.level_m[k]),
        ),
    )
    return measurement, odometry, vehicle_state, truth


def step_messages(record: RunRecord) -> tuple[list[bytes], ...]:
    """The CDR messages of every step of ``record``, one list per topic of :data:`STEP_TOPICS`
    (clock, measurement, odometry, state, truth), each message the bytes :func:`step_records`
    encodes to, built for the whole record at once."""
    stamps, rails = record.stamps_ns, record.rails
    measured, vertical = record.measured, record.vertical_measured
    states, heave = record.states, record.vertical_states
    speed = record.measured_speed_m_s
    names, extra, extra_true = _extra_columns(record)
    unknown = np.full((stamps.size, len(names)), np.nan)
    return (
        clock_cdr_many(stamps),
        joints_cdr_many(
            stamps,
            WHEELSET_JOINTS + names,
            np.column_stack([measured[:, 0], measured[:, 1], vertical[:, 0], extra]),
            np.column_stack([measured[:, 2], measured[:, 3], vertical[:, 1], unknown]),
        ),
        odometry_cdr_many(
            stamps,
            record.odometry_s_m,
            np.full(stamps.size, record.params.speed_m_s) if speed is None else speed,
        ),
        joints_cdr_many(
            stamps,
            WHEELSET_JOINTS + names,
            np.column_stack([states[:, 0], states[:, 1], heave[:, 0], extra_true]),
            np.column_stack([states[:, 2], states[:, 3], heave[:, 1], unknown]),
        ),
        joints_cdr_many(
            stamps,
            TRACK_JOINTS,
            np.column_stack(
                [rails.alignment_m, rails.gauge_m, rails.left_m, rails.right_m, rails.level_m]
            ),
        ),
    )


def estimate_record(estimate: Any) -> Joints:
    """The ``track/estimate`` message of one estimate; NaN gauge means 'not observable'.

    ``estimate`` is a TrackEstimate or, for methods with an uncertainty, any record that also
    has ``alignment_std_m`` (then ``alignment_std`` and ``gauge_std`` are published too).
    """
    names: tuple[str, ...] = ESTIMATE_JOINTS
    positions: tuple[float, ...] = (estimate.alignment_m, estimate.gauge_m, estimate.level_m)
    std = getattr(estimate, 'alignment_std_m', None)
    if std is not None:
        names = (*names, 'alignment_std', 'gauge_std')
        positions = (*positions, std, getattr(estimate, 'gauge_std_m', math.nan))
    return Joints(stamp_ns=estimate.stamp_ns, names=names, positions=positions)


def health_statuses(record: RunRecord, first: int, last: int) -> list[Status]:
    """Simulator diagnostics over samples first…last-1: flange contact, Y/Q, creep, hunting."""
    health = record.health
    window = slice(first, last)
    gap = float(health.flange_gap_m[window].min())
    yq, limit = float(health.derailment_quotient[window].max()), health.nadal_limit
    creep = float(health.creep_utilisation[window].max())
    unloading = float(health.contact_force_ratio[window].min())
    speed, critical = record.params.speed_m_s, health.critical_speed_m_s
    return [
        Status(
            name='vmv/simulator/vehicle/state/flange_contact',
            level=StatusLevel.WARN if gap <= 0 else StatusLevel.OK,
            message='flange contact' if gap <= 0 else 'tread contact only',
            values={'min_flange_gap_m': f'{gap:.6g}'},
        ),
        Status(
            name='vmv/simulator/vehicle/state/derailment_quotient',
            level=StatusLevel.ERROR if yq > limit else StatusLevel.OK,
            message=f"max Y/Q {yq:.3f} (the vehicle's Nadal limit {limit:.3f})",
            values={'max_y_over_q': f'{yq:.6g}'},
        ),
        Status(
            name='vmv/simulator/vehicle/state/creep_saturation',
            level=StatusLevel.WARN if creep > 1.0 else StatusLevel.OK,
            message='linear creep exceeds the friction limit: model not valid'
            if creep > 1.0
            else 'creep forces within the friction limit',
            values={'max_creep_utilisation': f'{creep:.6g}'},
        ),
        Status(
            name='vmv/simulator/vehicle/state/wheel_unloading',
            level=StatusLevel.ERROR if unloading <= 0 else StatusLevel.OK,
            message='the wheelset lifts off the rails' if unloading <= 0 else 'wheels in contact',
            values={'min_contact_force_ratio': f'{unloading:.6g}'},
        ),
        Status(
            name='vmv/simulator/vehicle/state/hunting',
            level=StatusLevel.ERROR if speed >= critical else StatusLevel.OK,
            message='above the linear critical speed: hunting'
            if speed >= critical
            else 'below the linear critical speed',
            values={'speed_m_s': f'{speed:.6g}', 'critical_speed_m_s': f'{critical:.6g}'},
        ),
    ]


#: Status of the simulator's progress; ``samples`` is what it publishes in all.
RUN_STATUS = 'vmv/simulator/run'
#: The recorder's own account of a run it was stopped in (written into its bag, not published).
RECORDER_STATUS = 'vmv/comparator/run'


class RunProgress(Protocol):
    """What a run status says of a run: its parameters, samples and why it stopped early."""

    @property
    def params(self) -> RunParams: ...

    @property
    def samples(self) -> int: ...

    @property
    def stopped(self) -> str: ...


def run_status(
    record: RunProgress, published: int, interrupted_at_m: float | None = None
) -> Status:
    """Progress of the simulator: samples published out of the record's total.

    A run the vehicle stopped early (derailment, flange climb, wheel lift) ends with an ERROR
    status whose message says where and why, and ``samples`` is the record's (fewer than
    ``planned_samples``): the comparator and the estimator end the run there. A run stopped
    by a signal (``interrupted_at_m``, the distance of the last sample published) ends with a
    WARN status ``stopped: interrupted at s = ... m`` and ``samples`` = ``published``.
    """
    total, done = record.samples, published >= record.samples
    if interrupted_at_m is not None:
        total, level = published, StatusLevel.WARN
        message = f'stopped: interrupted at s = {interrupted_at_m:.1f} m'
    elif done and record.stopped:
        level, message = StatusLevel.ERROR, f'stopped: {record.stopped}'
    else:
        level, message = StatusLevel.OK, 'finished' if done else 'running'
    return Status(
        name=RUN_STATUS,
        level=level,
        message=message,
        values={
            'samples_published': str(published),
            'samples': str(total),
            'planned_samples': str(record.params.samples),
            'period_ns': str(record.params.period_ns),
        },
    )


def stop_status(statuses: list[Status]) -> Status | None:
    """The final run status of a run that stopped early (the vehicle, or a signal); else None.

    The simulator's, or the recorder's when only the recorder was stopped.
    """
    for status in statuses:
        if status.name in (RUN_STATUS, RECORDER_STATUS) and status.message.startswith('stopped: '):
            return status
    return None


def stopped_samples(statuses: list[Status]) -> int | None:
    """Samples of a run that stopped early, from the simulator's final run status; else None."""
    status = stop_status(statuses)
    return None if status is None else int(status.values['samples'])


def estimator_stopped(diagnostics: list[tuple[int, list[Status]]]) -> str:
    """Why a recording's live estimate ended early (its estimator's last status; '' if not)."""
    statuses = [s for _, ss in diagnostics for s in ss if s.name == 'vmv/estimator/track/estimate']
    return statuses[-1].values.get('stopped', '') if statuses else ''


def estimator_status(
    method: str, delay_m: float, published: int, gaps: int = 0, stopped: str = ''
) -> Status:
    """Health of the estimator: method, delay, what it published and cannot observe; ERROR with
    ``stopped`` (the reason and the distance) when its estimate ended early (a divergence)."""
    values = {
        'method': method,
        'delay_m': f'{delay_m:.6g}',
        'estimates_published': str(published),
        'input_gaps': str(gaps),
        'gauge': 'not observable',
    }
    if stopped:
        return Status(
            name='vmv/estimator/track/estimate',
            level=StatusLevel.ERROR,
            message=stopped,
            values=values | {'stopped': stopped},
        )
    return Status(
        name='vmv/estimator/track/estimate',
        level=StatusLevel.WARN if gaps else StatusLevel.OK,
        message=f'{method}: gauge not observable by this method (published as NaN)',
        values=values,
    )
