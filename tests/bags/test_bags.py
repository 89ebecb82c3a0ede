"""Bags round-trip through rosbags and mcap; losses are counted against the grid."""

from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from bags import (
    MEASUREMENT,
    TOPICS,
    BagError,
    BagRecorder,
    Joints,
    LossCounter,
    clock_cdr,
    joints_cdr,
    read_run_bag,
    stamp_from_cdr,
)


def _joints(stamp: int) -> Joints:
    return Joints(
        stamp_ns=stamp,
        names=('wheelset_1/lateral', 'wheelset_1/yaw'),
        positions=(1e-3 * stamp, -2e-6 * stamp),
        velocities=(0.5, 0.25),
    )


def test_round_trip_through_rosbags_and_mcap(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    recorder = BagRecorder(bag, mcap_stem='demo', custom_data={'vmv/scenario': 'x: 1'})
    recorder.open()
    for k in range(10):
        recorder.write('/clock', clock_cdr(k * 100))
        recorder.write(MEASUREMENT.name, joints_cdr(_joints(k * 100)))
    recorder.close()
    metadata = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert metadata['version'] == 9
    assert metadata['storage_identifier'] == 'mcap'
    assert metadata['relative_file_paths'] == ['demo.mcap']
    assert {t['topic_metadata']['name'] for t in metadata['topics_with_message_count']} == {
        t.name for t in TOPICS
    }
    run = read_run_bag(bag)
    assert run.message_counts == {'/clock': 10, MEASUREMENT.name: 10}
    assert run.custom_data == {'vmv/scenario': 'x: 1'}
    series = run.joints[MEASUREMENT.name]
    np.testing.assert_array_equal(series.stamps_ns, np.arange(10) * 100)
    np.testing.assert_allclose(series.position('wheelset_1/lateral'), 1e-3 * np.arange(10) * 100)
    with (bag / 'demo.mcap').open('rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        decoded = [(c.topic, s.encoding, m) for s, c, _, m in reader.iter_decoded_messages()]
    assert len(decoded) == 20
    assert {encoding for _, encoding, _ in decoded} == {'ros2msg'}
    lateral = [m.position[0] for topic, _, m in decoded if topic == MEASUREMENT.name]
    np.testing.assert_allclose(lateral, 1e-3 * np.arange(10) * 100)


def test_an_exception_inside_the_context_keeps_the_bag(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'

    def crash() -> None:
        with BagRecorder(bag) as recorder:
            recorder.write('/clock', clock_cdr(5))
            raise RuntimeError('simulated crash')

    with pytest.raises(RuntimeError, match='simulated crash'):
        crash()
    assert read_run_bag(bag).message_counts == {'/clock': 1}


def test_log_time_never_decreases_and_follows_the_latest_stamp(tmp_path: Path) -> None:
    recorder = BagRecorder(tmp_path / 'bag')
    recorder.open()
    assert recorder.write('/clock', clock_cdr(1000)) == 1000
    # a delayed estimate for an earlier sample is logged at the time it arrived
    assert recorder.write('/track/estimate', joints_cdr(_joints(200))) == 1000
    recorder.close()


def test_refuses_existing_paths_and_unknown_topics(tmp_path: Path) -> None:
    with pytest.raises(BagError, match='already exists'):
        BagRecorder(tmp_path)
    recorder = BagRecorder(tmp_path / 'bag')
    recorder.open()
    with pytest.raises(BagError, match="topic '/nope' is not a topic of a vmv run"):
        recorder.write('/nope', clock_cdr(1))
    recorder.close()


def test_stamp_is_read_from_the_cdr_header() -> None:
    assert stamp_from_cdr(clock_cdr(3_000_000_123)) == 3_000_000_123
    assert stamp_from_cdr(joints_cdr(_joints(7_500_000_001))) == 7_500_000_001
    with pytest.raises(BagError, match='too short'):
        stamp_from_cdr(b'\x00\x01')


def test_loss_counter_counts_each_kind_of_loss() -> None:
    counter = LossCounter(first_ns=0, period_ns=10, expected=6)
    for stamp in (0, 10, 30, 20, 20, 50, 55):
        counter.add(stamp)
    report = counter.report()
    assert (report.dropped, report.duplicated, report.out_of_order, report.off_grid) == (
        1,
        1,
        2,
        1,
    )
    assert not report.clean
    assert not counter.complete
    clean = LossCounter(first_ns=0, period_ns=10, expected=3)
    for stamp in (0, 10, 20):
        clean.add(stamp)
    assert clean.complete
    assert clean.report().clean


def test_loss_counter_counts_a_batch_as_its_messages_one_by_one() -> None:
    rng = np.random.default_rng(5)
    stamps = rng.integers(-2, 40, size=300) * 10 + rng.choice([0, 0, 0, 0, 3], size=300)
    one, many = (LossCounter(first_ns=0, period_ns=10, expected=35) for _ in range(2))
    for stamp in stamps:
        one.add(int(stamp))
    for batch in np.array_split(stamps, 7):  # several batches: state carries across them
        many.add_many(batch)
    assert many.report() == one.report()
    assert many.complete == one.complete
