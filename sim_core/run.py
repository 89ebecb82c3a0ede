"""One simulated run: the vehicle over the known track, sampled on a fixed distance grid.

Sample k is at time t_k = k·T (T an integer number of nanoseconds, the time the vehicle needs for
one spacing) and at distance s_k = v t_k. Every published topic of a step carries stamp t_k.
Truth and comparison stay on the true s_k; the odometry (what the estimator is told) is the
sensor's s̃_k and ṽ_k (``sim_core.sensor``).
"""

import math
from collections.abc import Iterator
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim_core.errors import ParameterError
from sim_core.integrate.lti import FirstOrderHold
from sim_core.linear_wheelset import LinearWheelset
from sim_core.sensor import EXTRA_SENSORS, AxleSensor
from sim_core.sensor_stream import SensorStream
from sim_core.track.sinusoidal import RailGeometry, TrackModel
from sim_core.validate import finite, positive
from sim_core.vertical_wheelset import VerticalWheelset

__all__ = [
    'STANDARD_FLANGE_ANGLE_RAD',
    'RunParams',
    'RunRecord',
    'VehicleHealth',
    'nadal_limit',
    'simulate_run',
    'simulate_run_chunks',
]

#: Steepest flange angle of a standard wheel (S1002 on 60E1, about 70°): the conical linear
#: wheelset has no flange of its own, so its Nadal limit is taken at this one.
STANDARD_FLANGE_ANGLE_RAD = math.radians(70.0)


def nadal_limit(flange_angle_rad: float, friction_coefficient: float) -> float:
    """Nadal's derailment quotient Y/Q = (tan δ - μ)/(1 + μ tan δ) at the flange angle δ: above it
    the flange climbs the rail. The one definition the simulators stop at and the diagnostics
    flag."""
    t = math.tan(flange_angle_rad)
    return (t - friction_coefficient) / (1.0 + friction_coefficient * t)


@dataclass(frozen=True, slots=True, kw_only=True)
class RunParams:
    """Speed, length and sampling of a run, and the vehicle's lateral displacement at the start.

    ``initial_lateral_m`` displaces every body of a nonlinear vehicle laterally at s = 0: a
    perfect vehicle on a symmetric gauge variation stays exactly centred forever (the centred
    motion is invariant under the mirror symmetry), while a real one is never exactly
    symmetric, so a small offset lets an unstable centred motion give way as it would.
    """

    speed_m_s: float = 30.0
    distance_m: float = 1200.0
    spacing_m: float = 0.25
    flange_clearance_m: float = 0.008
    initial_lateral_m: float = 0.0

    def __post_init__(self) -> None:
        positive('speed_m_s', self.speed_m_s)
        positive('distance_m', self.distance_m)
        positive('spacing_m', self.spacing_m)
        positive('flange_clearance_m', self.flange_clearance_m)
        finite('initial_lateral_m', self.initial_lateral_m)
        if abs(self.initial_lateral_m) >= self.flange_clearance_m:
            raise ParameterError(
                f'initial_lateral_m must be within the flange clearance '
                f'{self.flange_clearance_m!r} m, got {self.initial_lateral_m!r}'
            )
        if self.speed_m_s > 200.0:
            raise ParameterError(f'speed_m_s must be <= 200 m/s, got {self.speed_m_s!r}')
        if self.spacing_m > 1.0:
            raise ParameterError(
                f'spacing_m must be <= 1 m to resolve 3 m wavelengths, got {self.spacing_m!r}'
            )
        if self.distance_m < 20.0 * self.spacing_m:
            raise ParameterError(
                f'distance_m must cover at least 20 samples, got {self.distance_m!r}'
            )

    @property
    def period_ns(self) -> int:
        """Sample period T [ns], the nearest integer to spacing/speed."""
        return round(1e9 * self.spacing_m / self.speed_m_s)

    @property
    def samples(self) -> int:
        """Number of samples n = floor(distance/(v T)) + 1."""
        step_m = self.speed_m_s * self.period_ns * 1e-9
        return math.floor(self.distance_m / step_m + 1e-9) + 1


@dataclass(frozen=True, slots=True, kw_only=True)
class VehicleHealth:
    """Safety and regime indicators of a run, each an array over samples of shape (n,), and the
    vehicle's own limits: its linear critical speed and the Nadal quotient at which its flange
    climbs (:func:`nadal_limit`; the nonlinear vehicles stop there)."""

    flange_gap_m: NDArray[np.float64]
    derailment_quotient: NDArray[np.float64]
    creep_utilisation: NDArray[np.float64]
    contact_force_ratio: NDArray[np.float64]
    critical_speed_m_s: float
    nadal_limit: float


