"""The three-process DDS pipeline and the nodes' parameter handling."""

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

rclpy = pytest.importorskip('rclpy')
from rclpy.context import Context  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from bags import GRID_TOPICS, TOPICS, read_run_bag  # noqa: E402
from ros_nodes.simulator import SimulatorNode  # noqa: E402
from vmv import ScenarioError, load_scenario  # noqa: E402
from vmv.pipeline import run_dds  # noqa: E402

pytestmark = pytest.mark.ros

SCENARIO = """\
/**:
  ros__parameters:
    scenario: dds
    run: {distance_m: 240.0}
    track: {alignment_wavelength_m: 15.0, gauge_amplitude_m: 0.001}
    sensor: {lateral_noise_std_m: 0.00005, seed: 4}
    pipeline: {real_time_factor: 0.0}
"""


def test_three_node_pipeline_records_everything_without_loss(
    tmp_path: Path, ros_domain: int
) -> None:
    path = tmp_path / 'dds.yaml'
    path.write_text(SCENARIO)
    scenario = load_scenario(path)
    folder, report = run_dds(path, scenario, tmp_path / 'runs', timeout_s=120.0)
    n = scenario.run.samples
    assert report['samples'] == n
    assert (report['dropped'], report['duplicated'], report['out_of_order']) == (0, 0, 0)
    bag = read_run_bag(folder / 'bag')
    for topic in GRID_TOPICS:
        assert bag.message_counts[topic.name] == n, topic.name
        np.testing.assert_array_equal(
            sorted(bag.stamps_ns[topic.name]), np.arange(n) * scenario.run.period_ns
        )
    # the simulator's per-second diagnostics and the estimator's final status were recorded
    names = {s.name for _, statuses in bag.diagnostics for s in statuses}
    assert 'vmv/simulator/vehicle/state/hunting' in names
    assert 'vmv/estimator/track/estimate' in names
    counts: dict[str, int] = {}
    with (folder / 'bag' / 'dds.mcap').open('rb') as stream:
        for _, channel, _, message in make_reader(
            stream, decoder_factories=[DecoderFactory()]
        ).iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == '/track/estimate':
                assert list(message.name) == ['alignment', 'gauge', 'level']
                assert np.isnan(message.position[1])
    assert counts == bag.message_counts
    assert {t.name for t in TOPICS} <= set(counts)
    assert report['estimators']['kinematic']['source'] == '/track/estimate'


def test_node_rejects_an_invalid_parameter_at_start_up(ros_domain: int) -> None:
    context = Context()
    rclpy.init(context=context)
    try:
        with pytest.raises(
            ScenarioError, match=r'run\.speed_m_s must be in \[0, 200\], got -30\.0'
        ):
            SimulatorNode(
                context=context, parameter_overrides=[Parameter('run.speed_m_s', value=-30.0)]
            )
    finally:
        rclpy.try_shutdown(context=context)


def test_node_declares_every_parameter_with_a_description(ros_domain: int) -> None:
    context = Context()
    rclpy.init(context=context)
    try:
        node = SimulatorNode(
            context=context, parameter_overrides=[Parameter('run.distance_m', value=50.0)]
        )
        try:
            assert node.scenario.run.distance_m == 50.0
            descriptor = node.describe_parameter('track.alignment_wavelength_m')
            assert descriptor.description
            assert node.record.params.samples == node.scenario.run.samples
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_a_run_whose_vehicle_stops_ends_at_the_event_without_losses(
    tmp_path: Path, ros_domain: int
) -> None:
    table = Path(__file__).resolve().parents[2] / 'data/dtu-rsgeo/RSGEO_1o40.dat'
    path = tmp_path / 'stop.yaml'
    path.write_text(
        '/**:\n  ros__parameters:\n    scenario: stop\n    vehicle_model: half_car\n'
        f'    half_car_contact_table: {table}\n'
        '    run: {distance_m: 400.0, initial_lateral_m: 0.0001}\n'
        '    track: {alignment_amplitude_m: 0.0, gauge_wavelength_m: 5.0,\n'
        '            gauge_amplitude_m: 0.008, level_amplitude_m: 0.0}\n'
        '    pipeline: {real_time_factor: 0.0}\n'
    )
    scenario = load_scenario(path)
    folder, report = run_dds(path, scenario, tmp_path / 'runs', timeout_s=120.0)
    # the comparator and the estimator learn the end of the run from the simulator's status
    assert 'wheel lifted off its rail' in report['stopped']
    assert report['samples'] < report['planned_samples'] == scenario.run.samples
    assert (report['dropped'], report['duplicated'], report['out_of_order']) == (0, 0, 0)
    bag = read_run_bag(folder / 'bag')
    assert bag.message_counts['/track/estimate'] == report['samples']


def test_node_reads_a_params_file_as_the_scenario_loader_does(
    tmp_path: Path, ros_domain: int
) -> None:
    """`240` (a ROS integer) for a double, `1.2e3` (a ROS double): the node and
    `vmv scenario --check` agree on both, and on the refusal of a value out of range."""
    path = tmp_path / 'ints.yaml'
    path.write_text(
        '/**:\n  ros__parameters:\n    scenario: ints\n    run: {distance_m: 240, speed_m_s: 3e1}\n'
    )
    context = Context()
    rclpy.init(args=['vmv', '--ros-args', '--params-file', str(path)], context=context)
    try:
        node = SimulatorNode(context=context)
        try:
            assert node.scenario == load_scenario(path)
            assert (node.scenario.run.distance_m, node.scenario.run.speed_m_s) == (240.0, 30.0)
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    path.write_text('/**:\n  ros__parameters:\n    run: {distance_m: 1e9}\n')
    message = r'run\.distance_m must be in \[0, 1e\+07\], got 1000000000\.0$'
    with pytest.raises(ScenarioError, match=message):
        load_scenario(path)
    context = Context()
    rclpy.init(args=['vmv', '--ros-args', '--params-file', str(path)], context=context)
    try:
        with pytest.raises(ScenarioError, match=message):
            SimulatorNode(context=context)
    finally:
        rclpy.try_shutdown(context=context)
