"""Forced-response classification in seed 002's p:q vocabulary, the 0–1 test, the half car."""

import math
from pathlib import Path

import numpy as np
import pytest

from sim_core.analysis.response import ResponseClass, classify_response, zero_one_test
from sim_core.contact.table import load_rsgeo_table
from sim_core.errors import ParameterError
from sim_core.half_car import HalfCarModel, HalfCarParams, contact_from_rsgeo, static_equilibrium
from sim_core.half_car_fast import simulate_fast
from sim_core.track.sinusoidal import SinusoidalTrack

TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
LAMBDA_M = 10.0
SPACING_M = 0.25
S_M = np.arange(0.0, 1500.0, SPACING_M)
K = 2.0 * math.pi / LAMBDA_M
FORCING = 0.002 * np.sin(K * S_M + 0.3)


def _classify(y: np.ndarray, **kwargs: object) -> ResponseClass:
    options: dict[str, object] = {
        'spacing_m': SPACING_M,
        'forcing_wavelength_m': LAMBDA_M,
        'rng': np.random.default_rng(7),
    }
    options.update(kwargs)
    forcing = options.pop('forcing', FORCING)
    return classify_response(y, forcing, **options)  # type: ignore[arg-type]


def _logistic(r: float, n: int, x: float = 0.3, burn: int = 500) -> np.ndarray:
    out = np.empty(n + burn)
    for j in range(n + burn):
        x = r * x * (1.0 - x)
        out[j] = x
    return out[burn:]


def test_pure_sinusoid_is_1_1_with_exact_gain_phase_and_offset() -> None:
    y = 0.001 + 1.5 * 0.002 * np.sin(K * S_M + 0.3 - 0.4)  # 1.5 times the forcing, 0.4 rad later
    result = _classify(y, reference=FORCING)
    assert result.label == '1:1'
    assert (result.kind, result.forcing_periods, result.oscillations) == ('periodic', 1, 1)
    assert result.responds
    assert not result.chaotic
    assert result.gain == pytest.approx(1.5, abs=1e-9)
    assert result.phase_rad == pytest.approx(-0.4, abs=1e-9)  # negative: the response lags
    assert result.offset_m == pytest.approx(0.001, abs=1e-9)
    assert result.amplitude_m == pytest.approx(0.003, rel=3e-3)  # of the samples, 40 a cycle
    assert result.periodicity_error < 1e-9


def test_gain_and_phase_stay_exact_off_the_sample_grid() -> None:
    wavelength = 10.3  # 41.2 samples per cycle: the section is interpolated
    k = 2.0 * math.pi / wavelength
    forcing = 0.002 * np.sin(k * S_M)
    y = -0.0005 + 0.7 * 0.002 * np.sin(k * S_M + 0.9)
    result = _classify(y, forcing=forcing, forcing_wavelength_m=wavelength)
    assert result.label == '1:1'
    assert result.gain == pytest.approx(0.7, abs=1e-9)
    assert result.phase_rad == pytest.approx(0.9, abs=1e-9)
    assert result.offset_m == pytest.approx(-0.0005, abs=1e-8)


def test_half_forcing_wavenumber_is_2_1_with_no_gain_at_the_forcing() -> None:
    result = _classify(0.003 * np.sin(0.5 * K * S_M))  # the gauge cases of seed Fig. 6, 7(a)
    assert result.label == '2:1'
    assert result.dominant_oscillations == 1
    assert result.gain < 1e-9
    assert result.amplitude_m == pytest.approx(0.003, rel=1e-3)


@pytest.mark.parametrize('subharmonic', [0.5, 0.03])
def test_period_doubling_is_2_2(subharmonic: float) -> None:
    # seed Fig. 8(a): two forcing periods and two wheelset oscillations per repetition; even a
    # 3 % subharmonic must not pass as 1:1 when the record repeats exactly after two periods
    y = 0.003 * (np.sin(K * S_M) + subharmonic * np.sin(0.5 * K * S_M))
    result = _classify(y)
    assert result.label == '2:2'
    assert result.dominant_oscillations == 2
    assert result.return_errors[0] > 0.02
    assert result.return_errors[1] < 1e-9


