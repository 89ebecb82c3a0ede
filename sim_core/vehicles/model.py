"""What every vehicle of a run is: the :class:`VehicleModel` protocol and the types it speaks.

A vehicle model runs over a track on a run's sample grid and returns a :class:`~sim_core.RunRecord`
(the measuring wheelset's states, the sensor's measurement, health). It states its critical speeds
in one type, :class:`CriticalSpeeds`, and gives the estimators its linear description,
:class:`EstimatorVehicle`: the equivalent linear wheelset, the contact's equivalent conicity curve
(for a nonlinear contact), its alignment transfer functions and its state space with the track as
input. The estimators' model may differ from the simulated vehicle (:class:`ModelError`), as a
real measuring vehicle's model differs from the vehicle.
"""

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim_core.linear_wheelset import LinearWheelset
from sim_core.run import RunParams, RunRecord
from sim_core.sensor import AxleSensor

__all__ = [
    'AlignmentResponse',
    'ChunkedVehicle',
    'CriticalSpeeds',
    'EstimatorVehicle',
    'LinearTrackInput',
    'ModelError',
    'VehicleModel',
    'WheelsetLinearisation',
    'run_chunks',
]


@dataclass(frozen=True, slots=True)
class CriticalSpeeds:
    """A vehicle's critical speeds [m/s].

    ``linear_m_s``: the lowest speed at which the centred motion loses stability (a Hopf point of
    the linearisation; inf when there is none in the range searched). ``nonlinear_m_s``: the
    lowest speed at which a hunting limit cycle exists (the fold of the bifurcation diagram), or
    None when the model does not compute it (it needs a ramp of simulations, see vmv stability).
    """

    linear_m_s: float
    nonlinear_m_s: float | None = None

    def __post_init__(self) -> None:
        if not (self.linear_m_s > 0.0 and not math.isnan(self.linear_m_s)):
            raise ValueError(f'linear_m_s must be > 0 (inf: none), got {self.linear_m_s!r}')


@dataclass(frozen=True, slots=True, kw_only=True)
class ModelError:
    """How the estimators' model differs from the simulated vehicle: relative errors of the
    primary suspension stiffnesses, the friction coefficient and the wheelset mass (0.1: 10 %
    more), and the estimators' own contact table ('' for the simulator's)."""

    stiffness: float = 0.0
    friction: float = 0.0
    mass: float = 0.0
    contact_table: str = ''


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class LinearTrackInput:
    """ẋ = A x + b₁ a(s) + b₂ a(s - L) in time: the vehicle linearised with the alignment a as
    input under its leading and (a wheelbase L later) trailing wheelset, measured at the states
    ``lateral_index`` and ``yaw_index`` (leading wheelset y, ψ); ``lateral_rate_index`` is its
    ẏ (whose row of A gives the axle box's lateral acceleration) and ``frame_yaw_rate_index`` the
    bogie frame's yaw rate (None: the vehicle has no frame)."""

    state_matrix: NDArray[np.float64]
    lead_input: NDArray[np.float64]
    trail_input: NDArray[np.float64]
    trail_delay_m: float
    lateral_index: int
    yaw_index: int
    lateral_rate_index: int | None = None
    frame_yaw_rate_index: int | None = None


class AlignmentResponse(Protocol):
    """A linear vehicle by its transfer functions from alignment to (y_w, ψ)."""

    def alignment_response(
        self, speed_m_s: float, omega_rad_m: ArrayLike
    ) -> NDArray[np.complex128]: ...


class EstimatorVehicle(Protocol):
    """What the estimators know of a vehicle: its linear descriptions.

    ``equivalent_wheelset``: the single linear wheelset closest to the measuring wheelset (the
    wheelset itself for the linear wheelset); ``conicity_curve``: (ŷ, tan γe(ŷ)) of a nonlinear
    contact, None for a conical wheel; ``alignment_model``: a :class:`LinearWheelset` or an
    :class:`AlignmentResponse`; :meth:`track_input`: the state space at a speed.
    """

    @property
    def equivalent_wheelset(self) -> LinearWheelset: ...

    @property
    def conicity_curve(self) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None: ...

    @property
    def alignment_model(self) -> LinearWheelset | AlignmentResponse: ...

    def track_input(self, speed_m_s: float) -> LinearTrackInput: ...


class VehicleModel(Protocol):
    """A vehicle that runs over a track on a run's grid (built by its :class:`VehicleKind`)."""

    def simulate(self, run: RunParams, track: Any, sensor: AxleSensor) -> RunRecord:
        """The run over ``track``: states of the measuring wheelset, measurement, health."""
        ...

    def critical_speeds(self) -> CriticalSpeeds:
        """Linear (and, where known, nonlinear) critical speed."""
        ...

    def estimator_vehicle(self, error: ModelError) -> EstimatorVehicle:
        """The linear descriptions of this vehicle as the estimators model it, with ``error``."""
        ...


@runtime_checkable
class ChunkedVehicle(Protocol):
    """A vehicle that simulates a run chunk by chunk, in the memory of one chunk."""

    def simulate_chunks(
        self, run: RunParams, track: Any, sensor: AxleSensor, chunk_samples: int
    ) -> Iterator[RunRecord]:
        """The run's record in consecutive chunks of ``chunk_samples`` samples."""
        ...


def run_chunks(
    vehicle: VehicleModel, run: RunParams, track: Any, sensor: AxleSensor, chunk_samples: int
) -> tuple[int, str, Iterator[RunRecord]]:
    """The run's samples, why it stopped early ('' if it did not) and its record in chunks of
    ``chunk_samples``: chunk by chunk for a :class:`ChunkedVehicle`, else simulated whole and
    handed out in chunks (the same numbers either way)."""
    if isinstance(vehicle, ChunkedVehicle):
        return run.samples, '', vehicle.simulate_chunks(run, track, sensor, chunk_samples)
    record = vehicle.simulate(run, track, sensor)
    parts = (
        record.take(first, min(record.samples, first + chunk_samples))
        for first in range(0, record.samples, chunk_samples)
    )
    return record.samples, record.stopped, parts


@dataclass(frozen=True, slots=True, eq=False)
class WheelsetLinearisation:
    """An :class:`EstimatorVehicle` that is one linear wheelset (optionally with the conicity
    curve of the nonlinear contact it stands for)."""

    equivalent_wheelset: LinearWheelset
    conicity_curve: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None

    @property
    def alignment_model(self) -> LinearWheelset:
        return self.equivalent_wheelset

    def track_input(self, speed_m_s: float) -> LinearTrackInput:
        A, B = self.equivalent_wheelset.state_matrices(speed_m_s)
        return LinearTrackInput(
            state_matrix=A,
            lead_input=B,
            trail_input=np.zeros_like(B),
            trail_delay_m=0.0,
            lateral_index=0,
            yaw_index=1,
            lateral_rate_index=2,
        )
