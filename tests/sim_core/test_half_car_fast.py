"""The compiled half-car integrator against the solve_ivp reference, and its stopping events."""

from pathlib import Path

import numpy as np
import pytest

from sim_core.contact.geometry import build_contact_geometry
from sim_core.contact.profiles import rail_60e1, wheel_s1002
from sim_core.contact.table import load_rsgeo_table
from sim_core.errors import ParameterError, SimulationError
from sim_core.half_car import (
    HalfCarModel,
    HalfCarParams,
    contact_from_geometry,
    contact_from_rsgeo,
    simulate_reference,
    state_atol,
    static_equilibrium,
    wheel_loads,
)
from sim_core.half_car_fast import METHODS, simulate_fast
from sim_core.track.sinusoidal import RailGeometry, SinusoidalTrack

TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'


@pytest.fixture(scope='module')
def model() -> HalfCarModel:
    return HalfCarModel.build(HalfCarParams(), contact_from_rsgeo(load_rsgeo_table(TABLE)))


@pytest.fixture(scope='module')
def x0(model: HalfCarModel) -> np.ndarray:
    return static_equilibrium(model, 30.0)


def _agree(
    model: HalfCarModel,
    x0: np.ndarray,
    track: SinusoidalTrack,
    distance_m: float,
    method: str = 'dormand_prince',
) -> None:
    # strict tolerances (the default state_atol() leaves the 1e-7 m Hertz vibration unresolved)
    kwargs = {
        'speed_m_s': 30.0,
        'distance_m': distance_m,
        'x0': x0,
        'spacing_m': 0.25,
        'rtol': 1e-6,
        'atol': 1e-9,
    }
    fast = simulate_fast(model, track, method=method, **kwargs)  # type: ignore[arg-type]
    reference = simulate_reference(model, track, **kwargs)  # type: ignore[arg-type]
    assert fast.completed
    assert reference.completed
    assert fast.states.shape == reference.states.shape
    np.testing.assert_allclose(fast.s_m, reference.s_m, atol=1e-9)
    lateral = np.max(np.abs(reference.states[:, [0, 4, 8, 12]]))
    assert lateral > 5e-4  # the run is not trivial
    # both run at rtol 1e-6, atol 1e-9: positions agree to far below a micrometre
    np.testing.assert_allclose(fast.states[:, :14], reference.states[:, :14], rtol=0, atol=1e-7)
    rates = np.max(np.abs(reference.states[:, 14:]), axis=0)
    assert np.all(np.abs(fast.states[:, 14:] - reference.states[:, 14:]) <= 1e-4 * rates + 1e-6)


@pytest.mark.parametrize('method', METHODS)
def test_fast_agrees_with_reference_on_a_sinusoidal_centreline(
    model: HalfCarModel, x0: np.ndarray, method: str
) -> None:
    track = SinusoidalTrack(alignment_wavelength_m=20.0, alignment_amplitude_m=0.002, run_in_m=10)
    _agree(model, x0, track, 15.0, method)


def test_fast_agrees_with_reference_on_gauge_variation_with_polach() -> None:
    params = HalfCarParams(creep_law='polach')
    model = HalfCarModel.build(params, contact_from_rsgeo(load_rsgeo_table(TABLE)))
    track = SinusoidalTrack(
        alignment_amplitude_m=0.001,
        alignment_wavelength_m=15.0,
        gauge_wavelength_m=5.0,
        gauge_amplitude_m=0.008,
        run_in_m=5.0,
    )
    _agree(model, static_equilibrium(model, 30.0), track, 8.0)


def test_fast_agrees_with_reference_on_s1002_60e1_geometry() -> None:
    geometry = build_contact_geometry(wheel_s1002(), rail_60e1(), step_m=1e-4)
    model = HalfCarModel.build(HalfCarParams(), contact_from_geometry(geometry))
    track = SinusoidalTrack(alignment_wavelength_m=20.0, alignment_amplitude_m=0.002, run_in_m=5)
    _agree(model, static_equilibrium(model, 30.0), track, 6.0)


