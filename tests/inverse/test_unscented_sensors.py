"""unscented_rts with the bogie frame's yaw rate: a state of its reduced half car, measured."""

from pathlib import Path

import numpy as np
import pytest

from inverse import EstimatorError
from inverse.metrics import band_pass
from vmv.estimators import batch_estimate
from vmv.scenario import load_scenario, scenario_from_flat

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_the_frame_gyro_sharpens_the_nonlinear_smoother() -> None:
    """DTU-table half car on the German-low track, 800 m: measured D1 NRMSE 0.271 from y, ψ,
    0.243 with the gyro at 1e-3 rad/s, 0.227 with a perfect one; NIS (of y, ψ) and the ±2σ
    coverage stay where they were."""
    base = load_scenario(REPO / 'config/cases/german_low_30_half_car_sensors.yaml')
    scenario = scenario_from_flat({**base.flat(), 'run.distance_m': 800.0})
    record = scenario.simulate()
    y, psi, z = record.measured[:, 0], record.measured[:, 1], record.vertical_measured[:, 0]
    truth = record.rails.alignment_m
    keep = slice(800, -100)
    reference = band_pass(truth, 0.25, 3.0, 25.0)[keep]

    def d1_nrmse(alignment: np.ndarray) -> float:
        error = band_pass(alignment, 0.25, 3.0, 25.0)[keep] - reference
        return float(np.sqrt(np.mean(error**2)) / np.std(reference))

    plain = batch_estimate(scenario, 'unscented_rts', y, psi, z)
    noisy = batch_estimate(
        scenario, 'unscented_rts', y, psi, z, {'frame_yaw_rate': record.extra_measured[:, 0]}
    )
    perfect_scenario = scenario_from_flat(
        {**scenario.flat(), 'sensor.frame_yaw_rate_noise_std_rad_s': 0.0}
    )
    perfect = batch_estimate(
        perfect_scenario, 'unscented_rts', y, psi, z, {'frame_yaw_rate': record.extra_states[:, 0]}
    )
    base_error = d1_nrmse(plain.alignment_m)
    assert d1_nrmse(noisy.alignment_m) < 0.95 * base_error
    assert d1_nrmse(perfect.alignment_m) < 0.9 * base_error
    for result in (noisy, perfect):
        assert result.nis is not None
        assert plain.nis is not None
        assert np.mean(result.nis[keep]) == pytest.approx(np.mean(plain.nis[keep]), rel=0.1)
        assert result.alignment_std_m is not None
        inside = np.abs(result.alignment_m - truth)[keep] <= 2 * result.alignment_std_m[keep]
        assert 0.9 <= np.mean(inside) <= 0.99


def test_the_smoother_refuses_a_sensor_it_cannot_model() -> None:
    from inverse.unscented_estimator import unscented_params
    from vmv.estimators import estimator_context

    scenario = load_scenario(REPO / 'config/cases/german_low_30_half_car_sensors.yaml')
    with pytest.raises(EstimatorError, match='uses the frame yaw rate only'):
        unscented_params(estimator_context(scenario), extra_sensors=('axlebox_lateral_acceleration',))
