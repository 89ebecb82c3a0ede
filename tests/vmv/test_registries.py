"""A vehicle and an estimator registered from this module only run through the whole pipeline.

The vehicle is a rigid wheelset that follows the track kinematically (no creep, no inertia: its
lateral displacement is the alignment a(s) and its yaw the track's slope da/ds). The estimator
integrates the measured yaw over distance, â(s) = ∫ψ ds, which for that vehicle is the alignment
itself; the raw estimate (the wheelset's displacement) is the alignment too. Nothing outside this
module knows either: the scenario, run_offline, a study task and the report take them from the
registries.
"""

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

import inverse.registry
import sim_core.vehicles
from inverse.registry import BatchEstimate, EstimatorContext, EstimatorKind, register_estimator
from sim_core import LinearWheelset, RunParams, RunRecord, VehicleHealth
from sim_core.sensor import AxleSensor
from sim_core.vehicles import (
    CriticalSpeeds,
    ModelError,
    VehicleKind,
    WheelsetLinearisation,
    register_vehicle,
)
from vmv.errors import ScenarioError
from vmv.offline import run_offline
from vmv.scenario import scenario_from_flat
from vmv.study import Task
from vmv.sweep import run_task

Array = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class RigidFollower:
    """A wheelset that follows the rails' centreline exactly (the kinematic limit)."""

    wheelset: LinearWheelset

    def simulate(self, run: RunParams, track: Any, sensor: AxleSensor) -> RunRecord:
        n, step_s = run.samples, run.period_ns * 1e-9
        stamps_ns = np.arange(n, dtype=np.int64) * run.period_ns
        s_m = run.speed_m_s * stamps_ns * 1e-9
        rails = track.sample(s_m)
        slope = np.gradient(rails.alignment_m, s_m)
        states = np.column_stack(
            [
                rails.alignment_m,
                slope,
                run.speed_m_s * slope,
                run.speed_m_s * np.gradient(slope, s_m),
            ]
        )
        vertical = np.zeros((n, 2))
        measured, vertical_measured = sensor.measure(states, vertical, step_s=step_s)
        ones = np.ones(n)
        health = VehicleHealth(
            flange_gap_m=run.flange_clearance_m + 0.5 * rails.gauge_m,
            derailment_quotient=0.0 * ones,
            creep_utilisation=0.0 * ones,
            contact_force_ratio=ones,
            critical_speed_m_s=math.inf,
            nadal_limit=1.0,
        )
        return RunRecord(
            params=run,
            stamps_ns=stamps_ns,
            s_m=s_m,
            states=states,
            measured=measured,
            vertical_states=vertical,
            vertical_measured=vertical_measured,
            rails=rails,
            health=health,
        )

    def critical_speeds(self) -> CriticalSpeeds:
        return CriticalSpeeds(math.inf)  # no creep forces, no hunting

    def estimator_vehicle(self, error: ModelError) -> WheelsetLinearisation:
        return WheelsetLinearisation(self.wheelset)


def _refuse_level(scenario: Any) -> None:
    if scenario.track.level_amplitude_m > 0:
        raise ValueError('rigid_follower has no vertical model: track.level_amplitude_m must be 0')


def _yaw_integral(
    context: EstimatorContext, lateral: Array, yaw: Array, vertical: Array
) -> BatchEstimate:
    """â(s) = ∫ψ ds by the trapezoidal rule from the first sample (on the run-in, a = 0)."""
    step = context.spacing_m
    alignment = np.concatenate([[0.0], np.cumsum(0.5 * (yaw[1:] + yaw[:-1]) * step)])
    return BatchEstimate(alignment_m=alignment, level_m=np.zeros_like(alignment))


@pytest.fixture
def registered(monkeypatch: pytest.MonkeyPatch) -> None:
    """The two kinds registered for one test (the registries restored after it)."""
    monkeypatch.setattr(sim_core.vehicles, '_KINDS', dict(sim_core.vehicles._KINDS))
    monkeypatch.setattr(inverse.registry, '_KINDS', dict(inverse.registry._KINDS))
    register_vehicle(
        VehicleKind(
            'rigid_follower',
            'a wheelset that follows the track kinematically (test)',
            lambda scenario: RigidFollower(scenario.vehicle),
            _refuse_level,
        )
    )
    register_estimator(EstimatorKind('yaw_integral', 'â = ∫ψ ds (test)', batch=_yaw_integral))


FLAT = {
    'scenario': 'rigid',
    'vehicle_model': 'rigid_follower',
    'run.distance_m': 400.0,
    'track.level_amplitude_m': 0.0,
    'track.alignment_amplitude_m': 0.004,
    'track.alignment_wavelength_m': 25.0,
    'sensor.lateral_noise_std_m': 0.0,
    'sensor.yaw_noise_std_rad': 0.0,
}


@pytest.mark.usefixtures('registered')
def test_a_registered_vehicle_and_estimator_run_through_run_offline(tmp_path: Path) -> None:
    _, report = run_offline(scenario_from_flat(FLAT), tmp_path, plots=False)
    assert report['vehicle_model'] == 'rigid_follower'
    assert report['critical_speed_m_s'] == math.inf
    assert report['dropped'] == 0
    estimators = report['estimators']
    # the follower's yaw is the track's slope: its integral is the alignment (trapezoid error
    # of a 25 m sinusoid at 0.25 m: (2π·0.25/25)²/12 ≈ 3e-4 of the amplitude)
    assert estimators['yaw_integral']['alignment']['bands']['D1']['nrmse'] < 0.01
    assert estimators['yaw_integral']['alignment']['forcing']['amplitude_ratio'] == pytest.approx(
        1.0, abs=0.01
    )
    # and the raw estimate (the wheelset's displacement) is the alignment itself, up to the
    # ripple of the kinematic family's 3 m low-pass
    assert estimators['raw']['alignment']['bands']['D1']['nrmse'] < 0.005


@pytest.mark.usefixtures('registered')
def test_a_registered_vehicle_runs_as_a_study_task() -> None:
    row = run_task(Task(index=0, labels={'speed': 30.0}, flat=FLAT))
    assert row['status'] == 'ok', row.get('error')
    assert row['yaw_integral.alignment.D1.nrmse'] < 0.01


@pytest.mark.usefixtures('registered')
def test_its_check_refuses_at_the_boundary() -> None:
    with pytest.raises(ScenarioError, match='rigid_follower has no vertical model'):
        scenario_from_flat({**FLAT, 'track.level_amplitude_m': 0.001})


def test_without_registration_the_names_are_refused() -> None:
    with pytest.raises(
        ScenarioError, match=r"vehicle_model must be one of .* got 'rigid_follower'"
    ):
        scenario_from_flat(FLAT)
