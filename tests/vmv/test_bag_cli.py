"""`vmv bag info` and `vmv bag repair`: readable reports, one-line errors with exit status 2."""

import json
from pathlib import Path

import pytest

from bags import MEASUREMENT, BagRecorder, Joints, clock_cdr, joints_cdr
from vmv.cli import main

PERIOD_NS = 8_333_333


@pytest.fixture
def bag(tmp_path: Path) -> Path:
    with BagRecorder(tmp_path / 'bag', mcap_stem='run', chunk_duration_ns=10**8) as recorder:
        for k in range(240):
            t = k * PERIOD_NS
            recorder.write('/clock', clock_cdr(t))
            joints = Joints(stamp_ns=t, names=('wheelset_1/lateral',), positions=(0.0,))
            recorder.write(MEASUREMENT.name, joints_cdr(joints))
    return tmp_path / 'bag'


def test_info_prints_topics_grid_and_losses(bag: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(['bag', 'info', str(bag)]) == 0
    out = capsys.readouterr().out
    assert 'grid       period 8.333 ms (120.000 Hz), 240 samples' in out
    assert '/vehicle/measurement' in out
    assert 'losses     none' in out
    assert main(['bag', 'info', '--json', str(bag)]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info['clean'] is True
    assert info['grid'] == {'first_ns': 0, 'period_ns': PERIOD_NS, 'samples': 240}
    counts = {t['name']: t['count'] for t in info['topics']}
    assert counts['/clock'] == counts[MEASUREMENT.name] == 240


def test_repair_then_info(bag: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mcap = bag / 'run.mcap'
    with mcap.open('r+b') as stream:
        stream.truncate(stream.seek(0, 2) * 2 // 3)
    assert main(['bag', 'info', str(bag)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1
    assert err.startswith(f'vmv bag: error: {mcap} has no summary and footer')
    assert f'`vmv bag repair {bag}`' in err
    assert main(['bag', 'repair', str(bag)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f'repaired {bag}: rebuilt run.mcap and metadata.yaml')
    assert 'original kept as run.mcap.orig' in out
    assert '/clock  ' in out
    assert main(['bag', 'info', str(bag)]) == 0
    assert 'losses     none' in capsys.readouterr().out
    assert main(['bag', 'repair', str(bag)]) == 0
    assert 'nothing to repair' in capsys.readouterr().out


@pytest.mark.parametrize('command', ['info', 'repair'])
def test_bad_input_is_one_line_and_exit_status_2(
    tmp_path: Path, command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / 'x.mcap').write_bytes(b'PK\x03\x04 a zip file')
    assert main(['bag', command, str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1
    assert err.startswith(f'vmv bag: error: {tmp_path / "x.mcap"} is not an MCAP file')
    assert main(['bag', command, str(tmp_path / 'missing')]) == 2
    assert 'missing does not exist' in capsys.readouterr().err