def test_rosenbrock_w_stays_within_a_micrometre_of_the_reference() -> None:
    # the benchmark case (bench/half_car.py, which checks 300 m): ROS34PW2 at five times the
    # default tolerances against solve_ivp at rtol 1e-6, atol 1e-9 / 1e-6, over 60 m
    model = HalfCarModel.build(HalfCarParams(), contact_from_rsgeo(load_rsgeo_table(TABLE)))
    x0 = static_equilibrium(model, 30.0)
    track = SinusoidalTrack(alignment_wavelength_m=20.0, alignment_amplitude_m=0.002, run_in_m=20)
    kwargs = {'speed_m_s': 30.0, 'distance_m': 60.0, 'x0': x0}
    loose = {'rtol': 5e-6, 'atol': state_atol(5e-9, 5e-6)}
    implicit = simulate_fast(model, track, method='rosenbrock_w', **kwargs, **loose)  # type: ignore[arg-type]
    reference = simulate_reference(model, track, **kwargs, atol=1e-9)  # type: ignore[arg-type]
    assert np.max(np.abs(reference.states[:, [0, 4]])) > 3e-3  # across the table's jumps
    difference = np.abs(implicit.states[:, [0, 4]] - reference.states[:, [0, 4]])
    assert np.max(difference) < 1e-6
    # the explicit method is held by the stiff contact modes whatever its tolerance
    explicit = simulate_fast(model, track, **kwargs, **loose)  # type: ignore[arg-type]
    assert implicit.steps < explicit.steps / 2.2


def test_gauge_narrowing_beyond_the_flange_stops_with_flange_climb(
    model: HalfCarModel, x0: np.ndarray
) -> None:
    track = SinusoidalTrack(
        alignment_amplitude_m=0.0, gauge_wavelength_m=8.0, gauge_amplitude_m=0.03, run_in_m=4.0
    )
    run = simulate_fast(model, track, speed_m_s=30.0, distance_m=20.0, x0=x0)
    assert run.stop_reason == 'flange_climb'
    assert 0.0 < run.stop_s_m < 8.0  # within the first narrowing
    # where the reference's root finder puts it: to a step (≈ 3 cm) with DOPRI5, located
    # inside the step with ROS34PW2
    reference = simulate_reference(model, track, speed_m_s=30.0, distance_m=8.0, x0=x0)
    assert reference.stop_reason == 'flange_climb'
    assert run.stop_s_m == pytest.approx(reference.stop_s_m, abs=0.05)
    implicit = simulate_fast(
        model, track, speed_m_s=30.0, distance_m=20.0, x0=x0, method='rosenbrock_w'
    )
    assert implicit.stop_reason == 'flange_climb'
    assert implicit.stop_s_m == pytest.approx(reference.stop_s_m, abs=1e-3)
    assert implicit.s_m[-1] <= implicit.stop_s_m
    assert run.stop_t_s == pytest.approx(run.stop_s_m / 30.0)
    assert 's = ' in run.message
    assert 't = ' in run.message
    assert np.all(np.isfinite(run.states))
    assert run.s_m[-1] <= run.stop_s_m


def test_short_alignment_kink_derails_or_climbs(model: HalfCarModel, x0: np.ndarray) -> None:
    track = SinusoidalTrack(alignment_wavelength_m=2.0, alignment_amplitude_m=0.012, run_in_m=1.0)
    run = simulate_fast(model, track, speed_m_s=30.0, distance_m=20.0, x0=x0)
    assert run.stop_reason in ('flange_climb', 'derailment', 'wheel_lift')
    assert np.all(np.isfinite(run.states))


def test_wheelset_above_the_rails_stops_with_wheel_lift(
    model: HalfCarModel, x0: np.ndarray
) -> None:
    lifted = x0.copy()
    lifted[1] += 1e-3  # leading wheelset 1 mm above its rails
    run = simulate_fast(model, SinusoidalTrack(), speed_m_s=30.0, distance_m=5.0, x0=lifted)
    assert run.stop_reason == 'wheel_lift'
    window = model.params.wheel_lift_window_m
    assert window <= run.stop_s_m < window + 0.05  # unloaded from the start, for the window


