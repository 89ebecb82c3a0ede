"""Runs of any length: chunked simulation, section-by-section reports and their pooling."""

import json
import math
from itertools import pairwise
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.signal import csd, welch

import vmv.offline
from bags import TOPICS, clock_cdr, joints_cdr, odometry_cdr, read_run_bag
from inverse.metrics import BANDS, VerdictRule, band_entry, band_pass, band_sums, band_table
from sim_core.run import simulate_run, simulate_run_chunks
from sim_core.sensor import AxleSensor
from vmv import scenario_from_flat
from vmv.grid_span import section_windows
from vmv.messages import step_messages, step_records
from vmv.offline import run_offline

_NOISY = {
    'sensor.lateral_noise_std_m': 5e-5,
    'sensor.yaw_noise_std_rad': 5e-6,
    'sensor.vertical_noise_std_m': 2e-5,
}


def _scenario(**flat: Any) -> Any:
    return scenario_from_flat(
        {'scenario': 'sections', 'run.distance_m': 2000.0, 'track.alignment_wavelength_m': 20.0}
        | _NOISY
        | flat
    )


def _whole_and_chunks(scenario: Any, chunk: int) -> tuple[Any, list[Any]]:
    args = (
        scenario.run,
        scenario.track_input(),
        scenario.vehicle,
        scenario.sensor,
        scenario.vertical_wheelset(),
    )
    return simulate_run(*args), list(simulate_run_chunks(*args, chunk))


@pytest.mark.parametrize('chunk', [2, 997, 3000, 10_000])
def test_a_run_simulated_in_chunks_is_the_run_simulated_at_once(chunk: int) -> None:
    # every error of the sensor model on: noise, bias, drift, odometry scale wander and noise
    scenario = _scenario(
        **{
            'run.distance_m': 500.0,
            'sensor.lateral_bias_m': 1e-4,
            'sensor.lateral_drift_m_per_sqrt_s': 2e-4,
            'sensor.lateral_drift_std_m': 1e-3,
            'sensor.yaw_drift_rad_per_sqrt_s': 1e-5,
            'sensor.yaw_drift_std_rad': 3e-5,
            'sensor.odometry_scale_error': 0.005,
            'sensor.odometry_scale_drift_std': 0.002,
            'sensor.odometry_noise_std_m': 1e-3,
            'track.level_amplitude_m': 0.001,
        }
    )
    whole, chunks = _whole_and_chunks(scenario, chunk)
    assert sum(c.samples for c in chunks) == whole.samples
    for name in ('stamps_ns', 's_m', 'measured_s_m', 'measured_speed_m_s'):
        np.testing.assert_array_equal(
            np.concatenate([getattr(c, name) for c in chunks]), getattr(whole, name)
        )
    # the same arithmetic, step for step: equal to rounding of the compiled loop
    for name in ('states', 'measured', 'vertical_states', 'vertical_measured'):
        joined = np.concatenate([getattr(c, name) for c in chunks])
        np.testing.assert_allclose(joined, getattr(whole, name), rtol=0, atol=1e-15)
    # the noise is drawn from the same streams: measured minus true is the same sequence
    noise = np.concatenate([c.measured - c.states for c in chunks])
    np.testing.assert_allclose(noise, whole.measured - whole.states, rtol=0, atol=1e-15)


def test_the_chunked_sensor_draws_the_whole_run_sensor_numbers() -> None:
    sensor = AxleSensor(lateral_noise_std_m=1e-4, vertical_noise_std_m=1e-5, seed=7)
    n = 1234
    states, heave = np.zeros((n, 4)), np.zeros((n, 2))
    lateral, vertical = sensor.measure(states, heave)
    from sim_core.sensor_stream import SensorStream

    stream = SensorStream(sensor, n, 0.01)
    parts = [stream.measure(states[a : a + 100], heave[a : a + 100]) for a in range(0, n, 100)]
    np.testing.assert_array_equal(np.concatenate([p[0] for p in parts]), lateral)
    np.testing.assert_array_equal(np.concatenate([p[1] for p in parts]), vertical)


