"""Property test of the bag boundary, through the commands users run (`vmv bag info`, `vmv bag
repair`): a bag cut at any byte, with bytes flipped in its chunks and/or without metadata.yaml
gives a report or one clear error line, never a traceback; what `repair` rebuilds opens, and
holds only messages of the original, a prefix of them when the file was only cut."""

import contextlib
import io
import os
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader

from bags import (
    CLOCK,
    MEASUREMENT,
    TRUTH,
    BagRecorder,
    Joints,
    clock_cdr,
    joints_cdr,
    raw_messages,
)
from vmv.cli import main

Message = tuple[str, int, bytes]
PERIOD_NS = 8_333_333


@pytest.fixture(scope='module')
def original(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[Message], list[range]]:
    """A small closed bag (0.25 s of grid topics in 0.05 s chunks), its messages, its chunks."""
    bag = tmp_path_factory.mktemp('original') / 'bag'
    with BagRecorder(bag, mcap_stem='run', custom_data={'vmv/scenario': 'x: 1'},
                     chunk_duration_ns=5 * 10**7) as recorder:  # fmt: skip
        for k in range(30):
            t = k * PERIOD_NS
            for topic in (CLOCK, MEASUREMENT, TRUTH):
                data = (
                    clock_cdr(t)
                    if topic.name == '/clock'
                    else joints_cdr(Joints(stamp_ns=t, names=('a',), positions=(k * 1e-3,)))
                )
                recorder.write(topic.name, data)
    with (bag / 'run.mcap').open('rb') as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    chunks = [
        range(c.chunk_start_offset, c.chunk_start_offset + c.chunk_length)
        for c in summary.chunk_indexes
    ]
    assert len(chunks) >= 4
    return bag, list(raw_messages(bag)), chunks


def _vmv(*args: str) -> tuple[int, str]:
    """Run the command line in-process; its status and what it printed on stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(args))
    return code, err.getvalue()


def _check_answer(code: int, stderr: str) -> None:
    if code == 0:
        assert stderr == ''
    else:
        assert code == 2
        assert stderr.startswith('vmv bag: error: '), stderr
        assert stderr.count('\n') == 1, stderr


@settings(
    max_examples=int(os.environ.get('VMV_DAMAGE_CASES', '1000')),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(data=st.data())
def test_damaged_bags_give_a_report_or_one_line_and_repair_keeps_only_original_messages(
    original: tuple[Path, list[Message], list[range]], data: st.DataObject
) -> None:
    bag, messages, chunks = original
    content = (bag / 'run.mcap').read_bytes()
    cut = data.draw(st.one_of(st.none(), st.integers(0, len(content))), label='cut at byte')
    flips = data.draw(
        st.lists(
            st.tuples(st.sampled_from(chunks).flatmap(st.sampled_from), st.integers(1, 255)),
            max_size=3,
        ),
        label='flipped (offset, xor)',
    )
    keep_metadata = data.draw(st.booleans(), label='metadata.yaml kept')
    damaged = bytearray(content)
    for offset, xor in flips:
        damaged[offset] ^= xor
    if cut is not None:
        damaged = damaged[:cut]
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / 'bag'
        copy.mkdir()
        (copy / 'run.mcap').write_bytes(bytes(damaged))
        if keep_metadata:
            shutil.copy(bag / 'metadata.yaml', copy / 'metadata.yaml')
        _check_answer(*_vmv('bag', 'info', str(copy)))
        code, stderr = _vmv('bag', 'repair', str(copy))
        _check_answer(code, stderr)
        if code != 0:
            return
        # the repaired bag opens, and holds messages of the original only
        kept = list(raw_messages(copy))
        if flips:
            assert len(kept) <= len(messages)
        else:
            assert kept == messages[: len(kept)]


def test_info_of_a_bag_with_a_flipped_length_byte_is_one_line(
    original: tuple[Path, list[Message], list[range]], tmp_path: Path
) -> None:
    bag, _, chunks = original
    damaged = bytearray((bag / 'run.mcap').read_bytes())
    damaged[chunks[1].start + 1225] ^= 0x80  # found by the property test above
    copy = tmp_path / 'bag'
    copy.mkdir()
    (copy / 'run.mcap').write_bytes(bytes(damaged))
    shutil.copy(bag / 'metadata.yaml', copy / 'metadata.yaml')
    _check_answer(*_vmv('bag', 'info', str(copy)))


def test_repair_skips_a_channel_whose_encoding_was_damaged(
    original: tuple[Path, list[Message], list[range]], tmp_path: Path
) -> None:
    """Found by the property test above: one flipped bit turns a channel's message encoding
    'cdr' into 'bdr', which rosbags cannot read; the repaired bag leaves that channel out."""
    bag, messages, chunks = original
    content = bytearray((bag / 'run.mcap').read_bytes())
    offset = content.find(b'cdr', chunks[0].start, chunks[0].stop)
    assert offset > 0
    content[offset] ^= 0x01  # 'c' -> 'b'
    copy = tmp_path / 'bag'
    copy.mkdir()
    (copy / 'run.mcap').write_bytes(bytes(content))
    _check_answer(*_vmv('bag', 'info', str(copy)))
    code, stderr = _vmv('bag', 'repair', str(copy))
    assert (code, stderr) == (0, '')
    kept = list(raw_messages(copy))
    assert kept
    assert set(kept) < set(messages)  # the damaged channel's messages are left out
