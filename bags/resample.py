"""Resampling a recording onto the distance grid the estimators and the metrics work on.

The estimators and the band metrics take samples equally spaced in the distance s along the
track, Δs = v T of the scenario (v its speed, T its sample period). vmv's own recordings are on
that grid: every message of step k is stamped k T and the odometry says s = v k T. A recording
of a real vehicle (or any other recorder's) is not: stamps jitter, the speed varies, the vehicle
stops, messages go missing or come twice. :func:`resample_run` puts it on the grid:

1. **Repeated stamps.** A message whose stamp its topic already had is a message recorded
   twice, not a new measurement: the first is kept, the others dropped (``repeated``).
2. **Order.** Each topic's messages are sorted by stamp (``out_of_order``: those stamped earlier
   than a message logged before them).
3. **Distance of every message.** The odometry gives s(t) (pose.position.x at its stamps); every
   message of the measurement, state, truth and estimate topics gets s(t) at its header stamp,
   linear in time between the odometry messages around it. Messages stamped outside the
   odometry's time span have no distance and are dropped (``outside_odometry``).
4. **Standstill.** Where s advances by less than 10⁻³ Δs from the first sample of a stop (the
   vehicle stands, or the odometer jitters while it stands), the samples there are averaged
   into one at that s (``standstill`` counts the samples merged away). The estimators see the
   track, not the time: a stop leaves no trace but that average. Distance going back by more
   than Δs (a reversing vehicle) is refused: split the recording where it reverses.
5. **Grid.** s_k = s_0 + k Δs from the first to the last measurement's s; every channel of every
   topic is interpolated linearly in s onto it (NaN outside that topic's own span). A recording
   sampled coarser than Δs is upsampled; one sampled much finer is *decimated without an
   anti-alias filter*, so its noise above the grid's Nyquist wavenumber folds into the band.
   Interpolating between two samples with independent noise lowers its variance by the factor
   (1 - f)² + f² (f the fraction between them, down to 1/2), so a filter tuned to the sensor's
   noise sees smaller innovations than on the sensor's own samples.
6. **Gaps.** Where two consecutive measurement samples are more than 3 times their median
   spacing and more than Δs apart, the grid points between them are bridged linearly, as the
   report bridges lost samples, and the gap is listed (``gaps``, start and end s); ``bridged``
   marks those grid points, and the estimate bag publishes NaN there.

The resampled :class:`~bags.reader.RunBag` is stamped k T (so the report's loss accounting and
its s = v t hold), with the odometry's s_k; ``time_ns`` keeps the recorded time at which the
vehicle was at s_k (the arrival at a stop), the stamp the estimate bag gives its messages.

A recording stamped as a simulation is (every stamp of the measurement, odometry, state, truth
and estimate a multiple of T from 0) is used as it is (``on_grid``): vmv's own runs, whoever
recorded them. There the time grid is the true distance grid (the simulator's s = v t), as the
comparator scores it: an odometry error of the scenario (sensor.odometry_*) stays an error the
estimator sees, not a distortion of the grid, and lost samples are counted as the comparator
counts them.
"""

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bags.errors import BagError
from bags.reader import JointSeries, RunBag
from bags.topics import CLOCK, ESTIMATE, MEASUREMENT, ODOMETRY, STATE, TRUTH

__all__ = ['DistanceGrid', 'Resampled', 'resample_run']

#: Distance steps below this fraction of Δs are a standstill.
STANDSTILL_FRACTION = 1e-3
#: A step of more than this many median steps (and more than Δs) is a gap.
GAP_FACTOR = 3.0
_JOINT_TOPICS = (MEASUREMENT.name, STATE.name, TRUTH.name, ESTIMATE.name)


