"""The DDS pipeline with the nonlinear streaming estimator (``unscented``) live in the node."""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip('rclpy')

from bags import read_run_bag
from vmv import load_scenario
from vmv.estimators import batch_estimate
from vmv.pipeline import run_dds

pytestmark = pytest.mark.ros


def test_the_unscented_node_publishes_every_estimate_with_its_std(
    tmp_path: Path, ros_domain: int
) -> None:
    """Seed 002's half car on the DTU table over its 10 m, 2.5 mm case: every sample is
    estimated, none lost, each estimate carries a finite positive ``alignment_std``, stamped
    with the time the wheelset was there, and it is the estimator the report recomputes from
    the recorded measurement (the same arithmetic, to rounding)."""
    table = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
    path = tmp_path / 'unscented.yaml'
    path.write_text(
        '/**:\n  ros__parameters:\n    scenario: unscented\n    vehicle_model: half_car\n'
        f'    half_car_contact_table: {table}\n'
        '    run: {distance_m: 300.0, initial_lateral_m: 0.0001}\n'
        '    track: {alignment_wavelength_m: 10.0, alignment_amplitude_m: 0.0025,\n'
        '            gauge_amplitude_m: 0.0, level_amplitude_m: 0.0, run_in_m: 40.0}\n'
        '    sensor: {lateral_noise_std_m: 0.00005, yaw_noise_std_rad: 0.000005, seed: 1}\n'
        '    estimator: {method: unscented, unscented_lag_m: 10.0}\n'
        '    comparator: {transient_s: 2.0}\n'
        '    pipeline: {real_time_factor: 0.0}\n'
    )
    scenario = load_scenario(path)
    folder, report = run_dds(path, scenario, tmp_path / 'runs', timeout_s=300.0)
    n = scenario.run.samples
    assert report['samples'] == n
    assert (report['dropped'], report['duplicated'], report['out_of_order']) == (0, 0, 0)
    bag = read_run_bag(folder / 'bag')
    estimate = bag.joints['/track/estimate']
    assert estimate.names == ('alignment', 'gauge', 'level', 'alignment_std', 'gauge_std')
    np.testing.assert_array_equal(estimate.stamps_ns, np.arange(n) * scenario.run.period_ns)
    std = estimate.position('alignment_std')
    assert np.all(np.isfinite(std))
    assert np.all(std > 0)
    assert np.all(np.isfinite(estimate.position('alignment')))
    entry = report['estimators']['unscented']
    assert entry['source'] == '/track/estimate'
    assert 0.0 < entry['alignment']['within_2_sigma'] <= 1.0
    measurement = bag.joints['/vehicle/measurement']
    y, psi = measurement.position('wheelset_1/lateral'), measurement.position('wheelset_1/yaw')
    again = batch_estimate(scenario, 'unscented', y, psi, np.zeros_like(y))
    np.testing.assert_allclose(estimate.position('alignment'), again.alignment_m, atol=1e-9)
    statuses = [s for _, ss in bag.diagnostics for s in ss if s.name.startswith('vmv/estimator')]
    assert statuses[-1].values['estimates_published'] == str(n)
    assert 'stopped' not in statuses[-1].values
