"""Nonlinear inversion against the half car: identifiability, seed 002's non-uniqueness, errors."""

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from inverse.nonlinear import InversionOptions, WindowProblem, invert_window
from inverse.nonlinear_verdict import InversionError, covariance_std
from inverse.nonlinear_window import AxleMeasurement, candidate_wavelengths, window_parameters
from sim_core.contact.table import load_rsgeo_table
from sim_core.half_car import HalfCarModel, HalfCarParams, contact_from_rsgeo, static_equilibrium
from sim_core.half_car_fast import simulate_fast
from sim_core.track.sinusoidal import SinusoidalTrack

TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
SPEED_M_S = 30.0
SIGMA = 1e-4  # 0.1 mm and 0.1 mrad of white sensor noise


@pytest.fixture(scope='module')
def model() -> HalfCarModel:
    return HalfCarModel.build(HalfCarParams(), contact_from_rsgeo(load_rsgeo_table(TABLE)))


def _measure(
    model: HalfCarModel, track: SinusoidalTrack, distance_m: float, seed: int
) -> tuple[AxleMeasurement, np.ndarray]:
    """What the instrumented axle sees (absolute y and ψ plus noise), and the true y."""
    x0 = static_equilibrium(model, SPEED_M_S)
    run = simulate_fast(model, track, speed_m_s=SPEED_M_S, distance_m=distance_m, x0=x0)
    assert run.completed
    rng = np.random.default_rng(seed)
    noise = SIGMA * rng.standard_normal((run.s_m.size, 2))
    measurement = AxleMeasurement(
        s_m=run.s_m, lateral_m=run.states[:, 0] + noise[:, 0],
        yaw_rad=run.states[:, 3] + noise[:, 1], lateral_std_m=SIGMA, yaw_std_rad=SIGMA,
        speed_m_s=SPEED_M_S,
    )  # fmt: skip
    return measurement, run.states[:, 0]


def _amplitude(params: np.ndarray, component: int) -> float:
    return math.hypot(params[2 * component], params[2 * component + 1])


def test_a_responding_centreline_is_recovered_uniquely_within_its_uncertainty(
    model: HalfCarModel,
) -> None:
    track = SinusoidalTrack(alignment_wavelength_m=20.0, alignment_amplitude_m=0.003)
    measurement, _ = _measure(model, track, 240.0, seed=1)
    options = InversionOptions(window_m=40.0, starts=3, seed=5, max_nfev=12)
    result = invert_window(model, measurement, options, s_start_m=200.0, wavelengths_m=(20.0,))
    truth = window_parameters(track, result.s_centre_m)
    best = result.best
    assert result.unique
    assert result.verdict.consistent
    assert result.verdict.not_determined == ()
    # every parameter, the wavelength included, within 3 of its stated standard deviations
    assert np.all(np.abs(best.params_m - truth) <= 3.0 * best.std_m)
    assert np.all(best.std_m[:4] < 1e-4)  # tens of micrometres: well determined
    # all three starts reach the same solution, and the straight track is far outside
    fitted = [s for s in result.solutions if s.start >= 0]
    assert len(fitted) == 3
    assert all(s.chi2 - best.chi2 <= result.verdict.delta_chi2 for s in fitted)
    straight = next(s for s in result.solutions if s.start < 0)
    assert straight.chi2 - best.chi2 > 1e3
    # at the noise level: 2C* is a χ²(N - P) draw
    assert 0.8 < best.rms_residual < 1.2
    problem = WindowProblem(model=model, measurement=measurement, options=options, s_start_m=200)
    assert 2.0 * (problem.cost(truth) - best.cost) <= result.verdict.delta_chi2
    assert result.simulator_calls > 3 * 6


