"""The linearised half car with track input against the nonlinear half car on a small sinusoid."""

import math
from pathlib import Path

import numpy as np
import pytest

from sim_core.contact.conicity import equivalent_conicity
from sim_core.contact.table import load_rsgeo_table
from sim_core.errors import ParameterError
from sim_core.half_car import (
    CONTACT_COLUMNS,
    HalfCarModel,
    HalfCarParams,
    contact_from_rsgeo,
    static_equilibrium,
)
from sim_core.half_car_fast import simulate_fast
from sim_core.half_car_linear import (
    HalfCarResponse,
    contact_semi_distance_m,
    equivalent_conicity_curve,
    equivalent_linear_wheelset,
    linearise_track_input,
)
from sim_core.track.sinusoidal import SinusoidalTrack

TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
SPEED = 30.0


@pytest.fixture(scope='module')
def model() -> HalfCarModel:
    return HalfCarModel.build(HalfCarParams(), contact_from_rsgeo(load_rsgeo_table(TABLE)))


def _simulated_response(
    model: HalfCarModel, wavelength_m: float, amplitude_m: float
) -> tuple[complex, ...]:
    """Complex gain of y1 and ψ1 per unit alignment, fitted over whole cycles of the last 600 m."""
    x0 = static_equilibrium(model, SPEED)
    track = SinusoidalTrack(alignment_wavelength_m=wavelength_m, alignment_amplitude_m=amplitude_m)
    run = simulate_fast(model, track, speed_m_s=SPEED, distance_m=1200.0, x0=x0, spacing_m=0.05)
    assert run.completed
    s = run.s_m
    start = 1200.0 - wavelength_m * math.floor(600.0 / wavelength_m)
    keep = (s >= start - 1e-9) & (s < 1200.0 - 1e-9)
    phasor = np.exp(-2j * math.pi * s[keep] / wavelength_m)
    # track = A sin(Ωs) = Re(-i A e^{iΩs}); response Re(c e^{iΩs}) with c = 2 mean(x e^{-iΩs})
    return tuple(
        2.0 * np.mean((run.states[keep, col] - x0[col]) * phasor) / (-1j * amplitude_m)
        for col in (0, 3)
    )


@pytest.mark.parametrize('wavelength_m', [5.0, 10.0, 20.0, 40.0])
def test_transfer_functions_match_the_nonlinear_half_car(
    model: HalfCarModel, wavelength_m: float
) -> None:
    # 0.1 mm: the relative motion stays within the linear part of the table (γe flat to ~1 mm)
    linear = linearise_track_input(model, SPEED)
    H = linear.transfer_functions([2.0 * math.pi / wavelength_m])[0]
    simulated = _simulated_response(model, wavelength_m, 1e-4)
    for h, sim in zip(H, simulated, strict=True):
        assert abs(sim) / abs(h) == pytest.approx(1.0, abs=0.015)
        assert abs(math.degrees(np.angle(sim / h))) < 2.5


def test_gauge_does_not_move_the_wheelset_laterally_and_a_shift_moves_everything(
    model: HalfCarModel,
) -> None:
    linear = linearise_track_input(model, SPEED)
    omega = 2.0 * math.pi / np.array([3.0, 5.0, 10.0, 20.0, 40.0])
    alignment = np.abs(linear.transfer_functions(omega, 'alignment'))
    gauge = np.abs(linear.transfer_functions(omega, 'gauge'))
    assert np.all(gauge < 1e-9 * alignment)
    # a constant alignment shift moves the whole vehicle with it, without yaw
    static = linear.state_response([0.0])[0]
    for index in (0, 4, 8, 12):  # wheelsets, frame and car: lateral
        assert static[index] == pytest.approx(1.0, abs=1e-9)
    assert abs(static[3]) < 1e-12


def test_the_trailing_wheelset_sees_the_track_one_wheelbase_later(model: HalfCarModel) -> None:
    linear = linearise_track_input(model, SPEED)
    omega = 2.0 * math.pi / 7.0
    B = linear.input_matrix([omega])[0]
    wheelbase = 2.0 * model.params.half_wheelbase_m
    leading = linear.rail_input[:, :2].sum(axis=1)
    trailing = linear.rail_input[:, 2:].sum(axis=1)
    np.testing.assert_allclose(B, leading + np.exp(-1j * omega * wheelbase) * trailing)
    # the wheelsets are identical: the same force per rail displacement on each
    np.testing.assert_allclose(trailing[[18, 21]], leading[[14, 17]], rtol=1e-6)


def test_linearisation_is_cached_for_a_rebuilt_model(model: HalfCarModel) -> None:
    rebuilt = HalfCarModel.build(model.params, contact_from_rsgeo(load_rsgeo_table(TABLE)))
    assert linearise_track_input(rebuilt, SPEED) is linearise_track_input(model, SPEED)
    response = HalfCarResponse(model=model).alignment_response(SPEED, [0.5, 1.0])
    assert response.shape == (2, 2)
    with pytest.raises(ParameterError, match='component must be one of'):
        linearise_track_input(model, SPEED).transfer_functions([1.0], 'level')
    with pytest.raises(ParameterError, match='speed_m_s'):
        linearise_track_input(model, -1.0)


def test_equivalent_conicity_of_the_table(model: HalfCarModel) -> None:
    c = model.contact
    amplitude, conicity = equivalent_conicity_curve(c)
    # small amplitude: half the slope of Δr = r_L - r_R at the centre (a cone of that conicity)
    u = c.u0_m + c.step_m * np.arange(c.left.shape[0])
    r = CONTACT_COLUMNS.index('r')
    dr = c.left[:, r] - c.right[:, r]
    slope = np.polyfit(u[np.abs(u) < 1e-4], dr[np.abs(u) < 1e-4], 1)[0]
    assert conicity[0] == pytest.approx(0.5 * slope, rel=0.02)
    # the curve is the EN 15302 conicity of that Δr, and grows toward the flange
    direct = equivalent_conicity(u, dr, [3e-3], r0_m=0.46, contact_half_distance_m=0.75)
    assert np.interp(3e-3, amplitude, conicity) == pytest.approx(float(direct[0]), rel=1e-3)
    assert conicity[-1] > 2.0 * conicity[0]
    assert 0.70 < contact_semi_distance_m(c) < 0.80


def test_equivalent_linear_wheelset_takes_the_half_cars_values(model: HalfCarModel) -> None:
    wheelset = equivalent_linear_wheelset(model, 3e-3)
    p = model.params
    assert wheelset.mass_kg == p.wheelset_mass_kg
    assert wheelset.yaw_inertia_kg_m2 == p.wheelset_yaw_inertia_kg_m2
    assert wheelset.rolling_radius_m == model.contact.nominal_radius_m
    assert wheelset.conicity == pytest.approx(
        float(np.interp(3e-3, *equivalent_conicity_curve(model.contact))), rel=1e-3
    )
    assert wheelset.wheel_load_n == pytest.approx(p.static_wheel_load_n, rel=0.01)
