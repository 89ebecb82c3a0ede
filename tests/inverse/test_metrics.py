"""Band metrics, verdicts and response classification on signals with known answers."""

import math

import numpy as np
import pytest

from inverse import MetricsError
from inverse.metrics import (
    BANDS,
    VerdictRule,
    band_metrics,
    band_pass,
    section_std,
    sinusoid_amplitude,
    window_verdicts,
)

SPACING = 0.25
S = SPACING * np.arange(4800)


def _truth() -> np.ndarray:
    return 0.002 * np.sin(2 * math.pi * S / 20.0) + 0.001 * np.sin(2 * math.pi * S / 5.0 + 1.0)


def test_perfect_estimate_passes_with_unit_gain_and_coherence() -> None:
    truth = _truth()
    metrics = band_metrics(truth, truth.copy(), SPACING, BANDS['D1'], VerdictRule())
    assert metrics['rms_error_m'] == pytest.approx(0.0, abs=1e-15)
    assert metrics['gain'] == pytest.approx(1.0)
    assert metrics['coherence'] == pytest.approx(1.0)
    assert metrics['correlation'] == pytest.approx(1.0)
    assert metrics['verdict'] == 'pass'


def test_gain_and_phase_of_a_scaled_and_delayed_estimate() -> None:
    truth = 0.002 * np.sin(2 * math.pi * S / 20.0)
    delay_m = 2.0
    estimate = 0.6 * 0.002 * np.sin(2 * math.pi * (S - delay_m) / 20.0)
    metrics = band_metrics(truth, estimate, SPACING, BANDS['15-25'], VerdictRule())
    assert metrics['gain'] == pytest.approx(0.6, rel=0.01)
    assert metrics['phase_rad'] == pytest.approx(-2 * math.pi * delay_m / 20.0, abs=0.01)
    assert metrics['verdict'] == 'fail'  # gain below 0.8 and phase beyond 30 deg


def test_band_without_truth_content_is_no_signal() -> None:
    truth = 0.002 * np.sin(2 * math.pi * S / 20.0)
    rng = np.random.default_rng(0)
    estimate = truth + 1e-5 * rng.standard_normal(S.size)
    assert (
        band_metrics(truth, estimate, SPACING, BANDS['3-8'], VerdictRule())['verdict']
        == 'no-signal'
    )
    assert (
        band_metrics(truth, estimate, SPACING, BANDS['15-25'], VerdictRule())['verdict'] == 'pass'
    )


def test_window_verdicts_judge_the_records_band_not_the_windows_leakage() -> None:
    windows = [slice(k * 800, (k + 1) * 800) for k in range(6)]  # 200 m each
    outside = 0.004 * np.sin(2 * math.pi * S / 30.0)  # 30 m: D2, 40 whole cycles in the record
    window_d1 = [float(np.std(band_pass(outside[w], SPACING, *BANDS['D1']))) for w in windows]
    assert min(window_d1) > 0.25 * float(np.std(outside))  # a window alone leaks it into D1
    verdicts = window_verdicts(outside, 0.5 * outside, SPACING, windows, VerdictRule())
    assert verdicts == ['no-signal'] * 6
    inside = 0.004 * np.sin(2 * math.pi * S / 10.0)
    assert window_verdicts(inside, 0.9 * inside, SPACING, windows, VerdictRule()) == ['pass'] * 6
    assert window_verdicts(inside, 0.5 * inside, SPACING, windows, VerdictRule()) == ['fail'] * 6
    late = inside.copy()
    late[2400:3200] = np.roll(late[2400:3200], 20)  # 5 m of delay in the fourth window: 180 deg
    verdicts = window_verdicts(inside, late, SPACING, windows, VerdictRule())
    assert verdicts[3] == 'fail'
    assert verdicts[0] == verdicts[5] == 'pass'


def test_uncorrelated_estimate_fails_on_coherence() -> None:
    rng = np.random.default_rng(1)
    truth, estimate = rng.standard_normal(S.size) * 1e-3, rng.standard_normal(S.size) * 1e-3
    metrics = band_metrics(truth, estimate, SPACING, BANDS['D1'], VerdictRule())
    assert metrics['coherence'] < 0.1
    assert metrics['verdict'] == 'fail'


def test_sinusoid_amplitude_recovers_amplitude_and_phase() -> None:
    x = 0.003 * np.cos(2 * math.pi * S / 12.0 + 0.4) + 0.001
    X = sinusoid_amplitude(x, S, 12.0)
    assert abs(X) == pytest.approx(0.003, rel=1e-9)
    assert np.angle(X) == pytest.approx(0.4, abs=1e-9)


def test_metrics_refuse_mismatched_or_short_input() -> None:
    with pytest.raises(MetricsError, match='equal length'):
        band_metrics(np.zeros(100), np.zeros(99), SPACING, BANDS['D1'], VerdictRule())
    with pytest.raises(MetricsError, match='at least 64 samples'):
        band_metrics(np.zeros(10), np.zeros(10), SPACING, BANDS['D1'], VerdictRule())
    with pytest.raises(MetricsError, match='finite'):
        band_metrics(np.full(100, np.nan), np.zeros(100), SPACING, BANDS['D1'], VerdictRule())


def test_section_std_sees_a_local_error_in_one_section() -> None:
    rng = np.random.default_rng(4)
    truth = band_pass(rng.standard_normal(S.size) * 1e-3, SPACING, 3.0, 25.0)
    estimate = truth.copy()
    estimate[1000:1400] *= 1.5  # 100 m of the second 200 m section overestimated by half
    sections = section_std(truth, estimate, SPACING)
    assert len(sections['truth_std_m']) == S.size // 800
    errors = np.abs(np.array(sections['estimate_std_m']) - np.array(sections['truth_std_m']))
    assert int(np.argmax(errors)) == 1
    assert sections['max_relative_std_error'] > 0.2
    perfect = section_std(truth, truth, SPACING)
    assert perfect['max_std_error_m'] < 1e-12
