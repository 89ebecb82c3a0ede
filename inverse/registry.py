"""The estimators by name: one protocol for what they are built from and what they return.

An estimator kind is registered once (:func:`register_estimator`) with a batch form (whole
recorded arrays in, :class:`BatchEstimate` out), a streaming form (sample by sample, for the
estimator node) or both; a kind with only a streaming form is computed in batch by running it
over the arrays, so a report's recomputed methods compare like with like with what the node
publishes. Both are built from an :class:`EstimatorContext`: the estimators' model of the vehicle
(:class:`~sim_core.vehicles.EstimatorVehicle`), the run's speed and sample grid, the sensor's
noise model and the scenario's estimator options. The scenario's method list, the report and the
node take the names from here; a new estimator is one module plus one registration.
"""

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from inverse.errors import EstimatorError
from sim_core.sensor import AxleSensor
from sim_core.vehicles import EstimatorVehicle

__all__ = [
    'BatchEstimate',
    'EstimatorContext',
    'EstimatorKind',
    'EstimatorOptions',
    'StreamingEstimator',
    'TrackPrior',
    'estimator_kind',
    'estimator_names',
    'register_estimator',
    'run_batch',
    'scored_names',
    'streaming_names',
]

Array = NDArray[np.float64]


class StreamingEstimator(Protocol):
    """What the estimator node and the offline pipeline feed sample by sample."""

    @property
    def delay_m(self) -> float: ...

    def push(
        self, stamp_ns: int, s_m: float, lateral_m: float, yaw_rad: float, vertical_m: float
    ) -> list[Any]: ...

    def flush(self) -> list[Any]: ...


@dataclass(frozen=True, slots=True, kw_only=True)
class BatchEstimate:
    """Estimates over a whole run, each (n,); std and NIS where the method gives them."""

    alignment_m: Array
    level_m: Array
    alignment_std_m: Array | None = None
    nis: Array | None = None


class EstimatorOptions(Protocol):
    """The scenario's estimator section as the estimators read it."""

    @property
    def pass_wavelength_m(self) -> float: ...

    @property
    def stop_wavelength_m(self) -> float: ...

    @property
    def kalman_lag_m(self) -> float: ...

    @property
    def unscented_lag_m(self) -> float: ...

    @property
    def estimate_conicity(self) -> bool: ...


@dataclass(frozen=True, slots=True, kw_only=True)
class TrackPrior:
    """What an estimator may assume of the track's class: the spectrum family ('german',
    'fra'), its level and the alignment's scale on it (a random track of the scenario)."""

    spectrum: str
    level: str
    alignment_scale: float


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class EstimatorContext:
    """What an estimator is built from: the vehicle as modelled, the grid, the sensor, options,
    and the track's class where it is known (``track_prior``; None: a sinusoidal or unknown
    track, for which the estimators assume the German low spectrum)."""

    vehicle: EstimatorVehicle
    speed_m_s: float
    period_ns: int
    sensor: AxleSensor
    options: EstimatorOptions
    track_prior: TrackPrior | None = None

    @property
    def spacing_m(self) -> float:
        """Distance between samples v T [m]."""
        return self.speed_m_s * self.period_ns * 1e-9


BatchForm = Callable[[EstimatorContext, Array, Array, Array], BatchEstimate]
#: A batch form that also uses extra sensors: the measured ones by name (sim_core.sensor).
ExtraBatchForm = Callable[[EstimatorContext, Array, Array, Array, dict[str, Array]], BatchEstimate]
StreamingForm = Callable[[EstimatorContext], StreamingEstimator]


@dataclass(frozen=True, slots=True)
class EstimatorKind:
    """A registered estimator: name, one-line description, batch and/or streaming form, and
    the extra sensors it can use (``sensors``, names of sim_core.sensor.EXTRA_SENSORS) with the
    batch form that uses them (``extra_batch``).

    ``always_scored`` False: a report scores it only where it is the live method (a streaming
    approximation of a batch method every report already scores, too costly to repeat).
    """

    name: str
    description: str
    batch: BatchForm | None = None
    streaming: StreamingForm | None = None
    always_scored: bool = True
    sensors: tuple[str, ...] = ()
    extra_batch: ExtraBatchForm | None = None

    def __post_init__(self) -> None:
        if self.batch is None and self.streaming is None:
            raise ValueError(f'estimator {self.name!r} needs a batch or a streaming form')
        if bool(self.sensors) != (self.extra_batch is not None):
            raise ValueError(f'estimator {self.name!r}: extra sensors need their batch form')


_KINDS: dict[str, EstimatorKind] = {}


def register_estimator(kind: EstimatorKind) -> EstimatorKind:
    """Add ``kind`` under its name (a name is registered once)."""
    if kind.name in _KINDS:
        raise ValueError(f'estimator {kind.name!r} is already registered')
    _KINDS[kind.name] = kind
    return kind


def estimator_kind(name: str) -> EstimatorKind:
    """The registered estimator ``name``."""
    try:
        return _KINDS[name]
    except KeyError:
        raise EstimatorError(f'unknown estimator {name!r}; known: {estimator_names()}') from None


def estimator_names() -> tuple[str, ...]:
    """Every registered estimator, in registration order."""
    return tuple(_KINDS)


def scored_names(live: str) -> tuple[str, ...]:
    """The estimators a report scores when ``live`` runs in the node."""
    return tuple(name for name, kind in _KINDS.items() if kind.always_scored or name == live)


def streaming_names() -> tuple[str, ...]:
    """The estimators with a streaming form (those the estimator node can run)."""
    return tuple(name for name, kind in _KINDS.items() if kind.streaming is not None)


def run_batch(
    kind: EstimatorKind,
    context: EstimatorContext,
    lateral_m: Array,
    yaw_rad: Array,
    vertical_m: Array,
    extra: dict[str, Array] | None = None,
) -> BatchEstimate:
    """``kind``'s estimates of whole recorded arrays (its streaming form replayed if no batch);
    ``extra``: measured extra sensors by name, used by a kind that can use them."""
    used = {name: extra[name] for name in kind.sensors if extra and name in extra}
    if used and kind.extra_batch is not None:
        return kind.extra_batch(context, lateral_m, yaw_rad, vertical_m, used)
    if kind.batch is not None:
        return kind.batch(context, lateral_m, yaw_rad, vertical_m)
    assert kind.streaming is not None  # one of the two, see EstimatorKind
    return _replay(kind.streaming(context), context, lateral_m, yaw_rad, vertical_m)


def _replay(
    estimator: StreamingEstimator,
    context: EstimatorContext,
    lateral_m: Array,
    yaw_rad: Array,
    vertical_m: Array,
) -> BatchEstimate:
    """Run a streaming estimator over whole arrays on the context's sample grid."""
    period_ns, spacing_m = context.period_ns, context.spacing_m
    out: list[Any] = []
    for k, sample in enumerate(zip(lateral_m, yaw_rad, vertical_m, strict=True)):
        out += estimator.push(k * period_ns, k * spacing_m, *(float(v) for v in sample))
    out += estimator.flush()
    return BatchEstimate(
        alignment_m=np.array([e.alignment_m for e in out]),
        level_m=np.array([e.level_m for e in out]),
        alignment_std_m=np.array([e.alignment_std_m for e in out]),
        nis=np.array([e.nis for e in out]),
    )