def test_step_messages_are_the_step_records_encoded() -> None:
    scenario = _scenario(**{'run.distance_m': 100.0})
    record = scenario.simulate()
    messages = step_messages(record)
    for k in (0, 1, record.samples // 2, record.samples - 1):
        measurement, odometry, state, truth = step_records(record, k)
        expected = (
            clock_cdr(measurement.stamp_ns),
            joints_cdr(measurement),
            odometry_cdr(odometry),
            joints_cdr(state),
            joints_cdr(truth),
        )
        assert tuple(topic[k] for topic in messages) == expected


def test_band_metrics_are_the_textbook_formulas() -> None:
    # an independent computation of DESIGN.md's B from the band-passed signals and Welch spectra
    rng = np.random.default_rng(3)
    spacing, n = 0.25, 6000
    s = np.arange(n) * spacing
    truth = 1e-3 * np.sin(2 * np.pi * s / 20.0) + 1e-4 * rng.standard_normal(n)
    estimate = 0.9 * np.roll(truth, 3) + 1e-4 * rng.standard_normal(n)
    table = band_table(truth, estimate, spacing, BANDS, VerdictRule())
    nperseg = round(280.0 / spacing)
    k, sxy = csd(truth, estimate, fs=1 / spacing, nperseg=nperseg, detrend='linear')
    _, sxx = welch(truth, fs=1 / spacing, nperseg=nperseg, detrend='linear')
    _, syy = welch(estimate, fs=1 / spacing, nperseg=nperseg, detrend='linear')
    for name, (short, long) in BANDS.items():
        xt, xe = band_pass(truth, spacing, short, long), band_pass(estimate, spacing, short, long)
        band = (k >= 1 / long) & (k <= 1 / short)
        cross = sxy[band].sum()
        entry = table[name]
        assert entry['rms_error_m'] == pytest.approx(np.sqrt(np.mean((xe - xt) ** 2)), rel=1e-12)
        assert entry['nrmse'] == pytest.approx(
            np.sqrt(np.mean((xe - xt) ** 2)) / np.sqrt(np.mean(xt**2)), rel=1e-12
        )
        assert entry['correlation'] == pytest.approx(
            np.mean(xt * xe) / (np.std(xt) * np.std(xe)), rel=1e-9
        )
        assert entry['gain'] == pytest.approx(abs(cross) / sxx[band].sum(), rel=1e-12)
        assert entry['coherence'] == pytest.approx(
            abs(cross) ** 2 / (sxx[band].sum() * syy[band].sum()), rel=1e-12
        )


def test_pooled_band_sums_average_the_sections_spectra_by_segment() -> None:
    rng = np.random.default_rng(4)
    spacing = 0.25
    parts = []
    for n in (4000, 5000):
        s = np.arange(n) * spacing
        truth = 1e-3 * np.sin(2 * np.pi * s / 17.0) + 1e-4 * rng.standard_normal(n)
        parts.append((truth, truth + 2e-4 * rng.standard_normal(n)))
    pooled = [band_sums(t, e, spacing, {'D1': BANDS['D1']})['D1'] for t, e in parts]
    entry = band_entry(pooled[0] + pooled[1], VerdictRule())
    # independent: squares summed over both records' band-passed signals; Welch spectra of the
    # records averaged with the number of segments each has (1120-sample segments, half overlap)
    xt = [band_pass(t, spacing, 3.0, 25.0) for t, _ in parts]
    xe = [band_pass(e, spacing, 3.0, 25.0) for _, e in parts]
    error = np.sqrt(sum(np.sum((b - a) ** 2) for a, b in zip(xt, xe, strict=True)) / 9000)
    assert entry['rms_error_m'] == pytest.approx(error, rel=1e-12)
    nperseg, weights, spectra = 1120, [], []
    for t, e in parts:
        weights.append((t.size - nperseg // 2) // (nperseg // 2))
        k, sxy = csd(t, e, fs=4.0, nperseg=nperseg, detrend='linear')
        _, sxx = welch(t, fs=4.0, nperseg=nperseg, detrend='linear')
        band = (k >= 1 / 25.0) & (k <= 1 / 3.0)
        spectra.append((sxy[band].sum(), sxx[band].sum()))
    cross = sum(w * c for w, (c, _) in zip(weights, spectra, strict=True)) / sum(weights)
    auto = sum(w * a for w, (_, a) in zip(weights, spectra, strict=True)) / sum(weights)
    assert weights == [6, 7]
    assert entry['gain'] == pytest.approx(abs(cross) / auto, rel=1e-12)


def test_sections_tile_the_evaluated_record() -> None:
    # 10 km sections: a run shorter than 1.5 sections is one, a longer one is cut at 10 km
    assert len(section_windows(59_999, 160, 0.25, 10_000.0)) == 1
    assert len(section_windows(60_001, 160, 0.25, 10_000.0)) == 2
    sections = section_windows(400_001, 160, 0.25, 10_000.0)
    assert len(sections) == 10
    assert (sections[0].first, sections[0].window_first) == (160, 0)
    assert all(a.stop == b.first for a, b in pairwise(sections))
    assert (sections[-1].stop, sections[-1].window_stop) == (400_001, 400_001)
    assert (sections[3].window_first, sections[3].window_stop) == (120_000 - 600, 160_000 + 600)


def test_a_run_simulated_in_small_chunks_reports_the_same(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    scenario = _scenario(**{'run.distance_m': 800.0})
    _, whole = run_offline(scenario, tmp_path / 'whole', plots=False)
    monkeypatch.setattr(vmv.offline, 'chunk_samples', lambda _: 360)
    folder, chunked = run_offline(scenario, tmp_path / 'chunked', plots=False)
    _assert_close(chunked, whole, rel=1e-9)
    # and its bag holds every sample of every grid topic once, as recorded at once
    bag = read_run_bag(folder / 'bag')
    for topic in TOPICS:
        if topic.on_grid:
            assert bag.message_counts[topic.name] == whole['samples']


def _assert_close(a: Any, b: Any, rel: float, path: str = '') -> None:
    if isinstance(a, dict):
        assert set(a) == set(b), path
        for key in a:
            _assert_close(a[key], b[key], rel, f'{path}/{key}')
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _assert_close(x, y, rel, f'{path}[{i}]')
    elif isinstance(a, float) and not isinstance(b, bool):
        if math.isnan(a):
            assert math.isnan(b), path
        else:
            assert a == pytest.approx(b, rel=rel, abs=1e-15), path
    else:
        assert a == b, path


@pytest.fixture(scope='module')
def sectioned(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], dict[str, Any]]:
    out = tmp_path_factory.mktemp('sectioned')
    scenario = _scenario()
    _, whole = run_offline(scenario, out / 'one', plots=False, bag=False, live=False)
    cut = _scenario(**{'comparator.section_m': 500.0})
    _, sections = run_offline(cut, out / 'four', plots=False, bag=False, live=False)
    return whole, sections


def test_a_long_run_reports_its_sections_and_their_pooled_figures(
    sectioned: tuple[dict[str, Any], dict[str, Any]],
) -> None:
    whole, report = sectioned
    assert 'sections' not in whole
    sections = report['sections']
    assert len(sections) == 4
    assert report['section_m'] == 500.0
    assert sections[0]['start_m'] == report['evaluated_from_m']
    assert all(a['end_m'] == pytest.approx(b['start_m']) for a, b in pairwise(sections))
    for method, entry in report['estimators'].items():
        for band, overall in entry['alignment']['bands'].items():
            parts = [s['estimators'][method]['alignment']['bands'][band] for s in sections]
            # the pooled truth RMS is the RMS over all sections' samples
            lengths = [s['end_m'] - s['start_m'] for s in sections]
            pooled = math.sqrt(
                sum(w * p['truth_rms_m'] ** 2 for w, p in zip(lengths, parts, strict=True))
                / sum(lengths)
            )
            assert overall['truth_rms_m'] == pytest.approx(pooled, rel=2e-3), (method, band)
        windows = entry['alignment']['windows']
        assert [w['start_m'] for w in windows] == sorted(w['start_m'] for w in windows)


def test_estimating_section_by_section_changes_no_verdict(
    sectioned: tuple[dict[str, Any], dict[str, Any]],
) -> None:
    # the estimators see a margin either side of each section: their errors are the whole run's
    whole, report = sectioned
    for method in ('raw', 'kinematic', 'wiener', 'kalman', 'kalman_rts', 'kalman_full'):
        one = whole['estimators'][method]['alignment']['bands']['D1']
        four = report['estimators'][method]['alignment']['bands']['D1']
        assert four['verdict'] == one['verdict'], method
        assert four['nrmse'] == pytest.approx(one['nrmse'], rel=0.05), method
        assert four['coherence'] == pytest.approx(one['coherence'], abs=0.01), method


def test_compare_of_a_long_bag_scores_it_in_the_same_sections(tmp_path: Path) -> None:
    from vmv.cli import main

    scenario = _scenario(**{'run.distance_m': 1500.0, 'comparator.section_m': 500.0})
    folder, report = run_offline(scenario, tmp_path, plots=False)
    assert len(report['sections']) == 3
    assert main(['compare', str(folder / 'bag'), '-o', str(tmp_path / 'again')]) == 0
    again = json.loads((tmp_path / 'again' / 'report.json').read_text())
    _assert_close(again['sections'], report['sections'], rel=1e-12)
    _assert_close(again['estimators'], report['estimators'], rel=1e-12)
