"""The run folder of DESIGN.md: runs/<name>/{bag/, scenario.yaml, report.json, report.md, *.png}.

A namespaced node (``__ns:=/car2``) writes ``runs/car2/<name>/``. A recorder holds an exclusive
lock (``fcntl.flock``) on the folder's ``.recording`` file while it records; the kernel drops it
when the process ends, however it ends, so a folder is never reported as held by a dead recorder,
and a folder a live recorder holds is never replaced.
"""

import fcntl
import os
import shutil
from pathlib import Path

from vmv.errors import PipelineError
from vmv.scenario import Scenario, scenario_to_yaml

__all__ = ['RunFolderLock', 'bag_path', 'claim_run_folder', 'prepare_run_folder']

LOCK_FILE = '.recording'
_RUN_FILES = {
    'bag',
    'scenario.yaml',
    'report.json',
    'report.md',
    'along_s.png',
    'bands.png',
    LOCK_FILE,
}


def bag_path(folder: Path) -> Path:
    """The rosbag2 directory inside a run folder."""
    return folder / 'bag'


class RunFolderLock:
    """The recorder's hold on its run folder; :meth:`release` (or the process's end) drops it."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fd: int | None = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError as error:
            os.close(self._fd)
            self._fd = None
            raise PipelineError(f'{path.parent} is being recorded by another process') from error
        os.ftruncate(self._fd, 0)
        os.write(self._fd, f'{os.getpid()}\n'.encode())

    def release(self) -> None:
        """Remove the lock file and unlock; idempotent."""
        if self._fd is not None:
            self.path.unlink(missing_ok=True)
            os.close(self._fd)
            self._fd = None


def _holder(folder: Path) -> str | None:
    """The pid (as written) of a live process holding ``folder``'s lock, else None."""
    path = folder / LOCK_FILE
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return os.read(fd, 32).decode(errors='replace').strip() or '?'
    finally:
        os.close(fd)  # closing drops a shared lock we got
    return None


def claim_run_folder(
    output_dir: Path, scenario: Scenario, namespace: str = '/'
) -> tuple[Path, RunFolderLock]:
    """Create ``output_dir/[namespace/]<name>`` holding scenario.yaml, locked for a recorder.

    An earlier run of that name is replaced, unless a live recorder holds it or it holds files
    that are not part of a vmv run (so a typo in ``-o`` cannot delete unrelated data).
    """
    parts = [p for p in namespace.split('/') if p]
    folder = Path(output_dir, *parts, scenario.name)
    if folder.exists():
        holder = _holder(folder)
        if holder is not None:
            raise PipelineError(
                f'{folder} is being recorded by a live recorder (pid {holder}); choose another '
                'output directory, namespace or scenario name'
            )
        foreign = sorted(p.name for p in folder.iterdir() if p.name not in _RUN_FILES)
        if foreign:
            raise PipelineError(
                f'{folder} exists and holds files that are not part of a vmv run ({foreign[:3]}); '
                'choose another output directory or scenario name'
            )
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    lock = RunFolderLock(folder / LOCK_FILE)
    (folder / 'scenario.yaml').write_text(scenario_to_yaml(scenario))
    return folder, lock


def prepare_run_folder(output_dir: Path, scenario: Scenario) -> Path:
    """:func:`claim_run_folder` for a run written at once (offline): the lock is not kept."""
    folder, lock = claim_run_folder(output_dir, scenario)
    lock.release()
    return folder