@pytest.mark.parametrize(
    ('y', 'label', 'dominant'),
    [
        (np.sin(0.5 * K * S_M) + 0.3 * np.sin(1.5 * K * S_M), '2:3', 1),  # one big swing + loops
        (np.sin(1.5 * K * S_M), '2:3', 3),
        (np.sin(0.5 * K * S_M) + 0.3 * np.sin(2.5 * K * S_M), '2:5', 1),  # seed Fig. 10(e)
        (np.sin(K * S_M / 3.0) + 0.2 * np.sin(K * S_M), '3:1', 1),
    ],
)
def test_subharmonic_synchronisations(y: np.ndarray, label: str, dominant: int) -> None:
    result = _classify(0.002 * y)
    assert result.label == label
    assert result.dominant_oscillations == dominant


def test_no_response_is_its_own_outcome() -> None:
    zero = _classify(np.zeros_like(S_M))
    assert zero.kind == 'none'
    assert not zero.responds
    assert zero.period_ratio is None
    assert zero.label == 'none'
    tiny = _classify(1e-5 * np.sin(K * S_M))  # 0.5 % of the 2 mm forcing
    assert tiny.kind == 'none'
    small = _classify(4e-5 * np.sin(K * S_M))  # 2 %
    assert small.label == '1:1'
    floored = _classify(4e-5 * np.sin(K * S_M), absolute_floor_m=1e-4)
    assert floored.kind == 'none'


def test_zero_one_test_on_the_logistic_map() -> None:
    rng = np.random.default_rng(11)
    assert zero_one_test(_logistic(4.0, 2000), rng) > 0.95  # chaos
    assert abs(zero_one_test(_logistic(3.5, 2000), rng)) < 0.1  # period 4
    assert zero_one_test(np.full(500, 0.7), rng) == 0.0


