"""The half car of seed 002: contact tables, statics, symmetry and parameter checks (reference)."""

from pathlib import Path

import numpy as np
import pytest

from sim_core.contact.geometry import build_contact_geometry
from sim_core.contact.profiles import rail_60e1, wheel_s1002
from sim_core.contact.table import load_rsgeo_table
from sim_core.errors import ParameterError
from sim_core.half_car import (
    N_DOF,
    N_STATE,
    HalfCarContact,
    HalfCarModel,
    HalfCarParams,
    contact_from_geometry,
    contact_from_rsgeo,
    reference_rhs,
    simulate_reference,
    static_equilibrium,
    wheel_loads,
)
from sim_core.track.sinusoidal import SinusoidalTrack


@pytest.fixture(scope='module')
def dtu_contact() -> HalfCarContact:
    path = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
    return contact_from_rsgeo(load_rsgeo_table(path))


@pytest.fixture(scope='module')
def model(dtu_contact: HalfCarContact) -> HalfCarModel:
    return HalfCarModel.build(HalfCarParams(), dtu_contact)


def test_rsgeo_contact_is_mirror_symmetric(dtu_contact: HalfCarContact) -> None:
    np.testing.assert_allclose(dtu_contact.left, dtu_contact.right[::-1], rtol=0, atol=1e-12)
    assert dtu_contact.climb_left_m == pytest.approx(-dtu_contact.climb_right_m)
    assert 0.008 < dtu_contact.climb_left_m < 0.01  # flange contact near 9 mm (data/README.md)
    assert 1.5 < dtu_contact.nadal_limit(0.15) < 2.0


def test_static_equilibrium_carries_the_weight(model: HalfCarModel) -> None:
    x0 = static_equilibrium(model, 30.0)
    p = model.params
    wheels = np.zeros((2, 2, 3))
    f = reference_rhs(
        model, x0, 0.0, 30.0, 0.0, SinusoidalTrack(alignment_amplitude_m=0.0), wheels
    )
    assert np.max(np.abs(f[N_DOF:])) < 1e-6  # at rest: no acceleration, no spin change
    weight = (p.car_mass_kg + p.frame_mass_kg + 2 * p.wheelset_mass_kg) * p.gravity_m_s2
    # the car body has no vertical freedom: its secondary springs add 2 k z_frame to the load
    carried = weight + 2 * p.secondary_vertical_stiffness_n_per_m * x0[9]
    assert wheels[:, :, 1].sum() == pytest.approx(carried, rel=1e-9)
    np.testing.assert_allclose(wheels[:, :, 1], p.static_wheel_load_n, rtol=1e-6)
    # centred and level; the table is loaded at z = 0, so the wheelsets barely move vertically
    lateral = x0[[0, 2, 3, 4, 6, 7, 8, 10, 11, 12, 13]]
    assert np.max(np.abs(lateral)) < 1e-12
    assert abs(x0[1]) < 2e-6


def test_mirrored_track_mirrors_the_response(model: HalfCarModel) -> None:
    x0 = static_equilibrium(model, 30.0)
    kwargs = {'alignment_wavelength_m': 12.0, 'alignment_amplitude_m': 0.003, 'run_in_m': 3.0}
    left = SinusoidalTrack(alignment_phase_rad=0.0, **kwargs)
    right = SinusoidalTrack(alignment_phase_rad=np.pi, **kwargs)
    runs = [
        simulate_reference(
            model, t, speed_m_s=30.0, distance_m=8.0, x0=x0, spacing_m=0.5, atol=1e-9
        )
        for t in (left, right)
    ]
    assert all(run.completed for run in runs)
    a, b = runs[0].states, runs[1].states
    odd = np.zeros(N_STATE, dtype=bool)
    for base in (0, N_DOF):  # lateral, roll and yaw change sign; vertical and spin do not
        odd[[base + k for k in (0, 2, 3, 4, 6, 7, 8, 10, 11, 12, 13)]] = True
    assert np.max(np.abs(a[:, 0])) > 1e-3  # it did move
    mirrored = np.where(odd, -b, b)
    scale = np.max(np.abs(a), axis=0) + 1e-12  # adaptive steps differ by rounding only
    assert np.all(np.abs(a - mirrored) <= 1e-4 * scale + 5e-7)


