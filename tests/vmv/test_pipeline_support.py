"""Run folders a live recorder holds are never replaced; the nodes run on the caller's domain."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from vmv import PipelineError, Scenario
from vmv.pipeline import dds_environment
from vmv.run_folder import LOCK_FILE, claim_run_folder

HOLD = """\
import sys, time
from pathlib import Path
from vmv import Scenario
from vmv.run_folder import claim_run_folder
folder, lock = claim_run_folder(Path(sys.argv[1]), Scenario(), '/car2')
(folder / 'bag').mkdir()
print('holding', flush=True)
time.sleep(600)
"""


def test_a_folder_a_live_recorder_holds_is_never_replaced(tmp_path: Path) -> None:
    holder = subprocess.Popen(
        [sys.executable, '-c', HOLD, str(tmp_path)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout is not None
        assert holder.stdout.readline() == 'holding\n'
        folder = tmp_path / 'car2' / 'demo'
        with pytest.raises(PipelineError, match=rf'live recorder \(pid {holder.pid}\)'):
            claim_run_folder(tmp_path, Scenario(), '/car2')
        assert (folder / 'bag').is_dir()  # untouched
        # another namespace, another folder: no conflict
        other, lock = claim_run_folder(tmp_path, Scenario(), '/car3')
        assert other == tmp_path / 'car3' / 'demo'
        lock.release()
        # a recorder killed outright leaves its lock file, but not its lock
        os.kill(holder.pid, signal.SIGKILL)
        holder.wait(timeout=30)
        assert (folder / LOCK_FILE).exists()
        again, lock = claim_run_folder(tmp_path, Scenario(), '/car2')
        assert again == folder
        assert not (folder / 'bag').exists()  # the finished run was replaced
        lock.release()
        assert not (folder / LOCK_FILE).exists()
    finally:
        if holder.poll() is None:
            holder.kill()
            holder.wait()
        if holder.stdout is not None:
            holder.stdout.close()


def test_two_claims_in_one_process_conflict_too(tmp_path: Path) -> None:
    folder, lock = claim_run_folder(tmp_path, Scenario())
    try:
        with pytest.raises(PipelineError, match='live recorder'):
            claim_run_folder(tmp_path, Scenario())
    finally:
        lock.release()
    start = time.monotonic()
    _, lock = claim_run_folder(tmp_path, Scenario())
    lock.release()
    assert time.monotonic() - start < 5.0
    assert folder.is_dir()


def test_the_nodes_run_on_the_callers_domain_or_the_ros_default() -> None:
    env = dds_environment({'PATH': os.environ.get('PATH', ''), 'HOME': '/tmp'})
    assert 'ROS_DOMAIN_ID' not in env  # ROS's default, 0, as for `ros2 run`
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    env = dds_environment({'ROS_DOMAIN_ID': '42', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})
    assert env['ROS_DOMAIN_ID'] == '42'
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'  # never beyond this machine
