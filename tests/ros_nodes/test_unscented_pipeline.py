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


def test_a_diverging_node_ends_its_estimate_with_reason_and_distance(
    tmp_path: Path, ros_domain: int
) -> None:
    """German-low track at 0.3 of its amplitude on S1002 (track seed 1, where the filter's
    posterior leaves the contact table at 51.2 m, as unscented_rts's does): the node publishes
    the estimates before the divergence, all finite, then its ERROR status with the reason and
    the distance; the comparator does not wait for the rest, and the report gives the method as
    unavailable with the same reason."""
    case = Path(__file__).resolve().parents[2] / 'config/cases/german_low_30_half_car.yaml'
    path = tmp_path / 'diverging.yaml'
    path.write_text(
        case.read_text()
        .replace('scenario: german_low_30_half_car', 'scenario: diverging')
        .replace('half_car_contact_table: ../../data/dtu-rsgeo/RSGEO_1o40.dat', '')
        .replace('distance_m: 2000.0', 'distance_m: 150.0')
        .replace('seed: 7', 'seed: 1\n      alignment_scale: 0.3')
        .replace('method: kalman', 'method: unscented')
        .replace('    pipeline:', '    comparator:\n      idle_timeout_s: 600.0\n    pipeline:')
    )
    scenario = load_scenario(path)
    assert (scenario.random_track.seed, scenario.random_track.alignment_scale) == (1, 0.3)
    assert scenario.half_car_contact_table == ''
    assert scenario.comparator.idle_timeout_s == 600.0  # the run must end long before
    folder, report = run_dds(path, scenario, tmp_path / 'runs', timeout_s=240.0)
    reason = 'unscented stopped at s = 51.2 m: a wheelset left the contact table'
    assert report['estimators']['unscented']['unavailable'].startswith(reason)
    assert report['samples'] == scenario.run.samples
    bag = read_run_bag(folder / 'bag')
    estimate = bag.joints['/track/estimate']
    assert np.all(np.isfinite(estimate.positions[:, [0, 2, 3]]))
    published = estimate.stamps_ns.size
    assert published == round((51.2 - 20.0) / scenario.estimator_params().spacing_m)
    statuses = [s for _, ss in bag.diagnostics for s in ss if s.name.startswith('vmv/estimator')]
    assert statuses[-1].message.startswith(reason)
    assert statuses[-1].values['estimates_published'] == str(published)
    assert report['topics']['/track/estimate']['dropped'] == scenario.run.samples - published
