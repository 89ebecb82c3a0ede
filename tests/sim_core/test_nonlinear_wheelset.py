"""Nonlinear wheelset on the DTU RSGEO table: linear limit, kinematic limit, fold, two integrators."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from sim_core.contact.conicity import equivalent_conicity
from sim_core.contact.table import load_rsgeo_table
from sim_core.errors import ParameterError
from sim_core.half_car import HalfCarContact, HalfCarParams, contact_from_rsgeo
from sim_core.linear_wheelset import LinearWheelset
from sim_core.nonlinear_wheelset import (
    NonlinearWheelset,
    NonlinearWheelsetParams,
    simulate_reference,
)
from sim_core.nonlinear_wheelset_fast import simulate_fast
from sim_core.nonlinear_wheelset_stability import hunting_branch, linear_critical_speed, linearise
from sim_core.track.sinusoidal import SinusoidalTrack

TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
TRACK = SinusoidalTrack(
    alignment_amplitude_m=0.003, alignment_wavelength_m=25.0, gauge_amplitude_m=0.0, run_in_m=20.0
)


@pytest.fixture(scope='module')
def contact() -> HalfCarContact:
    return contact_from_rsgeo(load_rsgeo_table(TABLE))


@pytest.fixture(scope='module')
def model(contact: HalfCarContact) -> NonlinearWheelset:
    return NonlinearWheelset(params=NonlinearWheelsetParams(), contact=contact)


def _linear_twin(model: NonlinearWheelset, **changes: float) -> LinearWheelset:
    """The linear wheelset of seed 000 with the table's γe (ŷ → 0), r0, b, semi-axes and C11, C22."""
    c, p = model.contact, model.params
    table = load_rsgeo_table(TABLE)
    y = table.symmetric_y_m()
    row = c.row('left', 0.0)
    arm = float(row[2])
    gamma = float(
        equivalent_conicity(
            y, table.delta_r_m(y), 1e-5, r0_m=c.nominal_radius_m, contact_half_distance_m=arm
        )
    )
    scale = (0.5 * p.axle_load_n / row[12] / row[5]) ** (1.0 / 3.0)  # Hertz: a, b ∝ N^(1/3)
    return LinearWheelset(
        **{
            'conicity': gamma,
            'contact_semi_distance_m': arm,
            'rolling_radius_m': c.nominal_radius_m,
            'contact_semi_axis_a_m': float(row[7] * scale),
            'contact_semi_axis_b_m': float(row[8] * scale),
            'kalker_c11': float(row[9]),
            'kalker_c22': float(row[10]),
            'lateral_stiffness_n_per_m': p.lateral_stiffness_n_per_m,
            'yaw_stiffness_n_m_per_rad': p.yaw_stiffness_n_m_per_rad,
            **changes,
        }
    )


def _conical(contact: HalfCarContact) -> HalfCarContact:
    """The table with δ = 0 and no spin coefficient: the assumptions of seed 000's eq. 27."""
    tables = []
    for table in (contact.left, contact.right):
        t = table.copy()
        t[:, 1], t[:, 12], t[:, 13], t[:, 11] = 0.0, 1.0, 0.0, 1e-12
        tables.append(t)
    return replace(contact, left=tables[0], right=tables[1])


def test_linearisation_is_seed_000_on_a_table_without_contact_angle(
    contact: HalfCarContact,
) -> None:
    model = NonlinearWheelset(params=NonlinearWheelsetParams(), contact=_conical(contact))
    twin = _linear_twin(model)
    for speed in (30.0, 150.0):
        A, x_eq = linearise(model, speed)
        np.testing.assert_allclose(x_eq, 0.0, atol=1e-12)
        A_lin = twin.state_matrices(speed)[0]
        # 2e-4: the 1e-7 difference step already saturates Shen–Hedrick–Elkins by u/3 ≈ 4e-5
        np.testing.assert_allclose(A, A_lin, rtol=2e-4, atol=1e-6 * np.max(np.abs(A_lin)))
    # measured 205.002 against 204.986 m/s: the same 1e-4 of the difference step
    assert linear_critical_speed(model) == pytest.approx(twin.critical_speed_m_s(), abs=0.05)


