"""The seed-002 study judges the motion after its transient has died out, on either vehicle.

Seed 002 classifies the settled motion ('a transient of 100 s was allowed' at 60 m/s; 'the
transient has not yet vanished' is its caveat for Fig. 9(a)). The slowest transient of a vehicle on
straight track is its least damped lateral mode at that speed, decaying as exp(σ t) (σ < 0 below
the Hopf point, from the eigenvalues of the linearised vehicle, sim_core.bogie.stability): what is left
of it when the evaluation starts is exp(σ T) for a transient of T seconds. The half car's and full
car's is the car-body sway at ≈ 0.2 Hz with σ ≈ -0.052 1/s (1/e in 19 s), which a 20 s
transient left at 35 % of its start.
"""

import math

import numpy as np
import pytest

from sim_core.bogie.stability import lateral_states, least_damped_mode, linearise
from vmv.shipped import resolve_case
from vmv.study import load_study

#: What may remain of the slowest transient when the evaluation starts.
_LEFT = 0.01


@pytest.mark.parametrize('vehicle', ['half_car', 'full_car'])
def test_the_transient_outlasts_the_least_damped_lateral_mode(vehicle: str) -> None:
    study = load_study(resolve_case('true_christiansen'), {'vehicle_model': vehicle})
    scenarios = {task.scenario().run.speed_m_s: task.scenario() for task in study.tasks}
    assert sorted(scenarios) == [30.0, 60.0]
    for speed, scenario in scenarios.items():
        model = scenario.build_vehicle().model  # type: ignore[attr-defined]
        jacobian = linearise(model, speed)[0]
        keep = lateral_states(model)
        lateral = jacobian if keep is None else jacobian[np.ix_(keep, keep)]
        slowest = max(np.linalg.eigvals(lateral).real)  # any mode, oscillating or not
        sigma, frequency = least_damped_mode(lateral)
        assert sigma == pytest.approx(slowest, abs=1e-9)  # the sway is the slowest of all
        assert sigma < 0.0  # both speeds lie below the Hopf point (109 m/s)
        transient_s = scenario.comparator.transient_s
        left = math.exp(sigma * transient_s)
        assert left < _LEFT, (
            f'{vehicle} at {speed} m/s: {left:.1%} of the {frequency:.2f} Hz mode '
            f'(σ = {sigma:.3f} 1/s) is left after the {transient_s} s transient'
        )
        evaluated_m = scenario.run.distance_m - speed * transient_s
        longest_m = max(task.labels['wavelength_m'] for task in study.tasks)
        assert evaluated_m / longest_m >= 40  # the 0-1 test for chaos needs 40 cycles
