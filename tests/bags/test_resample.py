"""Resampling onto the distance grid (bags/resample.py): off-grid stamps, varying speed, stops,
gaps, repeated and out-of-order stamps, against signals whose value at every s is known."""

import math

import numpy as np
import pytest
from numpy.typing import NDArray

from bags import MEASUREMENT, ODOMETRY, BagError, JointSeries, RunBag
from bags.resample import resample_run

PERIOD_NS = 8_333_333
SPEED_M_S = 30.0
SPACING_M = SPEED_M_S * PERIOD_NS * 1e-9
WAVELENGTH_M = 20.0


def _f(s_m: NDArray[np.float64]) -> NDArray[np.float64]:
    return 0.002 * np.sin(2 * math.pi * s_m / WAVELENGTH_M)


def _bag(
    meas_t_ns: NDArray[np.int64],
    meas_values: NDArray[np.float64],
    odo_t_ns: NDArray[np.int64],
    odo_s_m: NDArray[np.float64],
    odo_speed: NDArray[np.float64] | None = None,
) -> RunBag:
    series = JointSeries(
        stamps_ns=meas_t_ns,
        names=('wheelset_1/lateral',),
        positions=meas_values.reshape(-1, 1),
        velocities=np.full((meas_t_ns.size, 1), np.nan),
    )
    speed = np.full(odo_t_ns.size, SPEED_M_S) if odo_speed is None else odo_speed
    return RunBag(
        stamps_ns={MEASUREMENT.name: list(meas_t_ns), ODOMETRY.name: list(odo_t_ns)},
        joints={MEASUREMENT.name: series},
        odometry_stamps_ns=odo_t_ns,
        odometry_s_m=odo_s_m,
        odometry_speed_m_s=speed,
        diagnostics=[],
        custom_data={},
        message_counts={},
    )


def _varying_speed_run(
    distance_m: float, rate_hz: float, rng: np.random.Generator
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.float64]]:
    """(s, t) of a vehicle whose speed varies 20-40 m/s along s, sampled at ``rate_hz`` with
    0.3 ms jitter, and the speed at those samples."""
    s_fine = np.linspace(0.0, distance_m, 200_001)
    speed = SPEED_M_S + 10.0 * np.sin(2 * math.pi * s_fine / 170.0)
    t_fine = np.concatenate([[0.0], np.cumsum(np.diff(s_fine) / speed[1:])])
    t = np.arange(1e9 + 0.0, 1e9 + t_fine[-1] * 1e9, 1e9 / rate_hz)
    t = t + rng.uniform(-3e5, 3e5, t.size)
    t = t[(t >= 1e9) & (t <= 1e9 + t_fine[-1] * 1e9)]
    s = np.interp((t - 1e9) * 1e-9, t_fine, s_fine)
    return s, np.round(t).astype(np.int64), np.interp(s, s_fine, speed)


def test_a_recording_on_the_grid_is_used_as_it_is() -> None:
    t = np.arange(500, dtype=np.int64) * PERIOD_NS
    bag = _bag(t, _f(t * 1e-9 * SPEED_M_S), t, SPEED_M_S * t * 1e-9)
    resampled = resample_run(bag, PERIOD_NS, SPEED_M_S)
    assert resampled.grid.on_grid
    assert resampled.bag is bag
    np.testing.assert_array_equal(resampled.grid.time_ns, t)


def test_off_grid_stamps_at_a_varying_speed_land_on_the_distance_grid() -> None:
    rng = np.random.default_rng(3)
    _, t_meas, _ = _varying_speed_run(400.0, 97.0, rng)  # 0.21-0.41 m apart
    s_odo, t_odo, v_odo = _varying_speed_run(400.0, 50.0, rng)
    # the measurement's s is what the odometry says at its stamp (linear in time between)
    s_seen = np.interp(t_meas, t_odo, s_odo)
    bag = _bag(t_meas, _f(s_seen), t_odo, s_odo, v_odo)
    resampled = resample_run(bag, PERIOD_NS, SPEED_M_S)
    grid = resampled.grid
    assert not grid.on_grid
    assert grid.s_m[0] == pytest.approx(s_seen[s_seen >= s_odo[0]][0])
    np.testing.assert_allclose(np.diff(grid.s_m), SPACING_M, rtol=1e-9)
    values = resampled.bag.joints[MEASUREMENT.name].position('wheelset_1/lateral')
    # linear interpolation error bound: h^2/8 max|f''|, h the largest sample distance
    h = float(np.max(np.diff(s_seen)))
    bound = h**2 / 8 * 0.002 * (2 * math.pi / WAVELENGTH_M) ** 2
    finite = np.isfinite(values)
    assert finite.sum() >= grid.s_m.size - 1
    assert np.max(np.abs(values[finite] - _f(grid.s_m[finite]))) <= bound
    assert grid.gaps_m == []
    assert grid.speed_m_s[0] == pytest.approx(20.0, abs=0.1)
    assert grid.speed_m_s[2] == pytest.approx(40.0, abs=0.1)
    # the time the vehicle was at s_k, from the odometry
    np.testing.assert_allclose(grid.time_ns, np.interp(grid.s_m, s_odo, t_odo), atol=1)
    assert resampled.bag.stamps_ns[MEASUREMENT.name].tolist() == [
        k * PERIOD_NS for k in range(grid.s_m.size)
    ]