@dataclass(frozen=True, slots=True, kw_only=True)
class RunRecord:
    """Everything the simulator knows about a run, on the sample grid.

    ``states`` and ``measured`` have shape (n, 4): [y, ψ, ẏ, ψ̇] of the (single) wheelset in the
    ``track`` frame; ``vertical_states`` and ``vertical_measured`` (n, 2): [z, ż], z up. The
    measured arrays include sensor noise, bias and drift. ``measured_s_m`` and
    ``measured_speed_m_s`` (n,) are the odometry's distance and speed; None (a record built
    without them) means perfect odometry, see :attr:`odometry_s_m` and :attr:`odometry_speed_m_s`.
    ``extra_states`` and ``extra_measured`` (n, 2), only when the sensor has an extra sensor
    enabled (else None): the true and measured values of :data:`~sim_core.sensor.EXTRA_SENSORS`
    (bogie-frame yaw rate [rad/s], wheelset lateral acceleration [m/s²]), NaN in the measured
    column of a sensor not enabled. ``stopped`` says why and where the vehicle stopped before the end of the run (a flange
    climb, a wheel lift, a derailment; '' when it ran to the end): the arrays then hold the
    :attr:`samples` before the event, fewer than ``params.samples``.
    """

    params: RunParams
    stamps_ns: NDArray[np.int64]
    s_m: NDArray[np.float64]
    states: NDArray[np.float64]
    measured: NDArray[np.float64]
    vertical_states: NDArray[np.float64]
    vertical_measured: NDArray[np.float64]
    rails: RailGeometry
    health: VehicleHealth = field(repr=False)
    measured_s_m: NDArray[np.float64] | None = field(default=None, repr=False)
    measured_speed_m_s: NDArray[np.float64] | None = field(default=None, repr=False)
    extra_states: NDArray[np.float64] | None = field(default=None, repr=False)
    extra_measured: NDArray[np.float64] | None = field(default=None, repr=False)
    stopped: str = ''

    @property
    def samples(self) -> int:
        """Samples in the record: the run's, or those before the event that stopped it."""
        return int(self.stamps_ns.size)

    def take(self, first: int, stop: int) -> 'RunRecord':
        """Samples ``first`` … ``stop - 1`` of the record, as a record of their own."""
        cut = slice(first, stop)

        def part(values: NDArray[Any] | None) -> NDArray[Any] | None:
            return None if values is None else values[cut]

        rails, health = self.rails, self.health
        return replace(
            self,
            stamps_ns=self.stamps_ns[cut],
            s_m=self.s_m[cut],
            states=self.states[cut],
            measured=self.measured[cut],
            vertical_states=self.vertical_states[cut],
            vertical_measured=self.vertical_measured[cut],
            rails=RailGeometry(
                alignment_m=rails.alignment_m[cut],
                gauge_m=rails.gauge_m[cut],
                level_m=rails.level_m[cut],
            ),
            health=replace(
                health,
                **{
                    f.name: getattr(health, f.name)[cut]
                    for f in fields(health)
                    if isinstance(getattr(health, f.name), np.ndarray)
                },
            ),
            measured_s_m=part(self.measured_s_m),
            measured_speed_m_s=part(self.measured_speed_m_s),
            extra_states=part(self.extra_states),
            extra_measured=part(self.extra_measured),
        )

    @property
    def extra_sensors(self) -> tuple[str, ...]:
        """The extra sensors measured in this record (the columns of ``extra_measured`` that
        are not NaN), in the order of :data:`~sim_core.sensor.EXTRA_SENSORS`."""
        if self.extra_measured is None:
            return ()
        finite = np.isfinite(self.extra_measured)
        return tuple(name for j, name in enumerate(EXTRA_SENSORS) if finite[:, j].any())

    @property
    def odometry_s_m(self) -> NDArray[np.float64]:
        """Distance s̃ (n,) the estimator receives on vehicle/odometry [m]."""
        return self.s_m if self.measured_s_m is None else self.measured_s_m

    @property
    def odometry_speed_m_s(self) -> NDArray[np.float64]:
        """Speed ṽ (n,) the estimator receives on vehicle/odometry [m/s]."""
        if self.measured_speed_m_s is None:
            return np.full(self.s_m.shape, self.params.speed_m_s)
        return self.measured_speed_m_s


def simulate_run(
    run: RunParams,
    track: TrackModel,
    vehicle: LinearWheelset,
    sensor: AxleSensor,
    vertical: VerticalWheelset,
) -> RunRecord:
    """Simulate the wheelset laterally and vertically over the track; apply the sensor model
    (the run as one chunk of :func:`simulate_run_chunks`)."""
    return next(simulate_run_chunks(run, track, vehicle, sensor, vertical, run.samples))