@pytest.mark.parametrize(
    ('field', 'value', 'match'),
    [
        ('wheelset_mass_kg', -1.0, 'wheelset_mass_kg must be > 0'),
        (
            'primary_lateral_stiffness_n_per_m',
            0.0,
            'primary_lateral_stiffness_n_per_m must be > 0',
        ),
        ('secondary_yaw_damping_n_s_per_m', -5.0, 'secondary_yaw_damping_n_s_per_m must be >= 0'),
        ('friction_coefficient', float('nan'), 'friction_coefficient must be finite'),
        ('half_wheelbase_m', 1074.0, 'half_wheelbase_m must be in metres'),
        ('creep_law', 'fastsim', 'creep_law must be one of'),
        ('car_mass_kg', True, 'car_mass_kg must be a real number'),
    ],
)
def test_non_physical_parameters_are_refused(field: str, value: object, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        HalfCarParams(**{field: value})  # type: ignore[arg-type]


def test_bad_run_arguments_are_refused(model: HalfCarModel) -> None:
    x0 = static_equilibrium(model, 30.0)
    track = SinusoidalTrack()
    with pytest.raises(ParameterError, match='speed_m_s must be > 0'):
        simulate_reference(model, track, speed_m_s=0.0, distance_m=1.0, x0=x0)
    with pytest.raises(ParameterError, match='x0 must have shape'):
        simulate_reference(model, track, speed_m_s=30.0, distance_m=1.0, x0=x0[:10])


def test_s1002_60e1_geometry_settles_by_the_hertz_penetration() -> None:
    geometry = build_contact_geometry(wheel_s1002(), rail_60e1(), step_m=1e-4)
    contact = contact_from_geometry(geometry)
    np.testing.assert_allclose(contact.left, contact.right[::-1], rtol=0, atol=1e-12)
    model = HalfCarModel.build(HalfCarParams(), contact)
    x0 = static_equilibrium(model, 30.0)
    p = model.params
    wheels = np.zeros((2, 2, 3))
    reference_rhs(model, x0, 0.0, 30.0, 0.0, SinusoidalTrack(alignment_amplitude_m=0.0), wheels)
    weight = (p.car_mass_kg + p.frame_mass_kg + 2 * p.wheelset_mass_kg) * p.gravity_m_s2
    carried = weight + 2 * p.secondary_vertical_stiffness_n_per_m * x0[9]
    assert wheels[:, :, 1].sum() == pytest.approx(carried, rel=1e-9)
    # the wheelset sinks below the rigid contact by about the Hertz penetration q0 / cos δ
    row = contact.row('left', 0.0)
    sink = row[3] - x0[1]
    assert sink == pytest.approx(row[6] / row[12], rel=0.02)
    assert 5e-5 < row[6] < 1.5e-4  # tens of micrometres, as in the DTU table


def test_wheel_loads_follow_the_run(model: HalfCarModel) -> None:
    x0 = static_equilibrium(model, 30.0)
    track = SinusoidalTrack(alignment_wavelength_m=12.0, alignment_amplitude_m=0.003, run_in_m=3.0)
    run = simulate_reference(model, track, speed_m_s=30.0, distance_m=4.0, x0=x0, spacing_m=0.5)
    loads = wheel_loads(model, track, run)
    assert loads.shape == (run.s_m.size, 2, 2, 3)
    np.testing.assert_allclose(loads[0, :, :, 1], model.params.static_wheel_load_n, rtol=1e-6)
    assert np.all(loads[:, :, :, 2] > 0.0)  # both wheels stay loaded
    assert np.max(np.abs(loads[:, :, :, 0] / loads[:, :, :, 1])) < 0.5
