"""The simulator's Y/Q diagnostic flags at the vehicle's own Nadal limit, the one its run stops at."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from bags import StatusLevel
from vmv.messages import health_statuses
from vmv.scenario import load_scenario, scenario_from_flat

CASES = Path(__file__).resolve().parents[2] / 'config' / 'cases'


def _nadal(flange_angle_rad: float, mu: float) -> float:
    """Nadal's formula, written out here: (tan δ - μ) / (1 + μ tan δ)."""
    t = math.tan(flange_angle_rad)
    return (t - mu) / (1.0 + mu * t)


def _level(record: object, quotient: float) -> int:
    health = dataclasses.replace(
        record.health,  # type: ignore[attr-defined]
        derailment_quotient=np.full_like(record.health.derailment_quotient, quotient),  # type: ignore[attr-defined]
    )
    changed = dataclasses.replace(record, health=health)  # type: ignore[type-var]
    status = next(
        s
        for s in health_statuses(changed, 0, changed.samples)
        if s.name.endswith('derailment_quotient')
    )
    return int(status.level)


def test_the_linear_wheelset_is_flagged_at_nadal_for_a_70_degree_flange() -> None:
    scenario = scenario_from_flat({'run.distance_m': 60.0})
    record = scenario.simulate()
    limit = _nadal(math.radians(70.0), scenario.vehicle.friction_coefficient)
    assert record.health.nadal_limit == pytest.approx(limit, rel=1e-12)
    assert limit == pytest.approx(1.839, abs=1e-3)  # μ = 0.15: well above EN 14363's 0.8 margin
    assert _level(record, 0.99 * limit) == int(StatusLevel.OK)
    assert _level(record, 1.01 * limit) == int(StatusLevel.ERROR)


def test_the_half_car_is_flagged_where_its_compiled_run_stops() -> None:
    scenario = load_scenario(CASES / 'true_christiansen_pipeline.yaml')
    scenario = scenario_from_flat({**scenario.flat(), 'run.distance_m': 60.0})
    record = scenario.simulate()
    model = scenario.build_vehicle().model  # type: ignore[attr-defined]
    limit = _nadal(model.contact.flange_angle_rad, scenario.half_car.friction_coefficient)
    assert record.health.nadal_limit == pytest.approx(limit, rel=1e-12)
    assert model.nadal_limit == record.health.nadal_limit  # the simulator's stop criterion
    assert _level(record, 0.99 * limit) == int(StatusLevel.OK)
    assert _level(record, 1.01 * limit) == int(StatusLevel.ERROR)