def _record(
    run: RunParams,
    vehicle: LinearWheelset,
    vertical: VerticalWheelset,
    stamps_ns: NDArray[np.int64],
    s_m: NDArray[np.float64],
    rails: RailGeometry,
    states: NDArray[np.float64],
    vertical_states: NDArray[np.float64],
    measured: tuple[NDArray[np.float64], NDArray[np.float64]],
    odometry: tuple[NDArray[np.float64], NDArray[np.float64]],
    critical_speed_m_s: float,
    extra: tuple[NDArray[np.float64], NDArray[np.float64]] | None,
) -> RunRecord:
    """The record of samples ``stamps_ns`` with the vehicle's health computed from its states;
    ``extra``: the true and measured extra sensors, None when none is enabled."""
    fx, fy = vehicle.creep_forces_n(run.speed_m_s, states, rails.alignment_m)
    relative_m = states[:, 0] - rails.alignment_m
    # The flange closes on the side the wheelset moves to; gauge widening opens both gaps.
    flange_gap_m = run.flange_clearance_m + 0.5 * rails.gauge_m - np.abs(relative_m)
    health = VehicleHealth(
        flange_gap_m=flange_gap_m,
        derailment_quotient=np.abs(fy) / vehicle.wheel_load_n,
        creep_utilisation=np.hypot(fx, fy) / (vehicle.friction_coefficient * vehicle.wheel_load_n),
        contact_force_ratio=vertical.contact_force_ratio(vertical_states, rails.level_m),
        critical_speed_m_s=critical_speed_m_s,
        nadal_limit=nadal_limit(STANDARD_FLANGE_ANGLE_RAD, vehicle.friction_coefficient),
    )
    return RunRecord(
        params=run,
        stamps_ns=stamps_ns,
        s_m=s_m,
        states=states,
        measured=measured[0],
        vertical_states=vertical_states,
        vertical_measured=measured[1],
        rails=rails,
        health=health,
        measured_s_m=odometry[0],
        measured_speed_m_s=odometry[1],
        extra_states=None if extra is None else extra[0],
        extra_measured=None if extra is None else extra[1],
    )


def simulate_run_chunks(
    run: RunParams,
    track: TrackModel,
    vehicle: LinearWheelset,
    sensor: AxleSensor,
    vertical: VerticalWheelset,
    chunk_samples: int,
) -> Iterator[RunRecord]:
    """:func:`simulate_run` in consecutive records of ``chunk_samples`` samples (the last one
    shorter), each with the run's own stamps and distances: the same numbers as the whole run,
    with the memory of one chunk. Each chunk continues the exact discretisation from the state
    and input of the previous chunk's last sample, and the sensor draws its streams on
    (:class:`~sim_core.sensor_stream.SensorStream`).
    """
    if chunk_samples < 2:
        raise ParameterError(f'chunk_samples must be >= 2, got {chunk_samples!r}')
    n = run.samples
    step_s = run.period_ns * 1e-9
    A, B = vehicle.state_matrices(run.speed_m_s)
    lateral = FirstOrderHold.of(A, B, step_s)
    substeps = vertical.substeps(step_s)
    heave = FirstOrderHold.of(*vertical.state_matrices(), step_s / substeps)
    stream = SensorStream(sensor, n, step_s)
    critical = vehicle.critical_speed_m_s()
    last: tuple[NDArray[np.float64], float, NDArray[np.float64]] | None = None
    for first in range(0, n, chunk_samples):
        stop = min(n, first + chunk_samples)
        stamps_ns = np.arange(first, stop, dtype=np.int64) * run.period_ns
        s_m = np.asarray(run.speed_m_s * stamps_ns * 1e-9, dtype=np.float64)
        rails = track.sample(s_m)
        # the fine vertical grid of simulate_run, from the previous sample on
        begin = max(0, first - 1) * substeps
        fine_s_m = run.speed_m_s * step_s * np.arange(begin, (stop - 1) * substeps + 1) / substeps
        level = track.level_m(fine_s_m)
        if last is None:
            states = lateral.simulate(rails.alignment_m)
            heaves = heave.simulate(level)[::substeps]
        else:
            x, u, z = last
            states = lateral.simulate(np.concatenate([[u], rails.alignment_m]), x)[1:]
            heaves = heave.simulate(level, z)[::substeps][1:]
        last = (states[-1], float(rails.alignment_m[-1]), heaves[-1])
        extra = None
        if sensor.extra_sensors:
            # the wheelset has no frame; its acceleration ÿ = (A x + B a)₂ at the sample
            truth = np.column_stack(
                [np.full(states.shape[0], np.nan), states @ A[2] + B[2] * rails.alignment_m]
            )
            extra = (truth, stream.measure_extra(truth))
        yield _record(
            run,
            vehicle,
            vertical,
            stamps_ns,
            s_m,
            rails,
            states,
            heaves,
            stream.measure(states, heaves),
            stream.odometry(s_m, run.speed_m_s),
            critical,
            extra,
        )