def test_linear_critical_speed_of_the_real_table_is_seed_000_within_one_percent(
    model: NonlinearWheelset,
) -> None:
    twin = _linear_twin(model)
    v_lin = linear_critical_speed(model)
    # measured: 206.27 m/s against 204.99 (bisection) and 204.81 (eq. 30) of the linear wheelset
    assert v_lin == pytest.approx(twin.critical_speed_m_s(), rel=0.01)
    assert v_lin == pytest.approx(twin.approximate_critical_speed_m_s(), rel=0.01)
    # Why they differ: at y = 0 the contact angle δ0 leaves a spin creepage ∓ sin δ0 / r0 on each
    # wheel; its lateral forces cancel between the wheels but preload each contact to
    # u = F/(μN), and Shen–Hedrick–Elkins then softens the lateral creep coefficient by
    # dF/dF_lin = 1 - 2u/3 + u²/9 (longitudinal, across the preload: 1 - u/3 + u²/27).
    A, _ = linearise(model, 30.0)
    A_lin = twin.state_matrices(30.0)[0]
    row = model.contact.row('left', 0.0)
    normal = 0.5 * model.params.axle_load_n / row[12]
    scale = (normal / row[5]) ** (1.0 / 3.0)
    a, b = row[7] * scale, row[8] * scale
    spin = row[13] / model.contact.nominal_radius_m
    u = model.params.shear_modulus_pa * a * b * math.sqrt(a * b) * row[11] * spin
    u /= model.params.friction_coefficient * normal
    assert A[2, 2] / A_lin[2, 2] == pytest.approx(1 - 2 * u / 3 + u * u / 9, rel=2e-3)
    assert A[3, 3] / A_lin[3, 3] == pytest.approx(1 - u / 3 + u * u / 27, rel=2e-3)
    # the normal forces' lateral components add a (restoring) gravitational stiffness
    assert A[2, 0] < A_lin[2, 0] * (1 - 2 * u / 3)


def test_stiff_creep_without_suspension_gives_klingel(contact: HalfCarContact) -> None:
    params = NonlinearWheelsetParams(
        lateral_stiffness_n_per_m=0.0,
        longitudinal_stiffness_n_per_m=0.0,
        creep_factor=100.0,
        friction_coefficient=1.0,  # keeps the 1e-7 difference step of linearise() unsaturated
    )
    # the table without contact angle: with it, the spin preload saturates stiff creep entirely
    model = NonlinearWheelset(params=params, contact=_conical(contact))
    twin = _linear_twin(model)
    speed = 30.0
    eigenvalues = np.linalg.eigvals(linearise(model, speed)[0])
    oscillating = eigenvalues[eigenvalues.imag > 0.0]
    slowest = oscillating[np.argmin(np.abs(oscillating))]
    wavelength = 2.0 * math.pi * speed / slowest.imag
    # 2π √(b r0/γe) = 20.74 m for the table (γe = 0.0295 at ŷ → 0)
    assert wavelength == pytest.approx(twin.kinematic_wavelength_m, rel=2e-3)


def test_nonlinear_critical_speed_is_far_below_the_linear_one(model: NonlinearWheelset) -> None:
    branch = hunting_branch(model, 135.0, ramp_m_s2=-1.0, kick_m=0.007, end_speed_m_s=90.0)
    assert branch.stop_reason == 'completed'
    assert branch.amplitude_m[0] > 0.007  # hunting in flange contact at 135 m/s
    # measured: fold 122.6 m/s at -1 m/s² (123.5 at -0.5), linear critical speed 206.3 m/s
    assert branch.fold_speed_m_s is not None
    assert 115.0 < branch.fold_speed_m_s < 130.0
    assert branch.fold_speed_m_s < 0.65 * linear_critical_speed(model)