def _map_driven(r: float, cycles: int) -> np.ndarray:
    # (1 + x_j) sin(k s) on cycle j: continuous, and its sections follow the logistic map
    s = np.arange(0.0, cycles * LAMBDA_M, SPACING_M)
    x = _logistic(r, cycles + 1)
    return np.asarray(0.002 * (1.0 + x[(s // LAMBDA_M).astype(int)]) * np.sin(K * s))


def test_logistic_driven_response_is_chaotic_or_period_4() -> None:
    chaotic = _map_driven(4.0, 400)
    forcing = 0.002 * np.sin(K * SPACING_M * np.arange(chaotic.size))
    result = _classify(chaotic, forcing=forcing)
    assert result.kind == 'chaotic'
    assert result.chaotic
    assert result.chaos_k > 0.9
    assert result.period_ratio is None
    periodic = _classify(_map_driven(3.5, 400), forcing=forcing)
    assert periodic.label == '4:4'
    assert not periodic.chaotic


def test_quasi_periodic_response_is_neither_periodic_nor_chaotic() -> None:
    golden = (math.sqrt(5.0) - 1.0) / 2.0  # worst approximable: no p <= 12 comes close
    s = np.arange(0.0, 3000.0, SPACING_M)
    y = 0.002 * (np.sin(K * s) + 0.5 * np.sin(golden * K * s))
    result = _classify(y, forcing=0.002 * np.sin(K * s))
    assert result.kind == 'quasi-periodic'
    assert result.period_ratio is None
    assert not result.chaotic
    assert result.chaos_k < 0.2
    assert result.gain == pytest.approx(1.0, abs=0.01)


@pytest.mark.parametrize(
    ('y', 'label'),
    [
        (np.sin(K * S_M), '1:1'),
        (np.sin(K * S_M) + 0.5 * np.sin(0.5 * K * S_M), '2:2'),
        (np.sin(0.5 * K * S_M) + 0.3 * np.sin(1.5 * K * S_M), '2:3'),
    ],
)
def test_small_noise_does_not_change_a_clear_classification(y: np.ndarray, label: str) -> None:
    noise = np.random.default_rng(3).normal(0.0, 0.01, S_M.size)  # 1 % of the amplitude
    result = _classify(0.002 * (y + noise))
    assert result.label == label


def test_a_decaying_transient_is_skipped_by_transient_m() -> None:
    transient = 0.004 * np.exp(-S_M / 60.0) * np.sin(2.0 * math.pi * S_M / 13.7)
    y = 0.001 * np.sin(K * S_M) + transient
    assert _classify(y).kind == 'quasi-periodic'  # not yet periodic from the start
    assert _classify(y, transient_m=900.0).label == '1:1'


@pytest.mark.parametrize(
    ('kwargs', 'match'),
    [
        ({'transient_m': 1300.0}, 'record too short'),
        ({'max_periods': 100}, 'need at least 2·max_periods = 200'),
        ({'spacing_m': 0.0}, 'spacing_m must be > 0'),
        ({'forcing_wavelength_m': -1.0}, 'forcing_wavelength_m must be > 0'),
        ({'forcing_wavelength_m': 1.0}, 'at least 8 samples'),
        ({'forcing': np.zeros(10)}, 'forcing must have 6000 samples'),
        ({'forcing': np.zeros_like(S_M)}, 'forcing has no component'),
        ({'reference': np.zeros(3)}, 'reference must have 6000 samples'),
        ({'reference': math.nan}, 'reference must be finite'),
        ({'max_periods': 0}, 'max_periods must be an integer >= 1'),
        ({'tolerance': 1.5}, r'tolerance must be in \(0, 1\)'),
        ({'rng': 42}, 'rng must be a numpy.random.Generator'),
    ],
)
def test_bad_input_is_refused_at_the_door(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        _classify(np.sin(K * S_M), **kwargs)


def test_non_finite_response_names_the_sample() -> None:
    y = np.sin(K * S_M)
    y[17] = math.inf
    with pytest.raises(ParameterError, match='response must be finite, got inf at sample 17'):
        _classify(y)
    with pytest.raises(ParameterError, match='response must be one-dimensional'):
        _classify(np.ones((3, 3)))


def test_result_object_is_validated() -> None:
    with pytest.raises(ParameterError, match='kind must be one of'):
        ResponseClass(
            kind='wobbly', period_ratio=None, forcing_periods=None, oscillations=None,
            dominant_oscillations=None, gain=0.0, phase_rad=0.0, amplitude_m=0.0, offset_m=0.0,
            chaos_k=0.0, periodicity_error=0.0, return_errors=(), cycles=24,
        )  # fmt: skip
    with pytest.raises(ParameterError, match='set exactly when kind is periodic'):
        ResponseClass(
            kind='periodic', period_ratio=None, forcing_periods=None, oscillations=None,
            dominant_oscillations=None, gain=0.0, phase_rad=0.0, amplitude_m=0.0, offset_m=0.0,
            chaos_k=0.0, periodicity_error=0.0, return_errors=(), cycles=24,
        )  # fmt: skip


@pytest.fixture(scope='module')
def half_car() -> HalfCarModel:
    return HalfCarModel.build(HalfCarParams(), contact_from_rsgeo(load_rsgeo_table(TABLE)))


def _half_car_run(model: HalfCarModel, track: SinusoidalTrack, distance_m: float) -> np.ndarray:
    x0 = static_equilibrium(model, 30.0)
    run = simulate_fast(model, track, speed_m_s=30.0, distance_m=distance_m, x0=x0)
    assert run.completed
    return np.asarray(run.states[:, 0])  # wheelset_1/lateral


def test_half_car_gauge_15_m_is_an_offset_2_2_period_doubling(half_car: HalfCarModel) -> None:
    # seed 002 Fig. 8(a): V = 30 m/s, gauge wavelength 15 m, left rail 5 mm: 'a period doubling,
    # which results in a period 2:2 motion', off-set from the centreline. The symmetric motion is
    # unstable: y grows from rounding (1e-9 m at 300 m) to an offset 2:2 motion by s ≈ 1500 m.
    track = SinusoidalTrack(
        alignment_amplitude_m=0.0, gauge_wavelength_m=15.0, gauge_amplitude_m=0.010
    )
    y = _half_car_run(half_car, track, 3000.0)
    rails = track.sample(SPACING_M * np.arange(y.size))
    left_rail = rails.alignment_m + 0.5 * rails.gauge_m
    result = _classify(
        y, forcing=left_rail, forcing_wavelength_m=15.0, reference=rails.alignment_m,
        transient_m=1500.0,
    )  # fmt: skip
    assert result.label == '2:2'
    assert result.return_errors[0] > 0.02  # not 1:1
    assert abs(result.offset_m) > 1e-3
    assert result.amplitude_m < 0.005  # smaller than the left rail's 5 mm


def test_half_car_centreline_10_m_1_mm_is_1_1_in_antiphase(half_car: HalfCarModel) -> None:
    # seed 002 Fig. 4(a): 1:1, the wheelset amplitude smaller than the 1 mm disturbance, phase lag π
    track = SinusoidalTrack(alignment_wavelength_m=10.0, alignment_amplitude_m=0.001)
    y = _half_car_run(half_car, track, 1500.0)
    centreline = track.alignment_m(SPACING_M * np.arange(y.size))
    result = _classify(y, forcing=centreline, reference=centreline, transient_m=300.0)
    assert result.label == '1:1'
    assert result.gain < 1.0
    assert abs(result.phase_rad) > 0.9 * math.pi
    assert abs(result.offset_m) < 1e-6