def test_non_finite_start_is_refused(model: HalfCarModel, x0: np.ndarray) -> None:
    bad = x0.copy()
    bad[3] = np.nan
    with pytest.raises(SimulationError, match='x0 must be finite'):
        simulate_fast(model, SinusoidalTrack(), speed_m_s=30.0, distance_m=5.0, x0=bad)
    with pytest.raises(ParameterError, match=r"method must be one of .*'euler'"):
        simulate_fast(
            model, SinusoidalTrack(), speed_m_s=30.0, distance_m=5.0, x0=x0, method='euler'
        )


class _SampledOnly:
    """A track known only through ``sample`` (as random, measured or defect tracks are)."""

    def __init__(self, track: SinusoidalTrack) -> None:
        self._track = track

    def sample(self, s_m: np.ndarray) -> RailGeometry:
        return self._track.sample(s_m)


def test_any_track_with_sample_runs_through_tabulated_rails(
    model: HalfCarModel, x0: np.ndarray
) -> None:
    track = SinusoidalTrack(
        alignment_wavelength_m=20.0,
        alignment_amplitude_m=0.002,
        gauge_wavelength_m=7.0,
        gauge_amplitude_m=0.004,
        run_in_m=20.0,
    )
    kwargs = {'speed_m_s': 30.0, 'distance_m': 60.0, 'x0': x0}
    exact = simulate_fast(model, track, **kwargs)  # type: ignore[arg-type]
    sampled = simulate_fast(model, _SampledOnly(track), track_spacing_m=0.02, **kwargs)  # type: ignore[arg-type]
    assert sampled.completed
    # linear interpolation of the rails every 2 cm: (π 0.02/7)²/8 of 2 mm, far below a micrometre
    np.testing.assert_allclose(sampled.states[:, :14], exact.states[:, :14], rtol=0, atol=1e-6)
    reference = simulate_reference(model, _SampledOnly(track), **{**kwargs, 'distance_m': 5.0})  # type: ignore[arg-type]
    np.testing.assert_allclose(reference.states[:, 0], exact.states[:21, 0], rtol=0, atol=1e-8)


def test_sustained_flange_force_stops_with_derailment() -> None:
    # a low Y/Q limit (a worn flange, say) is exceeded before the flange climbs
    params = HalfCarParams(nadal_limit=0.2, nadal_window_m=0.3)
    model = HalfCarModel.build(params, contact_from_rsgeo(load_rsgeo_table(TABLE)))
    track = SinusoidalTrack(alignment_wavelength_m=15.0, alignment_amplitude_m=0.006, run_in_m=3.0)
    x0 = static_equilibrium(model, 30.0)
    run = simulate_fast(model, track, speed_m_s=30.0, distance_m=40.0, x0=x0)
    assert run.stop_reason == 'derailment'
    assert 'Y/Q above 0.2 over 0.3 m' in run.message
    default = simulate_fast(
        HalfCarModel.build(HalfCarParams(), model.contact), track, speed_m_s=30.0,
        distance_m=40.0, x0=x0,
    )  # fmt: skip
    # Y/Q peaks near 0.3 here: Nadal's own limit (≈ 1.85) is far
    assert default.stop_reason != 'derailment'


def test_wheel_loads_of_the_compiled_run_match_the_reference_evaluation(
    model: HalfCarModel, x0: np.ndarray
) -> None:
    # the kernel evaluates its own right-hand side at the output rows
    track = SinusoidalTrack(
        alignment_wavelength_m=10.0, alignment_amplitude_m=0.004, run_in_m=10.0
    )
    run = simulate_fast(model, track, speed_m_s=30.0, distance_m=120.0, x0=x0, spacing_m=0.25)
    assert run.completed
    assert run.loads is not None
    assert run.loads.shape == (run.s_m.size, 2, 2, 3)
    exact = wheel_loads(model, track, run)
    static = model.params.static_wheel_load_n
    lateral = np.abs(exact[..., 0]).max()
    assert lateral > 0.05 * static  # the wheels are loaded laterally: the check is not trivial
    # the same right-hand side at the same states: equal to rounding
    np.testing.assert_allclose(run.loads, exact, rtol=1e-9, atol=1e-6 * static)
