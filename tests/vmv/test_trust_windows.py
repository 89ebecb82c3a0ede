"""report.json's alignment.windows: the truth-free trust flag beside each window's D1 verdict."""

import itertools
from pathlib import Path
from typing import Any

import pytest

from inverse.trust import TrustRule
from vmv.offline import run_offline
from vmv.scenario import load_scenario, scenario_from_flat

CASES = Path(__file__).resolve().parents[2] / 'config' / 'cases'


def _report(case: str, tmp_path: Path, **changes: Any) -> dict[str, Any]:
    flat = {**load_scenario(CASES / f'{case}.yaml').flat(), **changes}
    _, report = run_offline(scenario_from_flat(flat), tmp_path, plots=False, bag=False, live=False)
    return report


@pytest.mark.slow
def test_linear_wheelset_windows_are_trusted_where_the_model_holds(tmp_path: Path) -> None:
    report = _report('german_low_30', tmp_path, **{'run.distance_m': 1100.0})
    evaluated_m = report['distance_m'] - report['evaluated_from_m']
    # the nonlinear smoother models the half car only: unavailable here, no windows
    assert 'half car' in report['estimators']['unscented_rts']['unavailable']
    assert report['estimators']['unscented_rts']['alignment']['windows'] == []
    for method, entry in report['estimators'].items():
        if 'unavailable' in entry:
            continue
        windows = entry['alignment']['windows']
        assert len(windows) == int(evaluated_m // 200.0), method
        for before, after in itertools.pairwise(windows):
            assert after['start_m'] == pytest.approx(before['end_m'])
        assert all(w['end_m'] - w['start_m'] == pytest.approx(200.0) for w in windows)
    for method in ('wiener', 'kalman_full', 'kalman_rts'):
        windows = report['estimators'][method]['alignment']['windows']
        assert all(w['trusted'] and w['verdict'] == 'pass' for w in windows), method
    # the wheelset does not follow the track: its raw displacement explains little of its yaw
    raw = report['estimators']['raw']['alignment']['windows']
    assert all(not w['trusted'] and w['verdict'] == 'fail' for w in raw)
    assert all(w['unexplained'] > 1.0 for w in raw)
    assert 'trusted if' in report['trust_rule']


@pytest.mark.slow
def test_the_nonlinear_posterior_judges_where_the_linearisation_fails(tmp_path: Path) -> None:
    """S1002 on 60E1 is nonlinear from the first millimetre: the full linear model's one-step
    predictions fail (mean NIS well above χ²(2)'s 2), the nonlinear smoother's do not (about 2),
    and its posterior, not the linear NIS, decides: its own passing windows are trusted, the
    linear estimates far from it are not, and nearly all of them fail."""
    report = _report('german_low_30_half_car_s1002', tmp_path, **{'run.distance_m': 1100.0})
    linear = []
    for method, entry in report['estimators'].items():
        windows = entry['alignment']['windows']
        assert windows, method
        assert all(w['nis_mean'] > 4.0 for w in windows), method
        assert all(w['reference_nis_mean'] < 3.0 for w in windows), method
        if method == 'unscented_rts':
            assert all(w['trusted'] and w['verdict'] == 'pass' for w in windows)
            continue
        linear += windows
        far = [w for w in windows if w['disagreement'] > TrustRule().max_disagreement]
        assert not any(w['trusted'] for w in far), method
    failing = [w for w in linear if w['verdict'] == 'fail']
    assert len(failing) >= 0.9 * len(linear)
    assert sum(not w['trusted'] for w in failing) >= 0.85 * len(failing)


@pytest.mark.slow
def test_a_method_that_cannot_model_the_run_is_reported_unavailable(tmp_path: Path) -> None:
    """Above the linearised half car's critical speed (S1002: 60.0 m/s) the full-state Kalman
    filter has no stationary model; the run is still scored by every other method."""
    report = _report(
        'true_christiansen_pipeline',
        tmp_path,
        **{
            'half_car_contact_table': '',
            'run.speed_m_s': 61.0,
            'run.distance_m': 700.0,
            'comparator.transient_s': 0.0,
            'track.alignment_amplitude_m': 0.0005,
        },
    )
    full = report['estimators']['kalman_full']
    assert 'unstable at 61 m/s' in full['unavailable']
    assert full['alignment']['windows'] == []
    assert {b['verdict'] for b in full['alignment']['bands'].values()} <= {'fail', 'no-signal'}
    assert all(b['nrmse'] is None for b in full['alignment']['bands'].values())
    kinematic = report['estimators']['kinematic']
    assert 'unavailable' not in kinematic
    assert kinematic['alignment']['bands']['D1']['nrmse'] is not None
    assert all(not w['trusted'] for w in kinematic['alignment']['windows'])  # no model check


@pytest.mark.slow
def test_a_sinusoid_the_smoothers_prior_misdescribes_is_still_trusted(tmp_path: Path) -> None:
    """Seed 002's 7.5 m, 4 mm centreline sinusoid at 30 m/s: one wavelength, far from the
    German spectrum the smoother assumes, so its innovations are larger than it predicts (mean
    NIS 3-8, above χ²(2)'s 2) although its estimate passes with a narrow posterior; the NIS limit
    of 8 keeps such windows trusted, and the raw displacement, far from the smoother, is not."""
    report = _report(
        'true_christiansen_pipeline',
        tmp_path,
        **{
            'run.speed_m_s': 30.0,
            'run.distance_m': 3600.0,
            'comparator.transient_s': 100.0,
            'track.alignment_wavelength_m': 7.5,
            'track.alignment_amplitude_m': 0.004,
            'track.gauge_amplitude_m': 0.0,
        },
    )
    smoother = report['estimators']['unscented_rts']['alignment']['windows']
    assert len(smoother) == 3
    rule = TrustRule()
    for w in smoother:
        assert 3.0 < w['reference_nis_mean'] <= rule.max_reference_nis
        assert w['reference_spread'] < 0.2
        assert w['verdict'] == 'pass'
        assert w['trusted']
    raw = report['estimators']['raw']['alignment']['windows']
    assert all(w['verdict'] == 'fail' and not w['trusted'] for w in raw)
