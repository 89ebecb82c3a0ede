"""`vmv compare` and `vmv estimate` on recordings vmv's recorder did not write.

The demo's topics re-written by the mcap library's ROS 2 writer (mcap_ros2.writer: its own CDR
encoder, zstd or lz4 chunks or none, split over two files, rosbag2's metadata.yaml without
custom data, or no metadata.yaml at all, or under a namespace) must give the original bag's
report and estimates with ``--scenario config/demo.yaml``; a real-looking recording (other topic
names, irregular stamps, a varying speed, a stop, a gap, repeated messages, no truth) gives an
estimate bag and a report without verdicts.
"""

import dataclasses
import json
import math
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap.writer import CompressionType
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2.writer import Writer

from bags import ESTIMATE, MEASUREMENT, read_run_bag
from vmv.cli import main
from vmv.offline import run_offline
from vmv.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / 'config' / 'demo.yaml'


@pytest.fixture(scope='module')
def original(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 400 m run of the demo scenario recorded by vmv (its bag carries the scenario)."""
    scenario = load_scenario(DEMO)
    scenario = dataclasses.replace(
        scenario, run=dataclasses.replace(scenario.run, distance_m=400.0)
    )
    folder, _ = run_offline(scenario, tmp_path_factory.mktemp('original'), plots=False)
    return folder


def _decoded(bag: Path) -> Iterator[Any]:
    with next(bag.glob('*.mcap')).open('rb') as stream:
        yield from make_reader(
            stream, decoder_factories=[DecoderFactory()]
        ).iter_decoded_messages()


def _rosbag2_metadata(out: Path, files: list[Path], counts: dict[str, tuple[str, int]]) -> None:
    """metadata.yaml as rosbag2 (Jazzy, version 9) writes it, without custom data."""
    info: dict[str, Any] = {
        'version': 9,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': 0},
        'starting_time': {'nanoseconds_since_epoch': 0},
        'message_count': sum(n for _, n in counts.values()),
        'topics_with_message_count': [
            {
                'topic_metadata': {
                    'name': topic,
                    'type': msgtype,
                    'serialization_format': 'cdr',
                    'offered_qos_profiles': [],
                    'type_description_hash': '',
                },
                'message_count': n,
            }
            for topic, (msgtype, n) in counts.items()
        ],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [f.name for f in files],
        'files': [
            {
                'path': f.name,
                'starting_time': {'nanoseconds_since_epoch': 0},
                'duration': {'nanoseconds': 0},
                'message_count': 0,
            }
            for f in files
        ],
        'ros_distro': 'jazzy',
    }
    text = yaml.safe_dump({'rosbag2_bagfile_information': info}, sort_keys=False)
    (out / 'metadata.yaml').write_text(text)


def rewrite(
    original: Path,
    out: Path,
    *,
    compression: CompressionType,
    files: int,
    metadata: bool,
    rename: Callable[[str], str] = lambda topic: topic,
) -> Path:
    """The original bag's messages, decoded and re-encoded by mcap_ros2's writer."""
    messages = list(_decoded(original))
    split_ns = messages[len(messages) // 2].message.log_time
    out.mkdir()
    paths = [out / f'{out.name}_{i}.mcap' for i in range(files)]
    streams = [p.open('wb') for p in paths]
    writers = [Writer(s, chunk_size=64 * 1024, compression=compression) for s in streams]
    schemas: dict[tuple[int, str], Any] = {}
    counts: dict[str, tuple[str, int]] = {}
    for schema, channel, message, decoded in messages:
        i = 0 if message.log_time < split_ns else files - 1
        if (i, schema.name) not in schemas:
            schemas[i, schema.name] = writers[i].register_msgdef(schema.name, schema.data.decode())
        topic = rename(channel.topic)
        writers[i].write_message(
            topic, schemas[i, schema.name], decoded, message.log_time, message.publish_time
        )
        counts[topic] = (schema.name, counts.get(topic, ('', 0))[1] + 1)
    for writer, stream in zip(writers, streams, strict=True):
        writer.finish()
        stream.close()
    if metadata:
        _rosbag2_metadata(out, paths, counts)
    return out


def _leaves(tree: Any, prefix: str = '') -> Iterator[tuple[str, Any]]:
    if isinstance(tree, dict):
        for key, value in tree.items():
            yield from _leaves(value, f'{prefix}/{key}')
    elif isinstance(tree, list):
        for i, value in enumerate(tree):
            yield from _leaves(value, f'{prefix}/{i}')
    else:
        yield prefix, tree


def assert_same_report(got: dict[str, Any], want: dict[str, Any]) -> None:
    """Every key of ``want`` equal in ``got``, numbers to 1e-9 relative (absolute below 1)."""
    got_leaves = dict(_leaves(got))
    for key, value in _leaves(want):
        assert key in got_leaves, key
        if isinstance(value, float) and not isinstance(value, bool):
            assert got_leaves[key] == pytest.approx(value, rel=1e-9, abs=1e-12, nan_ok=True), key
        else:
            assert got_leaves[key] == value, key


VARIANTS = {
    'zstd-split-rosbag2-metadata': {
        'compression': CompressionType.ZSTD,
        'files': 2,
        'metadata': True,
    },
    'lz4-no-metadata': {'compression': CompressionType.LZ4, 'files': 1, 'metadata': False},
    'uncompressed-split-no-metadata-namespace': {
        'compression': CompressionType.NONE,
        'files': 2,
        'metadata': False,
        'rename': lambda t: t if t in ('/clock', '/diagnostics') else f'/car2{t}',
    },
}


@pytest.mark.parametrize('variant', VARIANTS)
def test_another_writers_bag_gives_the_original_report_and_estimates(
    original: Path, tmp_path: Path, variant: str, capsys: pytest.CaptureFixture[str]
) -> None:
    options: dict[str, Any] = VARIANTS[variant]
    foreign = rewrite(original / 'bag', tmp_path / 'foreign', **options)
    assert (
        not (foreign / 'metadata.yaml').exists()
        or 'custom_data' not in (foreign / 'metadata.yaml').read_text()
    )
    namespace = ['--namespace', '/car2'] if 'rename' in options else []
    want = json.loads((original / 'report.json').read_text())
    args = [str(foreign), '--scenario', str(DEMO), *namespace]
    assert main(['compare', *args, '-o', str(tmp_path / 'report')]) == 0
    got = json.loads((tmp_path / 'report' / 'report.json').read_text())
    assert got['recording']['grid']['on_grid'] is True
    assert_same_report(got, want)
    # the estimate bag of the re-written recording holds the original's estimate
    for source, out in ((original / 'bag', 'a'), (foreign, 'b')):
        extra = namespace if source == foreign else []
        scenario = ['--scenario', str(DEMO)] if source == foreign else []
        command = ['estimate', str(source), *scenario, *extra, '--method', 'kalman_rts']
        assert main([*command, '-o', str(tmp_path / out)]) == 0
    capsys.readouterr()
    a = read_run_bag(tmp_path / 'a' / 'demo-kalman_rts' / 'bag').joints[ESTIMATE.name]
    b = read_run_bag(tmp_path / 'b' / 'demo-kalman_rts' / 'bag').joints[ESTIMATE.name]
    np.testing.assert_array_equal(a.stamps_ns, b.stamps_ns)
    np.testing.assert_allclose(b.positions, a.positions, rtol=1e-9, atol=1e-15)


def test_without_a_scenario_anywhere_the_refusal_says_how_to_give_one(
    original: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    foreign = rewrite(
        original / 'bag', tmp_path / 'f', compression=CompressionType.ZSTD, files=2, metadata=True
    )
    for command in ('compare', 'estimate'):
        extra = ['--method', 'kinematic'] if command == 'estimate' else []
        assert main([command, str(foreign), *extra, '-o', str(tmp_path / 'o')]) == 2
        err = capsys.readouterr().err
        assert err.count('\n') == 1
        assert 'holds no vmv scenario' in err
        assert 'pass --scenario FILE' in err


T0_NS = 1_700_000_000 * 10**9  # an epoch time, as a real recorder stamps
STOP_S_M = 200.0
STOP_NS = 1_500_000_000
GAP_M = (250.0, 252.0)


def _joint_state(stamp_ns: int, names: tuple[str, ...], values: Any) -> dict[str, Any]:
    sec, nanosec = divmod(stamp_ns, 10**9)
    return {
        'header': {'stamp': {'sec': sec, 'nanosec': nanosec}, 'frame_id': 'axle'},
        'name': list(names),
        'position': [float(v) for v in values],
        'velocity': [],
        'effort': [],
    }


def _odometry(stamp_ns: int, s_m: float, speed_m_s: float) -> dict[str, Any]:
    sec, nanosec = divmod(stamp_ns, 10**9)
    xyz = {'x': 0.0, 'y': 0.0, 'z': 0.0}
    return {
        'header': {'stamp': {'sec': sec, 'nanosec': nanosec}, 'frame_id': 'odom'},
        'child_frame_id': 'base_link',
        'pose': {
            'pose': {'position': xyz | {'x': s_m}, 'orientation': xyz | {'w': 1.0}},
            'covariance': [0.0] * 36,
        },
        'twist': {
            'twist': {'linear': xyz | {'x': speed_m_s}, 'angular': xyz},
            'covariance': [0.0] * 36,
        },
    }


def real_looking(
    original: Path, out: Path, truth: bool = False, vertical: bool = True
) -> tuple[Path, dict[str, Any]]:
    """The demo's measurement as a real vehicle's recorder would give it, without truth.

    Topics /car2/axle and /car2/odom; the vehicle runs 24-36 m/s along s and stands 1.5 s at
    s = 200 m (the axle keeps sending, with noise); the axle's messages are stamped when the
    vehicle was at their s, with 0.2 ms jitter, the odometer's at 50 Hz of its own; 2 m of axle
    messages are lost after s = 250 m and 5 are recorded twice. One lz4 .mcap file, no
    metadata.yaml. ``truth``: with the track's truth and the vehicle's state on /car2/truth and
    /car2/state, stamped as the axle's messages; ``vertical`` False: an axle that measures the
    lateral motion only. Returns the file and the facts built in.
    """
    bag = read_run_bag(original / 'bag')
    rng = np.random.default_rng(7)
    s_k = bag.odometry_s_m
    measurement = bag.joints[MEASUREMENT.name]
    width = 3 if vertical else 2  # wheelset_1/lateral, wheelset_1/yaw[, wheelset_1/vertical]
    names = measurement.names[:width]
    others = {'truth': bag.joints['/track/truth'], 'state': bag.joints['/vehicle/state']}
    if not truth:
        others = {}
    s_fine = np.linspace(0.0, s_k[-1], 100_001)
    speed = 30.0 + 6.0 * np.sin(2 * math.pi * s_fine / 130.0)
    t_fine = np.concatenate([[0.0], np.cumsum(np.diff(s_fine) / speed[1:]) * 1e9])
    t_fine += np.where(s_fine > STOP_S_M, STOP_NS, 0)
    arrive = float(np.interp(STOP_S_M, s_fine, t_fine))

    def s_at(t: Any) -> Any:
        moving = np.interp(t, t_fine, s_fine)
        return np.where((t >= arrive) & (t <= arrive + STOP_NS), STOP_S_M, moving)

    messages: list[tuple[int, str, dict[str, Any]]] = []
    keep = ~((s_k > GAP_M[0]) & (s_k < GAP_M[1]))
    t_k = np.interp(s_k, s_fine, t_fine) + rng.uniform(-2e5, 2e5, s_k.size)
    stop = int(np.argmin(np.abs(s_k - STOP_S_M)))
    t_k[stop] = arrive  # the axle reports as the vehicle arrives
    for k in np.flatnonzero(keep):
        stamp = T0_NS + round(t_k[k])
        messages.append(
            (stamp, 'axle', _joint_state(stamp, names, measurement.positions[k, :width]))
        )
        for kind, series in others.items():
            messages.append((stamp, kind, _joint_state(stamp, series.names, series.positions[k])))
    standing = np.arange(arrive + 3e7, arrive + STOP_NS - 3e7, 1e9 / 120.0)
    for t in standing:  # standing still: the value at the stop plus the sensor's noise
        values = measurement.positions[stop] + rng.normal(0.0, 5e-5, 3)
        stamp = T0_NS + round(t)
        messages.append((stamp, 'axle', _joint_state(stamp, names, values[:width])))
        for kind, series in others.items():
            at_stop = series.positions[stop]
            messages.append((stamp, kind, _joint_state(stamp, series.names, at_stop)))
    axle_messages = [m for m in messages if m[1] == 'axle']
    for stamp, _, message in axle_messages[100:105]:  # recorded twice, logged later
        messages.append((stamp + 50_000_000, 'axle', message))
    t_odo = np.arange(0.0, t_fine[-1], 2e7) + rng.uniform(-1e6, 1e6)
    s_odo = s_at(t_odo)
    v_odo = np.where(s_odo == STOP_S_M, 0.0, np.interp(s_odo, s_fine, speed))
    for t, s, v in zip(t_odo, s_odo, v_odo, strict=True):
        stamp = T0_NS + round(t)
        messages.append((stamp, 'odom', _odometry(stamp, float(s), float(v))))
    messages.sort(key=lambda m: m[0])
    schemas = {m.schema.name: m.schema for m in _decoded(original / 'bag')}
    out.mkdir()
    path = out / 'car2.mcap'
    with path.open('wb') as stream:
        writer = Writer(stream, chunk_size=32 * 1024, compression=CompressionType.LZ4)
        axle = writer.register_msgdef(
            'sensor_msgs/msg/JointState', schemas['sensor_msgs/msg/JointState'].data.decode()
        )
        odom = writer.register_msgdef(
            'nav_msgs/msg/Odometry', schemas['nav_msgs/msg/Odometry'].data.decode()
        )
        topics = {
            'axle': ('/car2/axle', axle),
            'odom': ('/car2/odom', odom),
            'truth': ('/car2/truth', axle),
            'state': ('/car2/state', axle),
        }
        for log_time, kind, message in messages:
            topic, schema = topics[kind]
            writer.write_message(topic, schema, message, log_time + 10**6, log_time)
        writer.finish()
    return path, {'standing': standing.size, 'stop_index': stop}


TOPICS = ['--topics', 'measurement=/car2/axle', 'odometry=/car2/odom']


@pytest.fixture(scope='module')
def recording(
    original: Path, tmp_path_factory: pytest.TempPathFactory
) -> tuple[Path, dict[str, Any]]:
    return real_looking(original, tmp_path_factory.mktemp('car2') / 'car2')


def test_a_recording_without_truth_gives_an_estimate_bag_and_a_report_without_verdicts(
    original: Path,
    recording: tuple[Path, dict[str, Any]],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    path, facts = recording
    command = ['estimate', str(path), '--scenario', str(DEMO), *TOPICS, '--method', 'kalman']
    assert main([*command, '-o', str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f'no track/truth in {path}: no truth-based verdict exists')
    assert 'windows of 200 m trusted (no verdict beside them: no truth)' in out
    folder = tmp_path / 'demo-kalman'
    report = json.loads((folder / 'report.json').read_text())
    assert report['truth'] is False
    assert report['verdict'] is None
    assert 'no truth-based verdict exists' in report['verdicts']
    assert 'estimators' not in report
    assert not any(
        key.endswith('/verdict') and v for key, v in _leaves(report) if key != '/verdict'
    )
    assert report['response']['kind'] is None
    windows = report['windows']
    assert windows
    assert all(w['verdict'] is None for w in windows)
    assert all(isinstance(w['trusted'], bool) and w['nis_mean'] > 0 for w in windows)
    assert report['health']['nis_mean'] > 0
    assert report['recording']['topics'] == {
        'measurement': '/car2/axle',
        'odometry': '/car2/odom',
    }
    grid = report['recording']['grid']
    assert grid['on_grid'] is False
    assert grid['repeated_stamps'][MEASUREMENT.name] == 5
    assert (
        facts['standing'] - 1 <= grid['standstill_samples'][MEASUREMENT.name] <= facts['standing']
    )
    assert len(grid['gaps_m']) == 1
    start, end = grid['gaps_m'][0]
    # the last sample before and the first after the lost 2 m (s to the stamps' 7 mm jitter)
    assert GAP_M[0] - 0.26 < start < GAP_M[0] + 0.01
    assert GAP_M[1] - 0.01 < end < GAP_M[1] + 0.26
    assert grid['recorded_speed_m_s']['min'] == pytest.approx(24.0, abs=0.1)
    assert grid['recorded_speed_m_s']['max'] == pytest.approx(36.0, abs=0.1)
    assert 'No truth-based verdict exists' in (folder / 'report.md').read_text()
    # the estimate bag: on the distance grid, stamped with the recorded time, NaN in the gap
    estimate_bag = read_run_bag(folder / 'bag')
    series = estimate_bag.joints[ESTIMATE.name]
    assert np.all(np.diff(series.stamps_ns) > 0)
    assert series.stamps_ns[0] >= T0_NS
    s_grid = estimate_bag.odometry_s_m
    np.testing.assert_allclose(np.diff(s_grid), grid['spacing_m'], rtol=1e-9)
    alignment = series.position('alignment')
    in_gap = (s_grid > start) & (s_grid < end)
    assert np.all(np.isnan(alignment[in_gap]))
    assert np.all(np.isfinite(alignment[~in_gap]))
    assert np.all(series.position('alignment_std')[~in_gap] > 0)
    # it is the track: the truth (kept out of the recording) at the same s, after the run-in
    truth = read_run_bag(original / 'bag')
    alignment_truth = np.interp(
        s_grid, truth.odometry_s_m, truth.joints['/track/truth'].position('alignment')
    )
    steady = (s_grid >= 40.0) & ~in_gap
    error = alignment[steady] - alignment_truth[steady]
    nrmse = np.sqrt(np.mean(error**2) / np.mean(alignment_truth[steady] ** 2))
    assert nrmse < 0.02
    # its stamps are the recorded times, off any time grid: bag info counts no losses
    capsys.readouterr()
    assert main(['bag', 'info', str(folder / 'bag')]) == 0
    info = capsys.readouterr().out
    assert 'vmv run    no' in info
    assert 'losses     no topic on a sample grid' in info
    assert main([*command, '-o', str(tmp_path), '--json']) == 0
    assert json.loads(capsys.readouterr().out)['verdict'] is None


def test_compare_refuses_a_recording_without_truth(
    recording: tuple[Path, dict[str, Any]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path, _ = recording
    assert main(['compare', str(path), '--scenario', str(DEMO), *TOPICS]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1
    assert f'{path} has no /track/truth (truth): there is nothing to compare against' in err
    assert '--topics truth=TOPIC' in err
    assert f'`vmv estimate {path} --method METHOD`' in err


@pytest.mark.parametrize(
    ('extra', 'expected'),
    [
        ([], 'has no topic /vehicle/measurement for the measurement (sensor_msgs/msg/JointState'),
        ([], 'name the recorded one with --topics measurement=TOPIC or --namespace NS'),
        (
            ['--topics', 'measurement=/car2/odom'],
            'topic /car2/odom (measurement) is nav_msgs/msg/Odometry, vmv reads the measurement '
            'from sensor_msgs/msg/JointState',
        ),
        (['--topics', 'axle=/car2/axle'], '--topics takes ROLE=TOPIC with ROLE one of clock, '),
        (
            ['--topics', 'measurement=/car2/axle', 'odometry=/car2/axle'],
            '--topics names /car2/axle for measurement and odometry',
        ),
        (
            ['--topics', 'measurement=/car2/axle'],
            'has no topic /vehicle/odometry for the odometry (nav_msgs/msg/Odometry',
        ),
    ],
)
def test_every_refusal_is_one_line_naming_what_is_missing(
    recording: tuple[Path, dict[str, Any]],
    extra: list[str],
    expected: str,
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
) -> None:
    path, _ = recording
    command = ['estimate', str(path), '--scenario', str(DEMO), '--method', 'raw', *extra]
    assert main([*command, '-o', str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1
    assert expected in err


def test_a_measurement_without_the_axle_joints_is_refused(
    original: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    command = ['estimate', str(original / 'bag'), '--topics', 'measurement=/track/truth']
    assert main([*command, '--method', 'raw', '-o', str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1
    assert "the measurement /track/truth has joints ['alignment'," in err
    assert 'vmv needs wheelset_1/lateral, wheelset_1/yaw (' in err


def test_compare_scores_a_resampled_recording_with_truth(
    original: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the real-looking recording with truth and state at the axle's stamps: on the distance grid
    # the truth and the estimate meet at the same s, so the scores are the original's but for
    # what resampling adds (7 mm stamp jitter in s, the linear bridge over the 2 m gap)
    path, _ = real_looking(original, tmp_path / 'car2', truth=True)
    topics = [*TOPICS, 'truth=/car2/truth', 'state=/car2/state']
    command = ['compare', str(path), '--scenario', str(DEMO), *topics, '-o', str(tmp_path)]
    assert main(command) == 0
    out = capsys.readouterr().out
    assert '  grid: resampled to ' in out
    got = json.loads((tmp_path / 'report.json').read_text())
    want = json.loads((original / 'report.json').read_text())
    assert got['recording']['grid']['gaps_m']
    assert got['dropped'] == 0
    for method in ('kinematic', 'wiener', 'kalman'):
        d1, d1_want = (r['estimators'][method]['alignment']['bands']['D1'] for r in (got, want))
        assert d1['verdict'] == d1_want['verdict'] == 'pass'
        # measured: kinematic 0.1565/0.1566, wiener 0.0213/0.0200, kalman 0.0049/0.0032
        assert d1['nrmse'] == pytest.approx(d1_want['nrmse'], abs=0.005)
    assert got['response']['gain'] == pytest.approx(want['response']['gain'], rel=1e-2)


def test_an_axle_without_the_vertical_channel_gives_the_same_alignment(
    original: Path,
    recording: tuple[Path, dict[str, Any]],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    # the lateral estimators never read the vertical channel: the same alignment to the bit,
    # and no level
    lateral_only, _ = real_looking(original, tmp_path / 'lateral', vertical=False)
    runs = {}
    for name, path in (('full', recording[0]), ('lateral', lateral_only)):
        command = ['estimate', str(path), '--scenario', str(DEMO), *TOPICS, '--method', 'wiener']
        assert main([*command, '-o', str(tmp_path / name)]) == 0
        folder = tmp_path / name / 'demo-wiener'
        runs[name] = (
            json.loads((folder / 'report.json').read_text()),
            read_run_bag(folder / 'bag').joints[ESTIMATE.name],
        )
    (full, full_bag), (lateral, lateral_bag) = runs['full'], runs['lateral']
    assert lateral['estimate']['level'] is None
    assert full['estimate']['level']['bands']['D1']['rms_m'] > 0
    assert lateral['estimate']['alignment'] == full['estimate']['alignment']
    np.testing.assert_array_equal(
        lateral_bag.position('alignment'), full_bag.position('alignment')
    )
    assert np.all(np.isnan(lateral_bag.position('level')))
    # a comparison scores the level, so it needs the vertical channel
    with_truth, _ = real_looking(original, tmp_path / 'truth', truth=True, vertical=False)
    topics = [*TOPICS, 'truth=/car2/truth', 'state=/car2/state']
    assert main(['compare', str(with_truth), '--scenario', str(DEMO), *topics]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1
    assert 'has no joint wheelset_1/vertical; the report scores the level from it' in err


def test_a_simulated_run_with_odometry_error_is_compared_on_its_time_grid(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the odometer reads 0.5 % long with noise, the truth is on the true distance: a recording
    # stamped as a simulation keeps its time grid, so compare repeats the comparator's report
    scenario = load_scenario(REPO / 'config' / 'cases' / 'german_low_30_drift.yaml')
    scenario = dataclasses.replace(
        scenario, run=dataclasses.replace(scenario.run, distance_m=400.0)
    )
    folder, report = run_offline(scenario, tmp_path, plots=False)
    foreign = rewrite(
        folder / 'bag', tmp_path / 'f', compression=CompressionType.ZSTD, files=2, metadata=True
    )
    for bag, extra in (
        (folder / 'bag', []),
        (foreign, ['--scenario', str(folder / 'scenario.yaml')]),
    ):
        out = tmp_path / ('a' if not extra else 'b')
        assert main(['compare', str(bag), *extra, '-o', str(out)]) == 0
        again = json.loads((out / 'report.json').read_text())
        assert again['recording']['grid']['on_grid'] is True
        assert again['recording']['grid']['recorded_speed_m_s']['mean'] != pytest.approx(30.0)
        assert_same_report(again, report)