def test_a_standstill_is_averaged_into_one_sample() -> None:
    # 120 Hz at 30 m/s, a 2 s stop at s = 150 m with noise around the value there
    rng = np.random.default_rng(1)
    k = np.arange(1201)
    s = k * SPACING_M
    stop = 600
    s_rec = np.concatenate([s[: stop + 1], np.full(240, s[stop]), s[stop + 1 :]])
    t_rec = np.arange(s_rec.size, dtype=np.int64) * PERIOD_NS + 10**9
    values = _f(s_rec).copy()
    noise = rng.normal(0.0, 1e-4, 240)
    values[stop + 1 : stop + 241] += noise
    resampled = resample_run(_bag(t_rec, values, t_rec, s_rec), PERIOD_NS, SPEED_M_S)
    grid = resampled.grid
    assert grid.standstill[MEASUREMENT.name] == 240
    assert grid.s_m.size == 1201
    assert grid.gaps_m == []
    lateral = resampled.bag.joints[MEASUREMENT.name].position('wheelset_1/lateral')
    np.testing.assert_allclose(lateral[:stop], _f(grid.s_m[:stop]), atol=1e-15)
    # the stop's 241 samples, one of them exact, averaged
    assert lateral[stop] == pytest.approx(_f(s[stop : stop + 1])[0] + noise.sum() / 241, abs=1e-15)
    np.testing.assert_allclose(lateral[stop + 1 :], _f(grid.s_m[stop + 1 :]), atol=1e-15)
    # the grid's time at the stop is the arrival
    assert grid.time_ns[stop] == t_rec[stop]
    assert grid.time_ns[stop + 1] == t_rec[stop + 241]


def test_a_gap_is_bridged_and_listed() -> None:
    t = np.arange(1201, dtype=np.int64) * PERIOD_NS + 5 * 10**9
    s = (t - 5 * 10**9) * 1e-9 * SPEED_M_S
    lost = (s > 100.0) & (s < 105.0)
    resampled = resample_run(_bag(t[~lost], _f(s[~lost]), t, s), PERIOD_NS, SPEED_M_S)
    grid = resampled.grid
    assert len(grid.gaps_m) == 1
    start, end = grid.gaps_m[0]
    assert start == pytest.approx(100.0, abs=SPACING_M)
    assert end == pytest.approx(105.0, abs=SPACING_M)
    np.testing.assert_array_equal(grid.bridged, (grid.s_m > start) & (grid.s_m < end))
    lateral = resampled.bag.joints[MEASUREMENT.name].position('wheelset_1/lateral')
    inside = grid.bridged
    # linear between the samples around the gap
    expected = np.interp(grid.s_m[inside], [start, end], _f(np.array([start, end])))
    np.testing.assert_allclose(lateral[inside], expected, atol=1e-15)


def test_repeated_and_out_of_order_stamps() -> None:
    t = np.arange(400, dtype=np.int64) * PERIOD_NS + 10**9
    s = (t - 10**9) * 1e-9 * SPEED_M_S
    values = _f(s)
    # message 10 recorded three times (later copies carry other values), 20 and 21 swapped
    order = np.r_[np.arange(400), [10, 10]]
    order[[20, 21]] = [21, 20]
    copies = values[order].copy()
    copies[-2:] = 1.0
    resampled = resample_run(_bag(t[order], copies, t, s), PERIOD_NS, SPEED_M_S)
    grid = resampled.grid
    assert grid.repeated[MEASUREMENT.name] == 2
    assert grid.out_of_order[MEASUREMENT.name] == 3  # 20 after 21, both copies of 10 late
    lateral = resampled.bag.joints[MEASUREMENT.name].position('wheelset_1/lateral')
    np.testing.assert_allclose(lateral, _f(grid.s_m), atol=1e-15)


def test_messages_outside_the_odometry_and_a_reversing_vehicle() -> None:
    t = np.arange(400, dtype=np.int64) * PERIOD_NS + 10**9
    s = (t - 10**9) * 1e-9 * SPEED_M_S
    resampled = resample_run(_bag(t, _f(s), t[5:], s[5:]), PERIOD_NS, SPEED_M_S)
    assert resampled.grid.outside_odometry[MEASUREMENT.name] == 5
    assert resampled.grid.s_m[0] == s[5]
    back = s.copy()
    back[200:] = 2 * back[199] - back[200:]
    with pytest.raises(BagError, match='the vehicle reverses'):
        resample_run(_bag(t, _f(back), t, back), PERIOD_NS, SPEED_M_S)


def test_header_stamps_that_are_not_filled_are_refused() -> None:
    t = np.arange(400, dtype=np.int64) * PERIOD_NS + 10**9
    s = (t - 10**9) * 1e-9 * SPEED_M_S
    zeros = np.full(t.size, 7, dtype=np.int64)
    with pytest.raises(
        BagError, match=r'/vehicle/measurement: 399 of 400 messages repeat a header'
    ):
        resample_run(_bag(zeros, _f(s), t, s), PERIOD_NS, SPEED_M_S)
