"""Model error: the estimators' vehicle differs from the simulated one by the scenario's
``estimator.model_*`` fractions, and the report says which model they used."""

from pathlib import Path

import pytest

from vmv.errors import ScenarioError
from vmv.estimators import estimator_context
from vmv.offline import run_offline
from vmv.scenario import load_scenario, scenario_from_flat

CASES = Path(__file__).resolve().parents[2] / 'config' / 'cases'


def test_the_estimators_vehicle_carries_the_errors() -> None:
    flat = load_scenario(CASES / 'german_low_30_half_car.yaml').flat()
    errors = {
        'estimator.model_stiffness_error': 0.1,
        'estimator.model_friction_error': -0.2,
        'estimator.model_mass_error': 0.05,
    }
    scenario = scenario_from_flat({**flat, **errors})
    model = estimator_context(scenario).vehicle.model  # type: ignore[attr-defined]
    params, simulated = model.params, scenario.half_car
    assert params.primary_lateral_stiffness_n_per_m == pytest.approx(
        1.1 * simulated.primary_lateral_stiffness_n_per_m
    )
    assert params.friction_coefficient == pytest.approx(0.8 * simulated.friction_coefficient)
    assert params.wheelset_mass_kg == pytest.approx(1.05 * simulated.wheelset_mass_kg)
    assert params.car_mass_kg == simulated.car_mass_kg
    assert model.contact.name == scenario.half_car_contact_table
    linear = scenario_from_flat({'estimator.model_stiffness_error': -0.5})
    assert estimator_context(
        linear
    ).vehicle.equivalent_wheelset.lateral_stiffness_n_per_m == pytest.approx(
        0.5 * linear.vehicle.lateral_stiffness_n_per_m
    )
    with pytest.raises(ScenarioError, match=r'model_mass_error must be in \[-0.9, 10\]'):
        scenario_from_flat({'estimator.model_mass_error': -1.0})


@pytest.mark.slow
def test_a_wrong_model_costs_the_optimal_smoother_accuracy(tmp_path: Path) -> None:
    """On the linear wheelset the matched model is the optimal one: 10 % too stiff a primary
    suspension raises the full-state smoother's D1 NRMSE (measured 0.055 → 0.078 on 2 km)."""
    flat = {**load_scenario(CASES / 'german_low_30.yaml').flat(), 'run.distance_m': 1000.0}
    nrmse = {}
    for error in (0.0, 0.1):
        scenario = scenario_from_flat({**flat, 'estimator.model_stiffness_error': error})
        _, report = run_offline(
            scenario, tmp_path / str(error), plots=False, bag=False, live=False
        )
        nrmse[error] = report['estimators']['kalman_full']['alignment']['bands']['D1']['nrmse']
        assert ('+10%' in report['estimator_model']) == (error > 0)
    assert nrmse[0.1] > 1.2 * nrmse[0.0]