def test_compiled_run_agrees_with_the_reference(model: NonlinearWheelset) -> None:
    kwargs = {'speed_m_s': 30.0, 'distance_m': 50.0, 'x0': np.zeros(4)}
    fast = simulate_fast(model, TRACK, **kwargs)  # type: ignore[arg-type]
    reference = simulate_reference(model, TRACK, **kwargs)  # type: ignore[arg-type]
    assert fast.completed
    assert reference.completed
    assert fast.states.shape == reference.states.shape == (201, 4)
    assert np.max(np.abs(reference.states[:, 0])) > 1e-3  # the wheelset follows the track
    # both at rtol 1e-8, atol 1e-10: measured 8e-10 m, 3e-10 rad
    np.testing.assert_allclose(fast.states[:, :2], reference.states[:, :2], atol=1e-8)
    np.testing.assert_allclose(fast.states[:, 2:], reference.states[:, 2:], atol=1e-6)


def test_flange_climb_stops_both_runs_where_it_happens(model: NonlinearWheelset) -> None:
    # released 7 mm off-centre at 150 m/s, undamped: the first flange impact overshoots
    straight = replace(TRACK, alignment_amplitude_m=0.0)
    kwargs = {'speed_m_s': 150.0, 'distance_m': 60.0, 'x0': np.array([0.007, 0.0, 0.0, 0.0])}
    fast = simulate_fast(model, straight, **kwargs)  # type: ignore[arg-type]
    reference = simulate_reference(model, straight, **kwargs)  # type: ignore[arg-type]
    assert fast.stop_reason == reference.stop_reason == 'flange_climb'
    assert fast.stop_s_m == pytest.approx(reference.stop_s_m, abs=0.05)
    assert fast.stop_s_m < 60.0
    assert f's = {fast.stop_s_m:.3f} m' in fast.message
    assert 'flange-climb limit' in fast.message
    assert np.all(np.isfinite(fast.states))
    assert fast.s_m[-1] <= fast.stop_s_m


def test_nadal_quotient_over_its_window_stops_as_derailment(contact: HalfCarContact) -> None:
    params = NonlinearWheelsetParams(nadal_limit=0.05, nadal_window_m=1.0)
    model = NonlinearWheelset(params=params, contact=contact)
    run = simulate_fast(model, TRACK, speed_m_s=30.0, distance_m=100.0, x0=np.zeros(4))
    assert run.stop_reason == 'derailment'
    assert 'Nadal quotient Y/Q above 0.05 over 1 m at s = ' in run.message
    assert 20.0 < run.stop_s_m < 100.0


def test_from_half_car_takes_the_leading_wheelset() -> None:
    params = NonlinearWheelsetParams.from_half_car(HalfCarParams())
    assert params == NonlinearWheelsetParams()
    assert params.axle_load_n == pytest.approx(133_204.6, abs=0.1)
    assert params.yaw_stiffness_n_m_per_rad == pytest.approx(2 * 3.646e6 * 0.62**2)


@pytest.mark.parametrize(
    ('field', 'value', 'match'),
    [
        ('mass_kg', -1.0, 'mass_kg must be > 0'),
        ('lateral_stiffness_n_per_m', -1.0, 'lateral_stiffness_n_per_m must be >= 0'),
        ('axle_load_n', float('nan'), 'axle_load_n must be finite'),
        ('creep_law', 'coulomb', 'creep_law must be one of'),
        ('friction_coefficient', 2.0, 'friction_coefficient must be <= 1'),
        ('longitudinal_semi_spacing_m', 620.0, 'must be in metres'),
    ],
)
def test_bad_parameters_are_refused_by_name(field: str, value: object, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        NonlinearWheelsetParams(**{field: value})  # type: ignore[arg-type]


def test_bad_run_arguments_are_refused(model: NonlinearWheelset) -> None:
    with pytest.raises(ParameterError, match='x0 must be 4 finite numbers'):
        simulate_fast(model, TRACK, speed_m_s=30.0, distance_m=10.0, x0=np.zeros(3))
    with pytest.raises(ParameterError, match='stops the vehicle before distance_m'):
        simulate_fast(
            model, TRACK, speed_m_s=10.0, distance_m=100.0, x0=np.zeros(4), accel_m_s2=-1.0
        )
    with pytest.raises(ParameterError, match='speed_m_s must be > 0'):
        simulate_reference(model, TRACK, speed_m_s=0.0, distance_m=10.0, x0=np.zeros(4))
    with pytest.raises(ParameterError, match='ramp_m_s2 must be < 0'):
        hunting_branch(model, 100.0, ramp_m_s2=0.5)
