"""`bag_info` summarises any rosbag2 MCAP; damaged or foreign input gives a BagError naming it."""

import json
import re
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from bags import (
    ESTIMATE,
    GRID_TOPICS,
    MEASUREMENT,
    TRUTH,
    BagError,
    BagRecorder,
    Joints,
    bag_topics,
    clock_cdr,
    joints_cdr,
    raw_messages,
    read_run_bag,
)
from bags.info import bag_info, format_info
from vmv import scenario_from_flat
from vmv.offline import run_offline

PERIOD_NS = 8_333_333


@pytest.fixture(scope='module')
def offline_bag(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    scenario = scenario_from_flat({'scenario': 'info', 'run.distance_m': 150.0})
    folder, report = run_offline(scenario, tmp_path_factory.mktemp('runs'))
    return folder / 'bag', report


def test_info_of_an_offline_run(offline_bag: tuple[Path, dict[str, Any]]) -> None:
    bag, report = offline_bag
    info = bag_info(bag)
    assert info.vmv_run
    assert info.clean
    assert info.grid is not None
    assert info.grid.period_ns == PERIOD_NS
    assert info.grid.first_ns == 0
    assert info.grid.samples == report['samples']
    topics = {t.name: t for t in info.topics}
    for topic in GRID_TOPICS:
        assert topics[topic.name].count == report['samples']
        assert topics[topic.name].losses is not None
    assert topics['/diagnostics'].grid is None
    assert topics['/diagnostics'].stamped
    assert info.message_count == sum(t.count for t in info.topics)
    assert info.duration_s == pytest.approx((report['samples'] - 1) * PERIOD_NS * 1e-9)
    text = format_info(info)
    assert 'period 8.333 ms (120.000 Hz)' in text
    assert f'{report["samples"]} samples' in text
    assert 'losses     none' in text
    assert json.loads(json.dumps(info.to_json()))['grid']['samples'] == report['samples']


def _lossy_bag(bag: Path) -> None:
    """240 samples: measurement 50 dropped, truth 60 duplicated, estimates 70 and 71 swapped."""
    with BagRecorder(bag) as recorder:
        for k in range(240):
            t = k * PERIOD_NS
            for topic in GRID_TOPICS:
                if topic == MEASUREMENT and k == 50:
                    continue
                stamp = {70: 71, 71: 70}.get(k, k) * PERIOD_NS if topic == ESTIMATE else t
                data = (
                    clock_cdr(t)
                    if topic.name == '/clock'
                    else joints_cdr(Joints(stamp_ns=stamp, names=('a',), positions=(0.0,)))
                )
                if topic.name != '/vehicle/odometry':
                    recorder.write(topic.name, data)
                if topic == TRUTH and k == 60:
                    recorder.write(topic.name, data)


def test_info_counts_losses_per_topic(tmp_path: Path) -> None:
    _lossy_bag(tmp_path / 'bag')
    info = bag_info(tmp_path / 'bag')
    assert not info.clean
    losses = {t.name: t.losses for t in info.topics if t.losses is not None}
    assert set(losses) == {t.name for t in GRID_TOPICS} - {'/vehicle/odometry'}
    assert losses[MEASUREMENT.name].dropped == 1
    assert losses[TRUTH.name].duplicated == 1
    assert losses[ESTIMATE.name].out_of_order == 1
    assert losses['/clock'].clean
    text = format_info(info)
    assert 'losses     /vehicle/measurement: 1 dropped, 0 duplicated' in text
    assert 'losses     /track/truth: 0 dropped, 1 duplicated' in text
    row = next(line for line in text.splitlines() if line.startswith('/vehicle/odometry'))
    assert row.split()[2] == '0'  # registered, never written


def _foreign_bag(bag: Path) -> None:
    """/chatter without stamp, /imu at 100 Hz, /jitter irregular, /thing of an unknown type."""
    store = get_typestore(Stores.ROS2_JAZZY)
    thing_def = 'builtin_interfaces/Time stamp\nfloat64 value\n'
    store.register(get_types_from_msg(thing_def, 'my_pkg/msg/Thing'))
    T = store.types
    rng = np.random.default_rng(3)
    writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    chatter = writer.add_connection('/chatter', 'std_msgs/msg/String', typestore=store)
    imu = writer.add_connection('/imu', 'sensor_msgs/msg/Imu', typestore=store)
    jitter = writer.add_connection('/jitter', 'sensor_msgs/msg/Imu', typestore=store)
    thing = writer.add_connection('/thing', 'my_pkg/msg/Thing', typestore=store)

    def imu_cdr(t: int) -> bytes:
        sec, nanosec = divmod(t, 10**9)
        header = T['std_msgs/msg/Header'](
            stamp=T['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec), frame_id='imu'
        )
        q = T['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0)
        v = T['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=9.81)
        msg = T['sensor_msgs/msg/Imu'](header, q, np.zeros(9), v, np.zeros(9), v, np.zeros(9))
        return bytes(store.serialize_cdr(msg, 'sensor_msgs/msg/Imu'))

    for k in range(100):
        t = k * 10_000_000
        writer.write(imu, t, imu_cdr(t))
        writer.write(jitter, t, imu_cdr(t + int(rng.integers(0, 3_000_000))))
        if k % 10 == 0:
            text = T['std_msgs/msg/String'](data=f'hello {k}')
            writer.write(chatter, t, bytes(store.serialize_cdr(text, 'std_msgs/msg/String')))
            stamp = T['builtin_interfaces/msg/Time'](sec=0, nanosec=t)
            value = T['my_pkg/msg/Thing'](stamp=stamp, value=float(k))
            writer.write(thing, t, bytes(store.serialize_cdr(value, 'my_pkg/msg/Thing')))
    writer.close()


def test_info_of_a_foreign_bag_and_read_run_bag_skips_its_topics(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    _foreign_bag(bag)
    info = bag_info(bag)
    assert not info.vmv_run
    assert info.grid is None
    topics = {t.name: t for t in info.topics}
    assert topics['/chatter'].count == 10
    assert not topics['/chatter'].stamped
    assert topics['/imu'].grid is not None
    assert topics['/imu'].grid.period_ns == 10_000_000
    assert topics['/imu'].losses is not None
    assert topics['/imu'].losses.clean
    assert topics['/jitter'].stamped
    assert topics['/jitter'].grid is None  # irregular stamps: no grid to count losses against
    assert topics['/thing'].stamped  # a type the Jazzy store lacks, read from its schema
    assert topics['/thing'].grid is not None
    assert topics['/thing'].grid.period_ns == 100_000_000
    assert '(no stamp: counted only)' in format_info(info)
    with pytest.warns(UserWarning, match=r'skipping topics that are not part of a vmv run: '):
        run = read_run_bag(bag)
    assert run.message_counts == {}


def _truncated(bag: Path) -> Path:
    with (bag / 'run.mcap').open('r+b') as stream:
        stream.truncate(stream.seek(0, 2) // 2)
    return bag / 'run.mcap'


def _random(bag: Path) -> Path:
    (bag / 'run.mcap').write_bytes(np.random.default_rng(4).bytes(4096))
    return bag / 'run.mcap'


def _foreign(bag: Path) -> Path:
    (bag / 'run.mcap').write_text('id,value\n1,2\n')
    return bag / 'run.mcap'


def _no_metadata(bag: Path) -> Path:
    (bag / 'metadata.yaml').unlink()
    return bag


DAMAGE: dict[str, tuple[Callable[[Path], Path], str]] = {
    'truncated': (_truncated, r'has no summary and footer .*vmv bag repair'),
    'random bytes': (_random, r'is not an MCAP file'),
    'foreign': (_foreign, r"is not an MCAP file \(starts with b'id,value"),
    'no metadata.yaml': (_no_metadata, r'has no metadata.yaml; run `vmv bag repair'),
}


@pytest.fixture
def good_bag(tmp_path: Path) -> Path:
    with BagRecorder(tmp_path / 'bag', mcap_stem='run') as recorder:
        for k in range(300):
            recorder.write('/clock', clock_cdr(k * PERIOD_NS))
    return tmp_path / 'bag'


@pytest.mark.parametrize('damage', list(DAMAGE))
def test_damaged_bags_raise_bag_errors_naming_the_file(good_bag: Path, damage: str) -> None:
    spoil, expected = DAMAGE[damage]
    named = re.escape(str(spoil(good_bag)))
    readers: list[Callable[[Path], object]] = [
        read_run_bag,
        bag_topics,
        lambda p: list(raw_messages(p)),
        bag_info,
    ]
    if damage == 'no metadata.yaml':
        # a complete MCAP file needs no metadata.yaml to be analysed (issue 18), while the
        # tools that report on or replay a rosbag2 directory still ask for its repair
        assert read_run_bag(good_bag).message_counts == {'/clock': 300}
        readers.remove(read_run_bag)
    for read in readers:
        with pytest.raises(BagError, match=f'{named}.* {expected}'):
            read(good_bag)


def test_a_folder_that_is_not_a_bag(tmp_path: Path) -> None:
    (tmp_path / 'notes.txt').write_text('x')
    with pytest.raises(BagError, match=r'has no usable metadata.yaml and no .mcap file'):
        bag_info(tmp_path)
    shutil.rmtree(tmp_path)
    with pytest.raises(BagError, match=r'does not exist'):
        read_run_bag(tmp_path)
