"""Moving oscillating load on the rim (eqs. 3.5–3.6): closed forms, radiation, resonances."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from sim_core.rim.errors import MovingLoadError, RimParameterError, RimStabilityError
from sim_core.rim.moving_load import (
    MovingLoad,
    MovingLoadScales,
    critical_speed,
    load_point_amplitude,
    moving_load_response_m,
    propagating_wavenumbers,
    resonance_curve,
    solution_region,
    steady_state_response,
    wavenumber_roots,
)
from sim_core.rim.params import RimParameters
from sim_core.rim.waves import (
    critical_phase_velocity_m_s,
    free_group_velocity,
    free_phase_velocity,
)


def test_static_load_is_hetenyi() -> None:
    x = np.linspace(-6, 6, 121)
    w = steady_state_response(MovingLoad(speed=0.0, frequency=0.0), x)
    np.testing.assert_allclose(w, np.exp(-np.abs(x)) * (np.cos(x) + np.sin(np.abs(x))), atol=1e-12)


def test_dimensional_static_load_matches_hetenyi() -> None:
    p = RimParameters().straight()
    beta, k = p.hetenyi_wavenumber_1_m, p.foundation_n_per_m2
    s = np.linspace(-2, 2, 41)
    w = moving_load_response_m(p, 1e5, 0.0, 0.0, s)
    expected = (
        1e5
        * beta
        / (2 * k)
        * np.exp(-beta * np.abs(s))
        * (np.cos(beta * s) + np.sin(beta * np.abs(s)))
    )
    np.testing.assert_allclose(w.real, expected, atol=1e-12 * expected.max())


@pytest.mark.parametrize(('speed', 'frequency'), [(0.8, 0.0), (0.5, 0.5), (0.3, 0.6)])
def test_equilibrium_of_decaying_solutions(speed: float, frequency: float) -> None:
    # integrating eq. 3.6 over X: 4(1 − Ω²) ∫Ŵ dX = 8 when the field decays on both sides
    load = MovingLoad(speed=speed, frequency=frequency)
    assert propagating_wavenumbers(load)[0].size == 0
    x = np.linspace(-40, 40, 160001)
    integral = np.trapezoid(steady_state_response(load, x), x)
    assert integral.real * 4 * (1 - frequency**2) == pytest.approx(8.0, rel=1e-6)


@pytest.mark.parametrize(
    ('speed', 'frequency', 'softening', 'damping'),
    [(1.05, 0.0, 0.0, 0.02), (0.5, 0.3, 0.0, 0.05), (1.3, 0.4, 0.2, 0.05), (0.2, 1.5, 0.1, 0.1)],
)
def test_damped_response_matches_fourier_integral(
    speed: float, frequency: float, softening: float, damping: float
) -> None:
    p = 4 * (speed**2 + softening)

    def integrand(k: float, x: float, part: int) -> float:
        d = k**4 - p * k**2 + (8 * frequency * speed - 4j * damping * speed) * k
        d += 4 * (1 - frequency**2 + 1j * damping * frequency)
        value = 8 * np.exp(1j * k * x) / d
        return float(value.real if part == 0 else value.imag)

    load = MovingLoad(
        speed=speed, frequency=frequency, inverse_radius=math.sqrt(softening), damping=damping
    )
    for x in (0.0, 1.5, -2.0):
        re, im = (
            quad(integrand, -200, 200, args=(x, part), limit=400, points=[-3, -1, 0, 1, 3])[0]
            for part in (0, 1)
        )
        assert steady_state_response(load, x) == pytest.approx(
            (re + 1j * im) / (2 * math.pi), abs=1e-6
        )


def test_radiation_condition_is_the_vanishing_damping_limit() -> None:
    rng = np.random.default_rng(8)
    x = np.linspace(-10, 10, 41)
    checked = 0
    for speed, frequency in rng.uniform([0.1, 0.0], [2.0, 1.6], size=(12, 2)):
        load = MovingLoad(speed=speed, frequency=frequency)
        if propagating_wavenumbers(load)[0].size == 0:
            continue
        damped = MovingLoad(speed=speed, frequency=frequency, damping=1e-7)
        try:
            exact = steady_state_response(load, x)
        except MovingLoadError:
            continue
        np.testing.assert_allclose(steady_state_response(damped, x), exact, atol=1e-4)
        checked += 1
    assert checked >= 5


def test_critical_speed_equals_minimum_phase_velocity() -> None:
    for params in (
        RimParameters().straight(),
        RimParameters(),
        RimParameters(normal_force_n=-2e6, foundation_n_per_m2=2.26e7),
        RimParameters(normal_force_n=3e6, radius_m=0.6),
    ):
        scales = MovingLoadScales.from_rim(params)
        e = scales.inverse_radius**2 - scales.normal_force
        v_cr = critical_speed(e) * scales.speed_m_s
        assert v_cr == pytest.approx(critical_phase_velocity_m_s(params), rel=1e-12)
        kappa = np.linspace(0.3, 6.0, 20001)
        assert np.min(free_phase_velocity(kappa, e)) == pytest.approx(critical_speed(e), rel=1e-7)
        # the static load: no propagating wave just below, waves just above v_cr
        below = scales.load(0.999 * v_cr, 0.0)
        above = scales.load(1.001 * v_cr, 0.0)
        assert propagating_wavenumbers(below)[0].size == 0
        assert propagating_wavenumbers(above)[0].size == 4


def test_constant_load_amplitude_peaks_at_critical_speed() -> None:
    speeds = np.linspace(0.5, 1.5, 1001)
    for e in (0.0, 0.3, -0.5):
        amplitude = load_point_amplitude(speeds, 0.0, softening=e, damping=0.01)
        assert speeds[np.argmax(amplitude)] == pytest.approx(critical_speed(e), abs=0.02)


def test_resonance_curve_is_a_double_root() -> None:
    kappa = np.array([0.3, 0.9, math.sqrt(2.0), 2.0, 3.0])
    for e in (0.0, 0.36):
        speed, frequency = resonance_curve(kappa, e)
        for v, w in zip(speed, frequency, strict=True):
            roots = wavenumber_roots(MovingLoad(speed=v, frequency=w, normal_force=-e))
            gaps = np.abs(roots[:, None] - roots[None, :]) + np.eye(4)
            assert np.min(gaps) < 1e-5
    v0, w0 = resonance_curve(np.array([math.sqrt(2.0)]))
    assert (v0[0], w0[0]) == pytest.approx((1.0, 0.0), abs=1e-12)
    # load speed equals the group velocity of the resonant wave
    assert free_group_velocity(np.array([2.0]))[0] == pytest.approx(resonance_curve([2.0])[0][0])


def test_regions_change_across_resonance_curve_and_at_cut_off() -> None:
    assert solution_region(0.0, 0.5) == 1  # below the cut-off, at rest: no wave
    assert solution_region(0.0, 1.5) == 2  # above the cut-off: two waves
    assert solution_region(1.5, 0.0) == 3  # supercritical constant load: four waves
    speed, frequency = resonance_curve(np.array([0.8, 1.8, 2.5]))
    for v, w in zip(speed, frequency, strict=True):
        assert solution_region(v, w + 1e-3) != solution_region(v, w - 1e-3)
    grid = solution_region(np.linspace(0, 2, 5)[:, None], np.linspace(0, 1.5, 4)[None, :])
    assert grid.shape == (5, 4)
    assert set(np.unique(grid)) <= {1, 2, 3}


def test_errors() -> None:
    with pytest.raises(RimParameterError, match='speed must be >= 0'):
        MovingLoad(speed=-1.0, frequency=0.0)
    with pytest.raises(RimStabilityError, match='softening'):
        MovingLoad(speed=0.5, frequency=0.0, normal_force=-1.0)
    with pytest.raises(RimStabilityError, match='softening'):
        critical_speed(1.2)
    with pytest.raises(MovingLoadError, match='resonance'):
        steady_state_response(MovingLoad(speed=1.0, frequency=0.0), 0.0)
    with pytest.raises(RimParameterError, match='kappa must be > 0'):
        resonance_curve([0.0])
    assert np.isinf(load_point_amplitude(1.0, 0.0))
