"""The vehicles of a run: one protocol (:class:`VehicleModel`) and a registry of them by name.

A vehicle kind is registered once, with a builder from a scenario (its parameter sections) and a
check that refuses, before anything runs, a scenario the vehicle cannot run. The scenario's
``vehicle_model`` names the kind; the simulator, the estimators and the reports ask the model
built, never the name. A new vehicle is one module plus one :func:`register_vehicle` call.

| name | what it is | sections |
|---|---|---|
| linear_wheelset | the linear wheelset, laterally and vertically | vehicle, vertical |
| nonlinear_wheelset | the leading wheelset of the half car on its contact table | half_car |
| half_car | seed 002's Cooperrider bogie under half a car | half_car |
| full_car | DYTSI's car body on two Cooperrider bogies | full_car |

The builtin builders import their modules (and numba) only when a vehicle of theirs is built.
"""

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from sim_core.vehicles.model import (
    AlignmentResponse,
    ChunkedVehicle,
    CriticalSpeeds,
    EstimatorVehicle,
    LinearTrackInput,
    ModelError,
    VehicleModel,
    WheelsetLinearisation,
    run_chunks,
)

__all__ = [
    'AlignmentResponse',
    'ChunkedVehicle',
    'CriticalSpeeds',
    'EstimatorVehicle',
    'LinearTrackInput',
    'ModelError',
    'VehicleKind',
    'VehicleModel',
    'WheelsetLinearisation',
    'register_vehicle',
    'run_chunks',
    'vehicle_kind',
    'vehicle_names',
]


def _accept(scenario: Any) -> None:
    """A vehicle that can run whatever scenario validates."""


@dataclass(frozen=True, slots=True)
class VehicleKind:
    """A registered vehicle: its name, a one-line description (the scenario schema's), the
    builder from a scenario and the check that refuses a scenario it cannot run (ValueError)."""

    name: str
    description: str
    build: Callable[[Any], VehicleModel]
    check: Callable[[Any], None] = _accept


_KINDS: dict[str, VehicleKind] = {}


def register_vehicle(kind: VehicleKind) -> VehicleKind:
    """Add ``kind`` under its name (a name is registered once)."""
    if kind.name in _KINDS:
        raise ValueError(f'vehicle model {kind.name!r} is already registered')
    _KINDS[kind.name] = kind
    return kind


def vehicle_kind(name: str) -> VehicleKind:
    """The registered vehicle ``name``."""
    try:
        return _KINDS[name]
    except KeyError:
        raise ValueError(f'vehicle_model must be one of {vehicle_names()}, got {name!r}') from None


def vehicle_names() -> list[str]:
    """The registered vehicles, in registration order."""
    return list(_KINDS)


def _linear_wheelset(scenario: Any) -> VehicleModel:
    from sim_core.vehicles.linear_wheelset import LinearWheelsetVehicle

    return LinearWheelsetVehicle(scenario.vehicle, scenario.vertical_wheelset())


def _without_frame(scenario: Any) -> None:
    """Refuse a bogie-frame gyro on a vehicle that has no bogie frame."""
    if scenario.sensor.frame_yaw_rate:
        raise ValueError(
            f'sensor.frame_yaw_rate needs a bogie frame, and vehicle_model '
            f'{scenario.vehicle_model} has none (half_car and full_car have one)'
        )


def _both(*checks: Callable[[Any], None]) -> Callable[[Any], None]:
    def check(scenario: Any) -> None:
        for each in checks:
            each(scenario)

    return check


def _starts_centred(scenario: Any) -> None:
    if scenario.run.initial_lateral_m != 0.0:
        raise ValueError(
            'run.initial_lateral_m applies to the nonlinear vehicles (the linear wheelset starts '
            f'centred), got {scenario.run.initial_lateral_m!r} with linear_wheelset'
        )


def _on_contact_table(half_car: Callable[[Any], Any]) -> Callable[[Any], None]:
    """The check of a nonlinear vehicle whose half car (for the S1002 contact) ``half_car`` gives:
    a lateral track, contact tables that exist, a gauge variation the contact can hold."""

    def check(scenario: Any) -> None:
        from sim_core.vehicles.rail_vehicle import (
            check_contact_table,
            check_gauge_clearance,
            check_lateral_track,
        )

        sinusoidal = scenario.track if scenario.track_model == 'sinusoidal' else None
        check_lateral_track(
            scenario.vehicle_model, scenario.run, scenario.track_input(), sinusoidal
        )
        check_contact_table('half_car_contact_table', scenario.half_car_contact_table)
        check_contact_table(
            'estimator.model_contact_table', scenario.estimator.model_contact_table
        )
        if sinusoidal is not None:
            check_gauge_clearance(sinusoidal, half_car(scenario), scenario.half_car_contact_table)

    return check


def _half_car_section(scenario: Any) -> Any:
    return scenario.half_car


def _full_car_section(scenario: Any) -> Any:
    return scenario.full_car.half_car_params


def _nonlinear_wheelset(scenario: Any) -> VehicleModel:
    from sim_core.vehicles.nonlinear_wheelset import NonlinearWheelsetVehicle

    return NonlinearWheelsetVehicle(scenario.half_car, scenario.half_car_contact_table)


def _half_car(scenario: Any) -> VehicleModel:
    from sim_core.vehicles.half_car import HalfCarVehicle

    return HalfCarVehicle(scenario.half_car, scenario.half_car_contact_table)


def _full_car(scenario: Any) -> VehicleModel:
    from sim_core.vehicles.full_car import FullCarVehicle

    return FullCarVehicle(scenario.full_car, scenario.half_car_contact_table)


register_vehicle(
    VehicleKind(
        'linear_wheelset',
        'the linear wheelset (sections vehicle, vertical)',
        _linear_wheelset,
        _both(_without_frame, _starts_centred),
    )
)
register_vehicle(
    VehicleKind(
        'nonlinear_wheelset',
        'the leading wheelset of section half_car on its contact table',
        _nonlinear_wheelset,
        _both(_without_frame, _on_contact_table(_half_car_section)),
    )
)
register_vehicle(
    VehicleKind(
        'half_car',
        "section half_car: seed 002's Cooperrider bogie under half a car",
        _half_car,
        _on_contact_table(_half_car_section),
    )
)
register_vehicle(
    VehicleKind(
        'full_car',
        "section full_car: DYTSI's car body on two Cooperrider bogies; the sensor on "
        'full_car.measuring_wheelset',
        _full_car,
        _on_contact_table(_full_car_section),
    )
)