@dataclass(frozen=True, slots=True, kw_only=True)
class DistanceGrid:
    """The grid a recording was put on and what it took (counts per topic, gaps)."""

    spacing_m: float
    s_m: NDArray[np.float64]
    time_ns: NDArray[np.int64]
    bridged: NDArray[np.bool_]
    on_grid: bool
    gaps_m: list[tuple[float, float]] = field(default_factory=list)
    repeated: dict[str, int] = field(default_factory=dict)
    out_of_order: dict[str, int] = field(default_factory=dict)
    outside_odometry: dict[str, int] = field(default_factory=dict)
    standstill: dict[str, int] = field(default_factory=dict)
    speed_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def as_dict(self) -> dict[str, Any]:
        """The grid's keys of report.json."""
        low, mean, high = self.speed_m_s
        return {
            'on_grid': self.on_grid,
            'spacing_m': self.spacing_m,
            'samples': int(self.s_m.size),
            'start_s_m': float(self.s_m[0]),
            'end_s_m': float(self.s_m[-1]),
            'recorded_speed_m_s': {'min': low, 'mean': mean, 'max': high},
            'gaps_m': [list(gap) for gap in self.gaps_m],
            'bridged_fraction': float(np.mean(self.bridged)),
            'repeated_stamps': self.repeated,
            'out_of_order': self.out_of_order,
            'outside_odometry': self.outside_odometry,
            'standstill_samples': self.standstill,
        }


@dataclass(frozen=True, slots=True)
class Resampled:
    """A recording on the distance grid and the grid."""

    bag: RunBag
    grid: DistanceGrid


def _sorted_unique(stamps: NDArray[np.int64], topic: str) -> tuple[NDArray[np.intp], int, int]:
    """Indices of the first message of each stamp in stamp order, repeated, out of order."""
    order = np.argsort(stamps, kind='stable')
    unique, first = np.unique(stamps[order], return_index=True)
    if unique.size < stamps.size / 2:
        raise BagError(
            f'{topic}: {stamps.size - unique.size} of {stamps.size} messages repeat a header '
            'stamp; vmv places each message by its header.stamp, which the publisher must fill '
            'with the time of the measurement'
        )
    out_of_order = int(np.sum(stamps[1:] < np.maximum.accumulate(stamps)[:-1]))
    return order[first], int(stamps.size - unique.size), out_of_order


def _merge_stops(
    s_m: NDArray[np.float64], values: NDArray[np.float64], step_m: float, spacing_m: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intp]]:
    """Samples whose s stays within ``step_m`` of a stop's first sample averaged into one.

    Returns (s, values, first index of each group) of the merged samples.
    """
    starts: list[int] = [0]
    anchor = s_m[0]
    for i in range(1, s_m.size):
        if s_m[i] < anchor - spacing_m:
            raise BagError(
                f'the distance goes back from {anchor:.3f} m to {s_m[i]:.3f} m (the vehicle '
                'reverses): vmv analyses a run in one direction; split the recording there'
            )
        if s_m[i] - anchor > step_m:
            starts.append(i)
            anchor = s_m[i]
    first = np.asarray(starts, dtype=np.intp)
    counts = np.diff(np.append(first, s_m.size))
    sums = np.add.reduceat(values, first, axis=0)
    return s_m[first], sums / counts.reshape((-1,) + (1,) * (values.ndim - 1)), first


def _on_grid(bag: RunBag, period_ns: int) -> bool:
    for topic in (*_JOINT_TOPICS, ODOMETRY.name):
        stamps = np.asarray(bag.stamps_ns.get(topic, []), dtype=np.int64)
        if stamps.size and (np.any(stamps < 0) or np.any(stamps % period_ns)):
            return False
    return True


def _as_recorded(bag: RunBag, period_ns: int, spacing_m: float) -> Resampled:
    stamps = bag.joints[MEASUREMENT.name].stamps_ns
    samples = int(stamps.max()) // period_ns + 1
    time_ns = np.arange(samples, dtype=np.int64) * period_ns
    speeds = bag.odometry_speed_m_s
    grid = DistanceGrid(
        spacing_m=spacing_m,
        s_m=np.arange(samples, dtype=np.float64) * spacing_m,
        time_ns=time_ns,
        bridged=np.zeros(samples, dtype=bool),
        on_grid=True,
        speed_m_s=(float(speeds.min()), float(speeds.mean()), float(speeds.max())),
    )
    return Resampled(bag, grid)


def _interpolate(
    s_grid: NDArray[np.float64], s_m: NDArray[np.float64], values: NDArray[np.float64]
) -> NDArray[np.float64]:
    out = np.full((s_grid.size, values.shape[1]), np.nan)
    for j in range(values.shape[1]):
        finite = np.isfinite(values[:, j])
        if finite.any():
            out[:, j] = np.interp(
                s_grid, s_m[finite], values[finite, j], left=np.nan, right=np.nan
            )
    return out


