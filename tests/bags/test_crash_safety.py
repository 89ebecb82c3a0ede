"""A recording killed mid-run loses at most the last second; written bags pass independent checks."""

import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader

from bags import (
    DIAGNOSTICS,
    GRID_TOPICS,
    MEASUREMENT,
    ODOMETRY,
    TOPICS,
    BagRecorder,
    Joints,
    Odometry,
    Status,
    clock_cdr,
    diagnostics_cdr,
    joints_cdr,
    odometry_cdr,
    read_run_bag,
)
from bags.cdr import deserialize, typestore
from bags.repair import repair_bag
from bags.scan import McapScan

REPO = Path(__file__).resolve().parents[2]
PERIOD_NS = 8_333_333  # 120 Hz, as the default scenario
SECOND_NS = 1_000_000_000

#: A recording process: 30 s of log time at 120 Hz (clock + measurement per step), paced to a
#: real-time factor; it prints the log time of every step once both messages are written.
WRITER = textwrap.dedent(
    """
    import sys, time
    from pathlib import Path
    from bags import CLOCK, MEASUREMENT, BagRecorder, Joints, clock_cdr, joints_cdr
    bag, rtf, chunk_ns, flush_s = Path(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
    recorder = BagRecorder(bag, mcap_stem='killed', custom_data={'vmv/scenario': 'name: killed'},
                           chunk_duration_ns=chunk_ns, flush_interval_s=flush_s)
    recorder.open()
    start = time.monotonic()
    for k in range(30 * 120):
        t = k * 8_333_333
        recorder.write(CLOCK.name, clock_cdr(t))
        recorder.write(MEASUREMENT.name, joints_cdr(Joints(
            stamp_ns=t, names=('wheelset_1/lateral',), positions=(k * 1e-6,), velocities=(0.0,))))
        print(t, flush=True)
        delay = start + t * 1e-9 / rtf - time.monotonic()
        if delay > 0:
            time.sleep(delay)
    recorder.close()
    """
)


def _kill_recording(
    tmp_path: Path, *, rtf: float, kill_at_ns: int, chunk_ns: int, flush_s: float
) -> tuple[Path, int]:
    """Run WRITER in its own process, SIGKILL it once it reports ``kill_at_ns``.

    Returns the bag and the log time of the last step the writer reported as written.
    """
    script = tmp_path / 'writer.py'
    script.write_text(WRITER)
    bag = tmp_path / 'bag'
    env = {**os.environ, 'PYTHONPATH': str(REPO)}
    args = [sys.executable, str(script), str(bag), str(rtf), str(chunk_ns), str(flush_s)]
    with subprocess.Popen(args, stdout=subprocess.PIPE, text=True, env=env) as process:
        assert process.stdout is not None
        last = -1
        for line in process.stdout:
            last = int(line)
            if last >= kill_at_ns:
                process.send_signal(signal.SIGKILL)  # this process only, by its own pid
                break
        rest = process.stdout.read().split()  # steps reported before the kill took effect
        last = int(rest[-1]) if rest else last
        assert process.wait(timeout=10) == -signal.SIGKILL, 'the writer finished before the kill'
    return bag, last


def _clock_stamps_mcap(mcap: Path) -> list[int]:
    with mcap.open('rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        return [
            m.clock.sec * SECOND_NS + m.clock.nanosec
            for _, c, _, m in reader.iter_decoded_messages(topics=['/clock'])
        ]


