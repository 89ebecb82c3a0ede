"""An offline run with the streaming unscented smoother live: a divergence ends the published
estimate with the reason and the distance, never NaN."""

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import vmv.offline
from bags import StatusLevel, read_run_bag
from vmv.cli import main
from vmv.estimators import streaming_estimator
from vmv.offline import run_offline
from vmv.scenario import Scenario, load_scenario, scenario_from_flat

ROOT = Path(__file__).resolve().parents[2]


class _BrokenSensor:
    """The scenario's real ``unscented`` estimator fed a lateral reading stuck at 50 mm from
    ``broken_m`` on (a sensor failure the recording does not show)."""

    def __init__(self, scenario: Scenario, broken_m: float) -> None:
        self.inner, self.broken_m = streaming_estimator(scenario), broken_m

    @property
    def delay_m(self) -> float:
        return self.inner.delay_m

    def push(
        self, stamp_ns: int, s_m: float, lateral_m: float, yaw_rad: float, vertical_m: float
    ) -> list[Any]:
        lateral = 0.05 if s_m >= self.broken_m else lateral_m
        return self.inner.push(stamp_ns, s_m, lateral, yaw_rad, vertical_m)

    def flush(self) -> list[Any]:
        return self.inner.flush()


def test_a_diverging_live_estimate_ends_with_reason_and_distance(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    base = load_scenario(ROOT / 'config/cases/true_christiansen_pipeline.yaml')
    scenario = scenario_from_flat(
        {
            **base.flat(),
            'scenario': 'unscented_broken',
            'run.distance_m': 250.0,
            'comparator.transient_s': 1.0,
            'estimator.method': 'unscented',
            'estimator.unscented_lag_m': 5.0,
        }
    )
    monkeypatch.setattr(vmv.offline, 'streaming_estimator', lambda s: _BrokenSensor(s, 150.0))
    folder, report = run_offline(scenario, tmp_path, plots=False)
    bag = read_run_bag(folder / 'bag')
    estimate = bag.joints['/track/estimate']
    # estimates up to the failure less the lag, each finite, none after
    last_s_m = estimate.stamps_ns[-1] * 1e-9 * scenario.run.speed_m_s
    assert 140.0 < last_s_m < 150.0
    assert np.all(np.isfinite(estimate.positions[:, [0, 3]]))
    status = [
        s for _, ss in bag.diagnostics for s in ss if s.name == 'vmv/estimator/track/estimate'
    ]
    assert status[-1].level == StatusLevel.ERROR
    assert status[-1].message.startswith('unscented stopped at s = 15')
    assert 'left the contact table' in status[-1].values['stopped']
    # the report does not score the cut-short live estimate: it recomputes the method
    entry = report['estimators']['unscented']
    assert entry['source'] == 'recomputed from /vehicle/measurement'
    # the estimates never published are counted as missing on their topic, not hidden
    missing = scenario.run.samples - estimate.stamps_ns.size
    assert report['topics']['/track/estimate']['dropped'] == missing == report['dropped']
    # so does a report of the bag (the comparator's, vmv compare's): the status says it ended
    assert main(['compare', str(folder / 'bag'), '-o', str(tmp_path / 'again')]) == 0
    again = json.loads((tmp_path / 'again' / 'report.json').read_text())
    assert again['estimators']['unscented']['source'] == 'recomputed from /vehicle/measurement'


def test_a_vehicle_it_cannot_represent_is_refused_before_anything_starts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The demo's linear wheelset with ``unscented`` live: `vmv scenario --check` and `vmv run`
    (DDS, before any node starts) refuse it in one line."""
    demo = (ROOT / 'config/demo.yaml').read_text()
    path = tmp_path / 'linear.yaml'
    path.write_text(demo.replace('method: kinematic', 'method: unscented'))
    assert 'method: unscented' in path.read_text()
    for command in (['scenario', '--check', str(path)], ['run', str(path), '-o', str(tmp_path)]):
        assert main(command) == 2
        error = capsys.readouterr().err.strip()
        assert error.endswith(
            'unscented models the half car on its contact table (vehicle_model '
            'half_car or full_car); this vehicle is not one'
        ), error
        assert '\n' not in error
    assert not (tmp_path / 'demo').exists()