def resample_run(bag: RunBag, period_ns: int, speed_m_s: float) -> Resampled:
    """``bag`` on the distance grid of spacing v T (see the module docstring)."""
    spacing_m = speed_m_s * period_ns * 1e-9
    if MEASUREMENT.name not in bag.joints or bag.odometry_stamps_ns.size < 2:
        raise BagError('the recording needs a measurement and at least 2 odometry messages')
    if _on_grid(bag, period_ns):
        return _as_recorded(bag, period_ns, spacing_m)
    repeated: dict[str, int] = {}
    out_of_order: dict[str, int] = {}
    keep, repeated[ODOMETRY.name], out_of_order[ODOMETRY.name] = _sorted_unique(
        bag.odometry_stamps_ns, ODOMETRY.name
    )
    odo_t = bag.odometry_stamps_ns[keep]
    odo = np.column_stack([bag.odometry_s_m[keep], bag.odometry_speed_m_s[keep]])
    step_m = STANDSTILL_FRACTION * spacing_m
    standstill: dict[str, int] = {}
    outside: dict[str, int] = {}
    series: dict[str, tuple[NDArray[np.float64], NDArray[np.float64], JointSeries]] = {}
    for topic in _JOINT_TOPICS:
        joints = bag.joints.get(topic)
        if joints is None or joints.stamps_ns.size == 0:
            continue
        index, repeated[topic], out_of_order[topic] = _sorted_unique(joints.stamps_ns, topic)
        t = joints.stamps_ns[index]
        inside = (t >= odo_t[0]) & (t <= odo_t[-1])
        outside[topic] = int(np.sum(~inside))
        index, t = index[inside], t[inside]
        if t.size < 2:
            raise BagError(f"{topic} has fewer than 2 messages within the odometry's time span")
        s = np.interp(t.astype(np.float64), odo_t.astype(np.float64), odo[:, 0])
        values = np.hstack([joints.positions[index], joints.velocities[index]])
        merged_s, merged, _ = _merge_stops(s, values, step_m, spacing_m)
        standstill[topic] = int(s.size - merged_s.size)
        series[topic] = (merged_s, merged, joints)
    s_meas = series[MEASUREMENT.name][0]
    count = int(np.floor((s_meas[-1] - s_meas[0]) / spacing_m + 1e-9)) + 1
    s_grid = s_meas[0] + np.arange(count) * spacing_m
    steps = np.diff(s_meas)
    limit = max(GAP_FACTOR * float(np.median(steps)), spacing_m)
    gaps = [(float(s_meas[i]), float(s_meas[i + 1])) for i in np.flatnonzero(steps > limit)]
    bridged = np.zeros(count, dtype=bool)
    for start, end in gaps:
        bridged |= (s_grid > start) & (s_grid < end)
    stamps = np.arange(count, dtype=np.int64) * period_ns
    joints_out = {}
    for topic, (s, values, joints) in series.items():
        width = len(joints.names)
        on_grid = _interpolate(s_grid, s, values)
        joints_out[topic] = JointSeries(
            stamps_ns=stamps,
            names=joints.names,
            positions=on_grid[:, :width],
            velocities=on_grid[:, width:],
        )
    odo_s, odo_merged, odo_first = _merge_stops(odo[:, 0], odo, step_m, spacing_m)
    time_ns = np.interp(s_grid, odo_s, odo_t[odo_first].astype(np.float64))
    advances = np.diff(odo[:, 0]) > step_m
    moving = advances[:-1] & advances[1:]  # moving into and out of the sample: not at a stop
    speeds = odo[1:-1, 1][moving] if moving.any() else odo[:, 1]
    grid = DistanceGrid(
        spacing_m=spacing_m,
        s_m=s_grid,
        time_ns=np.round(time_ns).astype(np.int64),
        bridged=bridged,
        on_grid=False,
        gaps_m=gaps,
        repeated=repeated,
        out_of_order=out_of_order,
        outside_odometry=outside,
        standstill=standstill,
        speed_m_s=(float(speeds.min()), float(speeds.mean()), float(speeds.max())),
    )
    present = [name for name in (ODOMETRY.name, CLOCK.name) if name in bag.stamps_ns]
    topics = {name: np.asarray(stamps, dtype=np.int64) for name in (*series, *present)}
    resampled = replace(
        bag,
        stamps_ns=topics,
        joints=joints_out,
        odometry_stamps_ns=stamps,
        odometry_s_m=s_grid,
        odometry_speed_m_s=np.interp(s_grid, odo_s, odo_merged[:, 1]),
    )
    return Resampled(resampled, grid)
