"""Critical speeds of the half car: eigenvalues against direct simulation, the hunting branch."""

from pathlib import Path

import numpy as np
import pytest

from sim_core.contact.table import load_rsgeo_table
from sim_core.errors import ParameterError
from sim_core.half_car import HalfCarModel, HalfCarParams, contact_from_rsgeo, static_equilibrium
from sim_core.half_car_fast import simulate_fast
from sim_core.stability import hunting_branch, least_damped_mode, linear_critical_speed, linearise
from sim_core.track.sinusoidal import SinusoidalTrack

TABLE = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
STRAIGHT = SinusoidalTrack(alignment_amplitude_m=0.0)


@pytest.fixture(scope='module')
def model() -> HalfCarModel:
    return HalfCarModel.build(HalfCarParams(), contact_from_rsgeo(load_rsgeo_table(TABLE)))


@pytest.fixture(scope='module')
def hopf(model: HalfCarModel) -> tuple[float, float]:
    v, f, growth, _ = linear_critical_speed(model, np.linspace(100.0, 160.0, 7), tol_m_s=0.1)
    assert v is not None
    assert f is not None
    assert growth[0] < 0.0 < growth[-1]
    return v, f


def test_linearisation_is_stable_at_low_speed(model: HalfCarModel) -> None:
    A, _ = linearise(model, 30.0)
    assert A.shape == (30, 30)
    growth, _ = least_damped_mode(A)
    assert growth < 0.0
    # the ≈ 266 Hz Hertz modes of the wheelsets are there (and excluded from the lateral band)
    frequencies = np.abs(np.linalg.eigvals(A).imag) / (2 * np.pi)
    assert np.any((frequencies > 200.0) & (frequencies < 320.0))


def _growth_ratio(model: HalfCarModel, speed: float) -> float:
    """Lateral amplitude in the last second over the second second after a 0.1 mm kick."""
    x0 = static_equilibrium(model, speed)
    x0[[0, 4, 8]] += 1e-4
    run = simulate_fast(model, STRAIGHT, speed_m_s=speed, distance_m=6.0 * speed, x0=x0)
    assert run.completed
    y = run.states[:, 0]
    per_second = round(speed / 0.25)
    return float(np.ptp(y[-per_second:]) / np.ptp(y[per_second : 2 * per_second]))


def test_direct_simulation_decays_below_and_grows_above_the_hopf_point(
    model: HalfCarModel, hopf: tuple[float, float]
) -> None:
    v_lin, frequency = hopf
    assert 3.0 < frequency < 8.0  # bogie hunting
    assert _growth_ratio(model, 0.9 * v_lin) < 0.8
    assert _growth_ratio(model, 1.1 * v_lin) > 1.2


def test_hunting_branch_folds_below_the_hopf_point(
    model: HalfCarModel, hopf: tuple[float, float]
) -> None:
    branch = hunting_branch(model, 100.0, ramp_m_s2=-1.0, refine_hold_s=0.0)
    assert branch.stop_reason == 'completed'
    assert branch.fold_speed_m_s is not None
    assert 40.0 < branch.fold_speed_m_s < hopf[0]  # subcritical Hopf: two attractors between
    hunting = branch.speed_m_s > branch.fold_speed_m_s + 2.0
    assert np.min(branch.amplitude_m[hunting]) > 2e-3  # a large limit cycle down to the fold
    assert np.max(branch.amplitude_m[branch.speed_m_s < branch.fold_speed_m_s - 2.0]) < 2e-4


def test_bad_ramps_are_refused(model: HalfCarModel) -> None:
    with pytest.raises(ParameterError, match='ramp_m_s2 must be < 0'):
        hunting_branch(model, 80.0, ramp_m_s2=0.5)
    with pytest.raises(ParameterError, match='speeds_m_s must be an increasing array'):
        linear_critical_speed(model, np.array([50.0, 40.0]))