def test_a_gauge_the_wheelset_does_not_answer_is_flagged_non_unique(model: HalfCarModel) -> None:
    # seed 002, Fig. 7: gauge at 10 m, left rail ±5 mm (gauge ±10 mm), 30 m/s: no response
    track = SinusoidalTrack(
        alignment_amplitude_m=0.0, gauge_wavelength_m=10.0, gauge_amplitude_m=0.01
    )
    measurement, true_lateral = _measure(model, track, 200.0, seed=2)
    assert np.max(np.abs(true_lateral)) < 1e-9  # the symmetric vehicle stays centred
    assert candidate_wavelengths(measurement.part(slice(640, 800))) == ()  # nothing to see
    options = InversionOptions(window_m=40.0, starts=3, seed=3, max_nfev=12)
    result = invert_window(model, measurement, options, s_start_m=160.0, wavelengths_m=(10.0,))
    verdict = result.verdict
    assert not result.unique
    assert {'gauge_sin_m', 'gauge_cos_m'} & set(verdict.not_determined)
    amplitudes = [_amplitude(s.params_m, 1) for s in verdict.alternatives]
    # the perfect track and a disturbed one explain the measurement equally well
    assert min(amplitudes) < options.tolerance_m
    assert max(amplitudes) > 2e-3
    assert all(s.chi2 - result.best.chi2 <= verdict.delta_chi2 for s in verdict.alternatives)
    problem = WindowProblem(model=model, measurement=measurement, options=options, s_start_m=160)
    truth = window_parameters(track, result.s_centre_m)
    assert 2.0 * (problem.cost(truth) - result.best.cost) <= verdict.delta_chi2


def test_covariance_std_is_one_over_the_column_norm_and_infinite_without_information() -> None:
    jac = np.zeros((50, 3))
    jac[:25, 0] = 2.0  # ‖column‖ = 10
    jac[25:, 1] = 0.4  # ‖column‖ = 2
    std = covariance_std(jac)
    np.testing.assert_allclose(std[:2], [0.1, 0.5], rtol=1e-12)
    assert std[2] == math.inf


def test_candidate_wavelengths_find_the_line_and_see_none_in_noise() -> None:
    rng = np.random.default_rng(7)
    s = np.arange(0.0, 40.0, 0.25)
    line = 2e-3 * np.sin(2 * math.pi * s / 12.5 + 0.3)

    def measurement(y: np.ndarray) -> AxleMeasurement:
        return AxleMeasurement(
            s_m=s, lateral_m=y + SIGMA * rng.standard_normal(s.size),
            yaw_rad=SIGMA * rng.standard_normal(s.size), lateral_std_m=SIGMA,
            yaw_std_rad=SIGMA, speed_m_s=SPEED_M_S,
        )  # fmt: skip

    found = candidate_wavelengths(measurement(line))
    assert found[0] == pytest.approx(12.5, rel=2e-3)
    assert found[1] == pytest.approx(12.5 / 2, rel=2e-3)
    assert len(found) == 2  # 25 m would not fit twice into the 40 m window
    assert candidate_wavelengths(measurement(np.zeros_like(s))) == ()


def test_bad_input_is_refused_with_the_field_named(model: HalfCarModel) -> None:
    s = np.arange(0.0, 60.0, 0.25)
    good: dict[str, Any] = {
        's_m': s, 'lateral_m': np.zeros_like(s), 'yaw_rad': np.zeros_like(s),
        'lateral_std_m': SIGMA, 'yaw_std_rad': SIGMA, 'speed_m_s': SPEED_M_S,
    }  # fmt: skip
    with pytest.raises(InversionError, match=r'lateral_m must be finite, got nan at sample 3'):
        AxleMeasurement(**good | {'lateral_m': np.where(np.arange(s.size) == 3, np.nan, 0.0)})
    with pytest.raises(InversionError, match=r'speed_m_s must be a finite number > 0, got 0.0'):
        AxleMeasurement(**good | {'speed_m_s': 0.0})
    with pytest.raises(InversionError, match=r'lateral_std_m must be a finite number > 0'):
        AxleMeasurement(**good | {'lateral_std_m': 0.0})
    with pytest.raises(InversionError, match='uniformly spaced'):
        AxleMeasurement(**good | {'s_m': s**1.01})
    measurement = AxleMeasurement(**good)
    with pytest.raises(InversionError, match=r'too short for wavelength 20 m'):
        invert_window(model, measurement, InversionOptions(window_m=30.0), wavelengths_m=(20.0,))
    with pytest.raises(InversionError, match=r'window_m must cover at least 20 samples'):
        invert_window(model, measurement, InversionOptions(window_m=2.0), wavelengths_m=(1.0,))
    with pytest.raises(InversionError, match=r'not inside the measurement'):
        invert_window(model, measurement, s_start_m=40.0, wavelengths_m=(10.0,))
    with pytest.raises(InversionError, match=r'components must be a non-empty subset'):
        InversionOptions(components=('level',))
    with pytest.raises(InversionError, match=r'starts must be an integer >= 1, got 0'):
        InversionOptions(starts=0)
