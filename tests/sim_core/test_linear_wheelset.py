"""The linear wheelset against seed 000's closed forms and a reference integration."""

import dataclasses
import itertools
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sim_core import LinearWheelset, ParameterError


def test_eigenvalues_are_the_roots_of_meijaards_characteristic_polynomial() -> None:
    wheelset = LinearWheelset()
    for speed in (10.0, 30.0, 60.0, 120.0):
        A, _ = wheelset.state_matrices(speed)
        eig = np.sort_complex(np.linalg.eigvals(A))
        roots = np.sort_complex(np.roots(wheelset.characteristic_coefficients(speed)))
        np.testing.assert_allclose(eig, roots, rtol=1e-8)


def test_critical_speed_is_where_the_hurwitz_determinant_vanishes() -> None:
    wheelset = LinearWheelset()
    v = wheelset.critical_speed_m_s()
    c0, c1, c2, c3, c4 = wheelset.characteristic_coefficients(v)
    # Routh–Hurwitz for a quartic: c1 c2 c3 - c0 c3² - c1² c4 = 0 on the stability boundary
    hurwitz = c1 * c2 * c3 - c0 * c3**2 - c1**2 * c4
    assert abs(hurwitz) < 1e-6 * (c1 * c2 * c3)
    # seed 000 eq. 30 approximates it for low suspension stiffness: within 1 % here
    assert v == pytest.approx(wheelset.approximate_critical_speed_m_s(), rel=0.01)
    # and the oscillation at the boundary is at the kinematic frequency ω0 = v √(γ/(b r0))
    eig = np.linalg.eigvals(wheelset.state_matrices(v)[0])
    critical = eig[np.argmax(eig.real)]
    omega0 = v * math.sqrt(wheelset.conicity / (0.75 * 0.425))
    assert abs(critical.imag) == pytest.approx(omega0, rel=0.02)


def test_critical_speed_falls_with_conicity() -> None:
    speeds = [LinearWheelset(conicity=g).critical_speed_m_s() for g in (0.05, 0.1, 0.2, 0.4)]
    assert all(a > b for a, b in itertools.pairwise(speeds))


def test_free_wheelset_without_suspension_has_the_klingel_wavelength() -> None:
    # Stiff creep, light bodies, no suspension: the wheelset rolls kinematically (seed 000 §2)
    wheelset = LinearWheelset(
        lateral_stiffness_n_per_m=0.0,
        yaw_stiffness_n_m_per_rad=0.0,
        mass_kg=10.0,
        yaw_inertia_kg_m2=5.0,
        kalker_c11=400.0,
        kalker_c22=400.0,
    )
    speed = 10.0
    eig = np.linalg.eigvals(wheelset.state_matrices(speed)[0])
    oscillatory = eig[np.argmin(np.abs(eig.real))]
    wavelength = 2 * math.pi * speed / abs(oscillatory.imag)
    assert wavelength == pytest.approx(wheelset.kinematic_wavelength_m, rel=1e-3)
    assert wheelset.kinematic_wavelength_m == pytest.approx(
        2 * math.pi * math.sqrt(0.75 * 0.425 / 0.15)
    )


def test_first_order_hold_matches_a_tight_reference_integration() -> None:
    wheelset = LinearWheelset()
    speed, step = 30.0, 0.25 / 30.0
    wavelength, amplitude = 12.0, 0.003
    t = np.arange(600) * step

    def alignment(time_s: np.ndarray | float) -> np.ndarray | float:
        return (
            amplitude
            * np.sin(2 * math.pi * speed * np.asarray(time_s) / wavelength)
            * np.minimum(np.asarray(time_s) / 1.0, 1.0)
        )

    A, B = wheelset.state_matrices(speed)
    reference = solve_ivp(
        lambda time_s, x: A @ x + B * alignment(time_s),
        (0.0, t[-1]),
        np.zeros(4),
        t_eval=t,
        rtol=1e-10,
        atol=1e-13,
        method='DOP853',
    )
    fast = wheelset.simulate(speed, step, np.asarray(alignment(t)))
    scale = np.abs(reference.y.T).max(axis=0)
    error = np.abs(fast - reference.y.T).max(axis=0) / scale
    # the only approximation is the linear interpolation of the input between samples
    assert np.all(error < 2e-3)


def test_steady_state_matches_the_frequency_response() -> None:
    wheelset = LinearWheelset()
    speed, step, wavelength = 30.0, 0.25 / 30.0, 20.0
    t = np.arange(12000) * step
    u = np.sin(2 * math.pi * speed * t / wavelength)
    states = wheelset.simulate(speed, step, u)
    X = wheelset.frequency_response(speed, wavelength)
    late = t > t[-1] - 5.0
    # y_t = sin(ωt) = Re(-i e^{iωt}) -> y = Re(-i X e^{iωt})
    expected = np.real(-1j * X[0] * np.exp(1j * 2 * math.pi * speed * t[late] / wavelength))
    np.testing.assert_allclose(states[late, 0], expected, atol=2e-3 * abs(X[0]))


def test_long_wavelengths_are_followed_exactly() -> None:
    # Far below the kinematic frequency the wheelset follows the centreline: gain → 1, phase → 0
    X = LinearWheelset(
        lateral_stiffness_n_per_m=0.0, yaw_stiffness_n_m_per_rad=0.0
    ).frequency_response(30.0, 2000.0)
    assert abs(X[0]) == pytest.approx(1.0, abs=2e-3)
    assert abs(np.angle(X[0])) < 0.01


@pytest.mark.parametrize(
    ('field', 'value', 'match'),
    [
        ('mass_kg', 0.0, 'mass_kg must be > 0, got 0.0'),
        ('mass_kg', -5.0, 'mass_kg must be > 0'),
        ('conicity', math.nan, 'conicity must be finite'),
        ('rolling_radius_m', 460.0, 'rolling_radius_m must be in metres'),
        ('lateral_stiffness_n_per_m', -1.0, 'lateral_stiffness_n_per_m must be >= 0'),
        ('kalker_c11', 'big', 'kalker_c11 must be a real number'),
    ],
)
def test_bad_parameters_are_rejected_by_name(field: str, value: object, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        dataclasses.replace(LinearWheelset(), **{field: value})


def test_speed_must_be_positive() -> None:
    with pytest.raises(ParameterError, match='speed_m_s must be > 0'):
        LinearWheelset().state_matrices(0.0)


def test_the_compiled_hold_loop_is_the_python_loop_and_continues_a_run() -> None:
    from sim_core.integrate.lti import FirstOrderHold

    A, B = LinearWheelset().state_matrices(30.0)
    hold = FirstOrderHold.of(A, B, 0.25 / 30.0)
    u = 1e-3 * np.sin(np.arange(4000) * 0.05)
    compiled, reference = hold.simulate(u), hold.simulate_reference(u)
    np.testing.assert_allclose(compiled, reference, rtol=0, atol=1e-12 * np.abs(reference).max())
    # from a state: the second half continues the first from its last sample
    half = hold.simulate(u[1999:], compiled[1999])
    np.testing.assert_allclose(half, compiled[1999:], rtol=0, atol=1e-15)
