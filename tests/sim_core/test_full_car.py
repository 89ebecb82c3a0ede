"""The full car: closed forms of its suspension, equilibrium, mirror symmetry, compiled against
reference, and against DTU's DYTSI on its shipped Cooperrider case (dytsi_full_car.json)."""

import json
from pathlib import Path

import numpy as np
import pytest

from sim_core.contact.table import load_rsgeo_table
from sim_core.full_car import (
    DYTSI_SHEAR_MODULUS_PA,
    N_DOF,
    N_STATE,
    STATE_NAMES,
    FullCarModel,
    FullCarParams,
    reference_rhs,
    simulate_reference,
    static_equilibrium,
)
from sim_core.full_car_fast import compiled_rhs as _compiled_rhs
from sim_core.full_car_fast import simulate_fast
from sim_core.full_car_peer import shipped_state, stepped_branch, transient
from sim_core.half_car import contact_from_rsgeo
from sim_core.stability import lateral_states, linear_critical_speed
from sim_core.track.sinusoidal import SinusoidalTrack

TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
DYTSI = json.loads((Path(__file__).with_name('dytsi_full_car.json')).read_text())
STRAIGHT = SinusoidalTrack(alignment_amplitude_m=0.0)


@pytest.fixture(scope='module')
def model() -> FullCarModel:
    return FullCarModel.build(FullCarParams(), contact_from_rsgeo(load_rsgeo_table(TABLE)))


@pytest.fixture(scope='module')
def dytsi_model(model: FullCarModel) -> FullCarModel:
    """The full car with DYTSI's wheelset moments and its car pitch inertia (DYTSI divides the
    car's pitch moment by Ix, CarBodyComponent.cpp)."""
    params = FullCarParams(dytsi_wheelset_moments=True, car_pitch_inertia_kg_m2=2.8e5)
    return FullCarModel.build(params, model.contact)


def test_suspension_closed_forms(model: FullCarModel) -> None:
    p, K, C = model.params, model.stiffness, model.damping
    np.testing.assert_allclose(K, K.T, atol=1e-6)
    np.testing.assert_allclose(C, C.T, atol=1e-6)
    car_yaw = STATE_NAMES.index('car/yaw')
    u, w = p.bogie_semi_spacing_m, p.secondary_yaw_semi_spacing_m
    expected = (
        4 * p.secondary_lateral_stiffness_n_per_m * u**2
        + 4 * p.secondary_longitudinal_stiffness_n_per_m * w**2
    )
    assert K[car_yaw, car_yaw] == pytest.approx(expected, rel=1e-12)
    assert C[car_yaw, car_yaw] == pytest.approx(
        4 * p.secondary_lateral_damping_n_s_per_m * u**2
        + 4 * p.secondary_yaw_damping_n_s_per_m * w**2,
        rel=1e-12,
    )
    # car roll: vertical springs at ±s3, lateral springs at (h2 - s2) below the CoG, pendulum term
    car_roll = STATE_NAMES.index('car/roll')
    g = p.gravity_m_s2
    roll = (
        4 * p.secondary_vertical_stiffness_n_per_m * p.secondary_semi_spacing_m**2
        + 4
        * p.secondary_lateral_stiffness_n_per_m
        * (p.car_cog_height_m - p.secondary_height_m) ** 2
        - p.car_mass_kg * g * p.car_spring_seat_depth_m
    )
    assert K[car_roll, car_roll] == pytest.approx(roll, rel=1e-12)
    # the vertical load path: each wheelset carries a quarter car, half a frame and itself
    assert -model.static_load[1] == pytest.approx(2 * p.static_wheel_load_n)
    assert 8 * p.static_wheel_load_n == pytest.approx(
        (p.car_mass_kg + 2 * p.frame_mass_kg + 4 * p.wheelset_mass_kg) * g
    )


def test_static_equilibrium_carries_the_weight(model: FullCarModel) -> None:
    x = static_equilibrium(model, 30.0)
    loads = np.zeros((4, 2, 3))
    rate = reference_rhs(model, x, 0.0, 30.0, 0.0, STRAIGHT, loads)
    assert np.max(np.abs(rate)) < 1e-6
    np.testing.assert_allclose(loads[:, :, 1], model.params.static_wheel_load_n, rtol=1e-6)
    antisymmetric = lateral_states(model)
    assert antisymmetric is not None
    assert np.max(np.abs(x[antisymmetric])) < 1e-12


def test_mirror_symmetry(model: FullCarModel) -> None:
    """Left–right mirror: lateral, roll and yaw (and rates) change sign, the rest does not."""
    mirror = np.ones(N_STATE)
    keep = lateral_states(model)
    assert keep is not None
    mirror[keep] = -1.0
    rng = np.random.default_rng(15)
    x = static_equilibrium(model, 50.0)
    x[: 2 * N_DOF] += rng.normal(0.0, 1e-4, 2 * N_DOF) * (np.arange(2 * N_DOF) % 4 != 1)
    f = reference_rhs(model, x, 0.0, 50.0, 0.0, STRAIGHT)
    f_mirror = reference_rhs(model, mirror * x, 0.0, 50.0, 0.0, STRAIGHT)
    np.testing.assert_allclose(f_mirror, mirror * f, rtol=1e-9, atol=1e-9 * np.max(np.abs(f)))