def test_a_killed_recording_loses_less_than_a_second(tmp_path: Path) -> None:
    kill_at = 12 * SECOND_NS + 500_000_000  # mid-chunk: chunks open on whole seconds here
    bag, last = _kill_recording(
        tmp_path, rtf=20.0, kill_at_ns=kill_at, chunk_ns=SECOND_NS, flush_s=1.0
    )
    with pytest.raises(ValueError, match='vmv bag repair'):
        read_run_bag(bag)
    report = repair_bag(bag)
    assert report.repaired
    assert (bag / 'killed.mcap.orig').is_file()
    run = read_run_bag(bag)  # rosbags
    assert run.custom_data == {'vmv/scenario': 'name: killed'}  # from the metadata.yaml of open
    clock = run.stamps_ns['/clock'].tolist()
    assert clock == list(range(0, clock[-1] + 1, PERIOD_NS))  # a gap-free prefix
    assert run.stamps_ns[MEASUREMENT.name].tolist() == clock
    assert _clock_stamps_mcap(bag / 'killed.mcap') == clock  # mcap + mcap-ros2-support
    lost_s = (last - clock[-1]) * 1e-9
    lost_messages = 2 * ((last - clock[-1]) // PERIOD_NS)
    print(
        f'\nkilled at {last * 1e-9:.3f} s of log time: recovered up to {clock[-1] * 1e-9:.3f} s, '
        f'lost {lost_messages} messages ({lost_s:.3f} s of log time)'
    )
    assert 0 <= last - clock[-1] < SECOND_NS
    assert report.recovered['/clock'] == len(clock)


def test_a_slow_recording_is_flushed_on_wall_time(tmp_path: Path) -> None:
    # real-time factor 0.25 and chunks of an hour: only the wall-time bound flushes
    bag, last = _kill_recording(
        tmp_path, rtf=0.25, kill_at_ns=300_000_000, chunk_ns=3600 * SECOND_NS, flush_s=0.2
    )
    repair_bag(bag)
    clock = read_run_bag(bag).stamps_ns['/clock']
    # 0.2 s of wall time is 0.05 s of log time; a stalled writer catching up writes faster,
    # and without the wall-time bound nothing (0.3 s) would have reached the disk
    assert last - clock[-1] < 200_000_000


def _statuses(stamp: int) -> list[Status]:
    return [Status(name='vmv/test/health', level=0, message='ok', values={'t': str(stamp)})]


def _write_run(bag: Path, seconds: float, **kwargs: Any) -> BagRecorder:
    """A run with every topic at 120 Hz (diagnostics once per second); returns the recorder."""
    recorder = BagRecorder(bag, mcap_stem='run', custom_data={'vmv/scenario': 'x: 1'}, **kwargs)
    recorder.open()
    for k in range(int(seconds * 120)):
        t = k * PERIOD_NS
        joints = Joints(stamp_ns=t, names=('a', 'b'), positions=(k * 1e-3, -k * 1e-3))
        for topic in GRID_TOPICS:
            if topic.name == '/clock':
                recorder.write(topic.name, clock_cdr(t))
            elif topic == ODOMETRY:
                recorder.write(
                    topic.name, odometry_cdr(Odometry(stamp_ns=t, s_m=k * 0.25, speed_m_s=30.0))
                )
            else:
                recorder.write(topic.name, joints_cdr(joints))
        if k % 120 == 0:
            recorder.write(DIAGNOSTICS.name, diagnostics_cdr(t, _statuses(t)))
    return recorder


def test_chunks_are_bounded_in_log_time_and_on_disk_while_recording(tmp_path: Path) -> None:
    recorder = _write_run(tmp_path / 'bag', 3.5)
    try:
        # while the recorder is still open, what is on disk reaches to within a second
        on_disk = [
            m.log_time for m in McapScan(recorder.mcap_path).records() if hasattr(m, 'log_time')
        ]
        assert on_disk[-1] >= int(3.5 * 120 - 1) * PERIOD_NS - SECOND_NS
    finally:
        recorder.close()
    with recorder.mcap_path.open('rb') as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes  # type: ignore[union-attr]
    spans = [c.message_end_time - c.message_start_time for c in chunks if c.message_end_time]
    assert len(spans) >= 3
    assert max(spans) < SECOND_NS


def test_metadata_is_written_at_open_and_final_at_close(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    recorder = BagRecorder(bag, mcap_stem='run', custom_data={'vmv/scenario': 'x: 1'})
    recorder.open()
    early = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert early['relative_file_paths'] == ['run.mcap']
    assert early['custom_data'] == {'vmv/scenario': 'x: 1'}
    hashes = {
        t['topic_metadata']['name']: t['topic_metadata']['type_description_hash']
        for t in early['topics_with_message_count']
    }
    assert hashes == {t.name: typestore().hash_rihs01(t.msgtype) for t in TOPICS}
    recorder.write('/clock', clock_cdr(5))
    recorder.close()
    final = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert final['message_count'] == 1
    assert final['relative_file_paths'] == ['run.mcap']
    assert {p.name for p in bag.iterdir()} == {'run.mcap', 'metadata.yaml'}
    qos = final['topics_with_message_count'][0]['topic_metadata']['offered_qos_profiles']
    assert qos[0]['reliability'] == 'reliable'
    assert qos[0]['history'] == 'keep_all'


def test_recorder_rejects_bad_bounds(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match='chunk_duration_ns must be > 0, got 0'):
        BagRecorder(tmp_path / 'a', chunk_duration_ns=0)
    with pytest.raises(ValueError, match='flush_interval_s must be > 0'):
        BagRecorder(tmp_path / 'b', flush_interval_s=float('nan'))


def _doctor(mcap: Path) -> dict[str, Any]:
    """Run pymcap-cli's doctor; return its summary line (the last JSONL object)."""
    beside = Path(sys.executable).with_name('pymcap-cli')
    command = str(beside) if beside.is_file() else shutil.which('pymcap-cli')
    if command is None:
        pytest.skip('pymcap-cli (test extra) is not installed')
    result = subprocess.run(
        [command, 'doctor', '--format', 'jsonl', str(mcap)],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    lines = [json.loads(line) for line in result.stdout.splitlines() if line.startswith('{')]
    findings = [f for f in lines if f['type'] == 'finding' and f['severity'] != 'info']
    assert result.returncode == 0, (findings, result.stderr[-2000:])
    assert findings == []
    summary: dict[str, Any] = lines[-1]
    return summary


def test_recorded_bags_pass_mcap_doctor(tmp_path: Path) -> None:
    recorder = _write_run(tmp_path / 'bag', 2.5)
    recorder.close()
    summary = _doctor(recorder.mcap_path)
    assert summary['errors'] == 0
    assert summary['warnings'] == 0
    assert summary['messages'] == int(2.5 * 120) * len(GRID_TOPICS) + 3


def test_repaired_bags_pass_mcap_doctor(tmp_path: Path) -> None:
    # topics without messages too: their channels must stay out of the statistics
    recorder = BagRecorder(tmp_path / 'bag', mcap_stem='run')
    recorder.open()
    for k in range(300):
        recorder.write('/clock', clock_cdr(k * PERIOD_NS))
    copy = tmp_path / 'copy'
    copy.mkdir()
    (copy / 'run.mcap').write_bytes(recorder.mcap_path.read_bytes())  # as a killed writer left it
    recorder.close()
    report = repair_bag(copy)
    assert report.recovered['/clock'] > 200
    assert report.recovered[MEASUREMENT.name] == 0
    summary = _doctor(copy / 'run.mcap')
    assert summary['messages'] == report.messages


def _plain(value: Any) -> Any:
    """A decoded message as plain data, whichever library decoded it."""
    if isinstance(value, bytes | str | int | float | bool) or value is None:
        return value
    if isinstance(value, np.ndarray | list | tuple):
        return [_plain(v) for v in value]
    if dataclasses.is_dataclass(value):  # rosbags: fields, constants (upper case) and the type
        fields = dataclasses.fields(value)
        names = [f.name for f in fields if not f.name.isupper() and f.name != '__msgtype__']
    else:  # mcap_ros2 builds a class with __slots__ per message type
        names = list(type(value).__slots__)
    return {n: _plain(getattr(value, n)) for n in sorted(names)}


def test_rosbags_and_mcap_read_back_identically(tmp_path: Path) -> None:
    recorder = _write_run(tmp_path / 'bag', 1.2)
    recorder.close()
    with Reader(tmp_path / 'bag') as bag:
        ours = [
            (c.topic, t, bytes(raw), _plain(deserialize(raw, c.msgtype)))
            for c, t, raw in bag.messages()
        ]
    with recorder.mcap_path.open('rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert summary is not None
        assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
        assert {c.message_encoding for c in summary.channels.values()} == {'cdr'}
        theirs = [
            (c.topic, m.log_time, m.data, _plain(d))
            for _, c, m, d in reader.iter_decoded_messages(log_time_order=False)
        ]
    assert len(ours) == len(theirs) == 1 + int(1.2 * 120) * len(GRID_TOPICS) + 1
    for a, b in zip(ours, theirs, strict=True):
        assert a[:3] == b[:3]
        assert a[3] == b[3], a[0]
