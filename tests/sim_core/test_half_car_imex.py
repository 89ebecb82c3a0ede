"""The IMEX loop of the half car (``method='imex'``): its tableau, kink marking and accuracy."""

import itertools
from pathlib import Path

import numpy as np
import pytest

from sim_core.bogie.half_car import (
    HalfCarContact,
    HalfCarModel,
    HalfCarParams,
    contact_from_rsgeo,
    simulate_reference,
    static_equilibrium,
)
from sim_core.bogie.half_car_fast import simulate_fast
from sim_core.bogie.half_car_imex import kink_cells
from sim_core.contact.table import load_rsgeo_table
from sim_core.integrate.ark436 import tableau
from sim_core.track.sinusoidal import SinusoidalTrack

TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'


def test_ark436_satisfies_the_additive_order_conditions_to_order_four() -> None:
    # Kennedy & Carpenter (2003): both parts, and every coupling of them, of order 4 with the
    # shared weights b; the embedded weights of order 3
    t = tableau()
    c, b, b_hat = t['c'], t['b'], t['b_hat']
    parts = (t['a_e'], t['a_i'])
    for a in parts:
        np.testing.assert_allclose(a.sum(axis=1), c, atol=1e-15)
    for w, order in ((b, 4), (b_hat, 3)):
        assert w.sum() == pytest.approx(1.0, abs=1e-14)
        assert w @ c == pytest.approx(1 / 2, abs=1e-14)
        assert w @ c**2 == pytest.approx(1 / 3, abs=1e-14)
        for a in parts:
            assert w @ (a @ c) == pytest.approx(1 / 6, abs=1e-14)
        if order < 4:
            continue
        assert w @ c**3 == pytest.approx(1 / 4, abs=1e-14)
        for a in parts:
            assert w @ (c * (a @ c)) == pytest.approx(1 / 8, abs=1e-14)
            assert w @ (a @ c**2) == pytest.approx(1 / 12, abs=1e-14)
        for a1, a2 in itertools.product(parts, repeat=2):
            assert w @ (a1 @ (a2 @ c)) == pytest.approx(1 / 24, abs=1e-14)
    # the implicit part is stiffly accurate with γ = 1/4 and explicit first stage (ESDIRK)
    np.testing.assert_array_equal(t['a_i'][-1], b)
    assert np.all(np.diag(t['a_i'])[1:] == 0.25)
    assert t['a_i'][0, 0] == 0.0
    assert np.all(np.triu(t['a_e']) == 0.0)


def test_kink_cells_mark_the_cells_around_a_bend_of_one_column() -> None:
    n, step = 201, 1e-5
    u = -1e-3 + step * np.arange(n)
    row = np.array([0.46, 0.02, 0.75, 0.0, 1e-4, 8e4, 1e-4, 6e-3, 4e-3, 4.0, 3.5, 1.0, 1.0, 0.02])
    table = np.tile(row, (n, 1))
    table[:, 0] += 0.05 * u + 1e-9 * np.sin(u / step)  # smooth, with noise-level wiggles
    table[:, 2] += np.where(u > 0.3e-3, 2.0 * (u - 0.3e-3), 0.0)  # a bend at u = 0.3 mm
    contact = HalfCarContact(
        u0_m=-1e-3, step_m=step, left=table, right=table[::-1].copy(),
        nominal_radius_m=0.46, climb_left_m=0.9e-3, climb_right_m=-0.9e-3,
        flange_angle_rad=0.6,
    )  # fmt: skip
    flags = kink_cells(contact)
    node = round((0.3e-3 + 1e-3) / step)
    assert np.nonzero(flags[0])[0].tolist() == [node - 1, node]  # the cells on both sides
    assert np.nonzero(flags[1])[0].tolist() == [n - 2 - node, n - 1 - node]  # mirrored table


@pytest.fixture(scope='module')
def model() -> HalfCarModel:
    return HalfCarModel.build(HalfCarParams(), contact_from_rsgeo(load_rsgeo_table(TABLE)))


def test_imex_stays_within_a_micrometre_of_the_reference_in_far_fewer_steps(
    model: HalfCarModel,
) -> None:
    # the benchmark case (bench/half_car.py checks 300 m) at the method's default tolerances,
    # against solve_ivp at rtol 1e-6, atol 1e-9 / 1e-6, over 60 m across the table's jumps
    x0 = static_equilibrium(model, 30.0)
    track = SinusoidalTrack(alignment_wavelength_m=20.0, alignment_amplitude_m=0.002, run_in_m=20)
    kwargs = {'speed_m_s': 30.0, 'distance_m': 60.0, 'x0': x0}
    imex = simulate_fast(model, track, method='imex', **kwargs)  # type: ignore[arg-type]
    reference = simulate_reference(model, track, **kwargs, atol=1e-9)  # type: ignore[arg-type]
    assert imex.completed
    assert np.max(np.abs(reference.states[:, [0, 4]])) > 3e-3
    assert np.max(np.abs(imex.states[:, [0, 4]] - reference.states[:, [0, 4]])) < 1e-6
    explicit = simulate_fast(model, track, **kwargs)  # type: ignore[arg-type]
    assert imex.steps < explicit.steps / 4
    assert imex.loads is not None
    assert np.all(np.isfinite(imex.loads))


def test_imex_locates_flange_climb_where_the_reference_does(model: HalfCarModel) -> None:
    x0 = static_equilibrium(model, 30.0)
    track = SinusoidalTrack(
        alignment_amplitude_m=0.0, gauge_wavelength_m=8.0, gauge_amplitude_m=0.03, run_in_m=4.0
    )
    reference = simulate_reference(model, track, speed_m_s=30.0, distance_m=8.0, x0=x0)
    run = simulate_fast(model, track, speed_m_s=30.0, distance_m=20.0, x0=x0, method='imex')
    assert reference.stop_reason == 'flange_climb'
    assert run.stop_reason == 'flange_climb'
    assert run.stop_s_m == pytest.approx(reference.stop_s_m, abs=1e-3)
    assert run.s_m[-1] <= run.stop_s_m