def test_compiled_agrees_with_reference(model: FullCarModel) -> None:
    x0 = shipped_state(model, 30.0)
    kwargs = {'speed_m_s': 30.0, 'distance_m': 9.0, 'x0': x0, 'spacing_m': 0.3}
    # default tolerances (state_atol: 1e-9 on positions, 1e-6 on rates) for both
    fast = simulate_fast(model, STRAIGHT, **kwargs)  # type: ignore[arg-type]
    reference = simulate_reference(model, STRAIGHT, **kwargs)  # type: ignore[arg-type]
    assert fast.completed
    assert reference.completed
    assert fast.states.shape == reference.states.shape == (31, N_STATE)
    assert np.max(np.abs(reference.states[:, 8] - x0[8])) > 1e-3  # the 8 mm kick moves
    np.testing.assert_allclose(fast.states[:, :N_DOF], reference.states[:, :N_DOF], atol=1e-6)
    # the compiled run's wheel loads are those of the reference right-hand side at its rows
    assert fast.loads is not None
    for k in (0, 10, 30):
        loads = np.zeros((4, 2, 3))
        reference_rhs(model, fast.states[k], fast.s_m[k], 30.0, 0.0, STRAIGHT, loads)
        np.testing.assert_allclose(fast.loads[k], loads, rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize('dytsi_moments', [False, True])
def test_compiled_rhs_is_the_reference(model: FullCarModel, dytsi_moments: bool) -> None:
    """The compiled right-hand side against the reference at perturbed states, flange included."""
    car = FullCarModel.build(FullCarParams(dytsi_wheelset_moments=dytsi_moments), model.contact)
    rng = np.random.default_rng(3)
    for lateral in (1e-3, 7e-3):
        x = shipped_state(car, 70.0, (lateral, -lateral, 0.5 * lateral, 0.0))
        x[N_DOF : 2 * N_DOF] += rng.normal(0.0, 1e-2, N_DOF)
        x[2 * N_DOF :] += rng.normal(0.0, 1e-1, 4)
        expected = reference_rhs(car, x, 3.0, 70.0, -0.5, STRAIGHT)
        np.testing.assert_allclose(
            _compiled_rhs(car, x, 3.0, 70.0, -0.5), expected, rtol=1e-9,
            atol=1e-9 * np.max(np.abs(expected)),
        )  # fmt: skip


def test_linear_critical_speed_as_dytsi(model: FullCarModel, dytsi_model: FullCarModel) -> None:
    reference = DYTSI['linear']
    for car, tolerance in ((dytsi_model, 0.005), (model, 0.01)):
        speed, frequency, _, _ = linear_critical_speed(car, np.array([100.0, 115.0]), tol_m_s=0.05)
        assert speed == pytest.approx(reference['linear_critical_speed_m_s'], rel=tolerance)
        assert frequency == pytest.approx(reference['hopf_frequency_hz'], rel=tolerance)


@pytest.mark.parametrize('speed', [30, 60])
def test_shipped_transient_as_dytsi(model: FullCarModel, speed: int) -> None:
    for wheelset in (1, 3):
        reference = DYTSI['transient'][f'{speed}/wheelset_{wheelset}']
        sigma, frequency, _, _ = transient(model, float(speed), wheelset=wheelset)
        assert sigma == pytest.approx(reference['decay_rate_per_s'], rel=0.02)
        assert frequency == pytest.approx(reference['frequency_hz'], rel=0.01)


def test_hunting_branch_as_dytsi(model: FullCarModel, dytsi_model: FullCarModel) -> None:
    """DYTSI's stepped ramp from 120 to 40 m/s (the trailing bogie hunts): with DYTSI's wheelset
    moments every settled cycle agrees within 1 % in amplitude and 0.2 % in frequency, and the
    ramp collapses at the same step; with the project's (the roll moment of the lateral contact
    forces and the gyroscopic moments of the non-spinning frame) the trailing bogie hunts 2-9 %
    less at 0.7-3.5 % higher frequency and the stepped ramp collapses one or two steps earlier."""
    table = DYTSI['stepped_branch']
    speeds = np.array(sorted((float(v) for v in table), reverse=True))
    assert speeds[0] == 120.0
    assert speeds[-1] == 40.0
    assert np.all(np.diff(speeds) == -2.0)
    lowest = min(float(v) for v, row in table.items() if row['hunting'])
    assert lowest == 52.0
    ours = stepped_branch(dytsi_model, speeds)
    assert ours.lowest_hunting_speed_m_s == lowest
    settled = speeds >= lowest + 2.0  # below, a hold ends inside the collapse transient
    for k in np.flatnonzero(settled):
        row = table[str(speeds[k])]
        amplitude, frequency = np.array(row['amplitude_m']), np.array(row['frequency_hz'])
        big = amplitude > 2e-3  # the hunting wheelsets (the others follow at < 1.5 mm)
        assert np.sum(big) == 2
        np.testing.assert_allclose(ours.amplitude_m[k, big], amplitude[big], rtol=1e-2)
        np.testing.assert_allclose(ours.frequency_hz[k, big], frequency[big], rtol=2e-3)
    default = stepped_branch(model, speeds)
    assert default.lowest_hunting_speed_m_s is not None
    assert lowest < default.lowest_hunting_speed_m_s <= lowest + 6.0
    at = speeds == 100.0
    reference = np.array(table['100.0']['amplitude_m'])[2:]
    shortfall = 1.0 - default.amplitude_m[at, 2:][0] / reference
    assert np.all((shortfall > 0.03) & (shortfall < 0.12))


def test_dytsi_shear_modulus() -> None:
    assert pytest.approx(1.438e11, rel=1e-3) == DYTSI_SHEAR_MODULUS_PA
    assert FullCarParams().shear_modulus_pa == DYTSI_SHEAR_MODULUS_PA
