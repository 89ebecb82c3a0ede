"""A recorded bag carries what rosbag2 on Jazzy writes: distribution, channel type hashes, QoS.

References: the type hashes the ROS Jazzy message packages ship (share/<pkg>/msg/<Type>.json)
and RMW_DURATION_INFINITE, {9223372036 s, 854775807 ns}, as Jazzy's rosbag2 writes it.
"""

import json
import sys
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader

from bags import MEASUREMENT, TOPICS, BagRecorder, clock_cdr, joints_cdr, repair_bag
from bags.records import Joints

INFINITE = {'sec': 9223372036, 'nsec': 854775807}


def _jazzy_hash(msgtype: str) -> str:
    package, _, name = msgtype.partition('/msg/')
    description = Path(sys.prefix) / 'share' / package / 'msg' / f'{name}.json'
    if not description.is_file():
        pytest.skip(f'no ROS Jazzy message package for {msgtype} (the ros extra)')
    hashes = json.loads(description.read_text())['type_hashes']
    return str(next(h['hash_string'] for h in hashes if h['type_name'] == msgtype))


def _record(bag: Path) -> None:
    with BagRecorder(bag, mcap_stem='run') as recorder:
        for k in range(5):
            recorder.write('/clock', clock_cdr(k * 100))
            joints = Joints(stamp_ns=k * 100, names=('a',), positions=(0.1 * k,))
            recorder.write(MEASUREMENT.name, joints_cdr(joints))


def _channel_metadata(mcap: Path) -> dict[str, dict[str, str]]:
    with mcap.open('rb') as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    return {c.topic: dict(c.metadata) for c in summary.channels.values()}


def _check(bag: Path, mcap: Path) -> None:
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['ros_distro'] == 'jazzy'
    channels = _channel_metadata(mcap)
    for entry in info['topics_with_message_count']:
        topic = entry['topic_metadata']
        expected = _jazzy_hash(topic['type'])
        assert topic['type_description_hash'] == expected, topic['name']
        assert channels[topic['name']]['topic_type_hash'] == expected, topic['name']
        for profile in topic['offered_qos_profiles']:
            for duration in ('deadline', 'lifespan', 'liveliness_lease_duration'):
                assert profile[duration] == INFINITE, (topic['name'], duration)
        # the MCAP channel's own QoS text says the same
        qos = yaml.safe_load(channels[topic['name']]['offered_qos_profiles'])
        assert qos[0]['deadline'] == INFINITE
    with mcap.open('rb') as stream:
        records = {m.name: m.metadata for m in make_reader(stream).iter_metadata()}
    assert 'ros_distro: jazzy' in records['rosbag2']['serialized_metadata']


def test_recorded_bag_has_jazzy_distro_type_hashes_and_infinite_durations(
    tmp_path: Path,
) -> None:
    bag = tmp_path / 'bag'
    _record(bag)
    assert {t.name for t in TOPICS} == set(_channel_metadata(bag / 'run.mcap'))
    _check(bag, bag / 'run.mcap')


def test_a_repaired_bag_keeps_the_jazzy_layout(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    _record(bag)
    (bag / 'metadata.yaml').unlink()
    data = (bag / 'run.mcap').read_bytes()
    (bag / 'run.mcap').write_bytes(data[: len(data) - 200])  # summary cut off
    report = repair_bag(bag)
    assert report.repaired
    _check(bag, bag / 'run.mcap')
