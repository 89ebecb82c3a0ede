"""The DDS pipeline as three processes: comparator, estimator and simulator nodes.

This module starts and supervises the node processes; it does not import ROS itself, so the
command line works (for offline runs) where rclpy is not installed.
"""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

from vmv.errors import PipelineError
from vmv.scenario import Scenario

__all__ = ['NODES', 'dds_environment', 'replay_dds', 'run_dds', 'run_nodes']

#: Node modules in start order: the recorder first, the source last.
NODES = ('comparator', 'estimator', 'simulator')


def dds_environment(base: dict[str, str] | None = None) -> dict[str, str]:
    """Environment for the nodes: DDS on loopback always, the caller's ROS_DOMAIN_ID (none set:
    ROS's default, 0, as for ``ros2 run``, so ``ros2 topic echo`` in another shell sees it)."""
    env = dict(os.environ if base is None else base)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'  # never beyond this machine
    # each node is single-threaded: a BLAS thread pool per process only fights for the cores
    env.setdefault('OPENBLAS_NUM_THREADS', '1')
    # Unbuffered output so that progress lines arrive while the run goes on.
    env['PYTHONUNBUFFERED'] = '1'
    return env


def _forward(name: str, stream: IO[str], sink: IO[str]) -> None:
    for line in stream:
        sink.write(f'[{name}] {line}')
        sink.flush()


def _stop(process: subprocess.Popen[str], grace_s: float) -> None:
    """SIGINT, then SIGTERM, then SIGKILL, each after ``grace_s`` — only our own child."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        if process.poll() is not None:
            return
        process.send_signal(sig)
        try:
            process.wait(timeout=grace_s)
        except subprocess.TimeoutExpired:
            continue


def run_nodes(
    launches: list[tuple[str, list[str]]],
    env: dict[str, str],
    timeout_s: float,
    sink: IO[str],
) -> None:
    """Start ``(node module, arguments)`` in order, wait for them in reverse, stop them cleanly.

    Ctrl-C or SIGTERM of this process is passed on as SIGINT: the nodes end their run (bag,
    report) and exit 0, and this returns as if the run had ended. Raises PipelineError if a node
    exits with a non-zero status or they do not all finish in time.
    """
    processes: list[tuple[str, subprocess.Popen[str]]] = []
    threads = []
    deadline = time.monotonic() + timeout_s
    # explicitly: a shell starts background jobs with SIGINT ignored, and Python keeps that
    previous = {
        sig: signal.signal(sig, signal.default_int_handler)
        for sig in (signal.SIGINT, signal.SIGTERM)
    }
    try:
        for name, args in launches:
            command: Sequence[str] = [sys.executable, '-m', f'ros_nodes.{name}', *args]
            process = subprocess.Popen(
                command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
            )
            processes.append((name, process))
            assert process.stdout is not None
            thread = threading.Thread(
                target=_forward, args=(name, process.stdout, sink), daemon=True
            )
            thread.start()
            threads.append(thread)
        for name, process in reversed(processes):
            remaining = deadline - time.monotonic()
            try:
                code = process.wait(timeout=max(remaining, 0.1))
            except subprocess.TimeoutExpired as error:
                raise PipelineError(f'{name} did not finish within {timeout_s:.0f} s') from error
            if code != 0:
                raise PipelineError(f'{name} exited with status {code}')
    except KeyboardInterrupt:
        sink.write('vmv: interrupted; the nodes end their run\n')
        for _, process in processes:
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
        for name, process in processes:
            _stop(process, grace_s=15.0)
            if process.returncode != 0:
                raise PipelineError(f'{name} exited with status {process.returncode}') from None
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        for _, process in processes:
            _stop(process, grace_s=10.0)
        for thread in threads:
            thread.join(timeout=2.0)
        for _, process in processes:
            if process.stdout is not None:
                process.stdout.close()


def _read_report(folder: Path) -> dict[str, Any]:
    report_path = folder / 'report.json'
    if not report_path.exists():
        raise PipelineError(f'the comparator wrote no report into {folder}')
    report: dict[str, Any] = json.loads(report_path.read_text())
    return report


def _default_timeout(scenario: Scenario, rate: float) -> float:
    duration_s = scenario.run.distance_m / scenario.run.speed_m_s
    return 60.0 + (2.0 * duration_s / rate if rate > 0 else duration_s)


def run_dds(
    scenario_file: Path,
    scenario: Scenario,
    output_dir: Path | None = None,
    timeout_s: float | None = None,
    sink: IO[str] | None = None,
) -> tuple[Path, dict[str, Any]]:
    """Run the three nodes on ``scenario_file``; return the run folder and its report.

    ``scenario`` is the already validated content of the file; ``output_dir`` overrides
    ``comparator.output_dir``. Raises PipelineError if a node fails or the run does not finish
    within ``timeout_s`` (default: twice the paced duration plus a minute).
    """
    out = sink or sys.stdout
    env = dds_environment()
    root = Path(output_dir) if output_dir is not None else Path(scenario.comparator.output_dir)
    ros_args: list[str] = ['--ros-args', '--params-file', str(Path(scenario_file).resolve())]
    if output_dir is not None:
        ros_args += ['-p', f'comparator.output_dir:={root.resolve()}']
    rtf = scenario.pipeline.real_time_factor
    out.write(
        f'vmv: {scenario.name}: {scenario.run.distance_m:g} m at {scenario.run.speed_m_s:g} m/s '
        f'({scenario.run.distance_m / scenario.run.speed_m_s:.1f} s simulated, real-time factor '
        f'{rtf:g}), ROS_DOMAIN_ID={env.get("ROS_DOMAIN_ID", "0 (default)")}, discovery '
        f'{env["ROS_AUTOMATIC_DISCOVERY_RANGE"]}\n'
    )
    launches = [(name, ros_args) for name in NODES]
    run_nodes(launches, env, timeout_s or _default_timeout(scenario, rtf), out)
    folder = root / scenario.name
    return folder, _read_report(folder)


def replay_dds(
    bag: Path,
    scenario_file: Path,
    scenario: Scenario,
    output_dir: Path,
    rate: float = 0.0,
    timeout_s: float | None = None,
    sink: IO[str] | None = None,
) -> tuple[Path, dict[str, Any]]:
    """Re-estimate a recorded run: replay its bag (without its estimates) into new nodes.

    The estimator and comparator run on ``scenario_file`` (the recorded run's scenario) and write
    a new run folder under ``output_dir``, which must not be where the recording lives.
    """
    out = sink or sys.stdout
    folder = Path(output_dir).resolve() / scenario.name
    if Path(bag).resolve().is_relative_to(folder):
        raise PipelineError(
            f'the replayed run would overwrite its own bag {bag}; choose another -o'
        )
    env = dds_environment()
    node_args = [
        '--ros-args',
        '--params-file',
        str(Path(scenario_file).resolve()),
        '-p',
        f'comparator.output_dir:={Path(output_dir).resolve()}',
    ]
    replay_args = [
        '--ros-args',
        '-p',
        f'bag:={Path(bag).resolve()}',
        '-p',
        f'rate:={rate!r}',
        '-p',
        'estimators:=1',
        '-p',
        'min_subscribers:=1',
        '-p',
        'exclude_topics:=[/track/estimate]',
    ]
    out.write(
        f'vmv: replaying {bag} at rate {rate:g} into estimator and comparator, '
        f'ROS_DOMAIN_ID={env.get("ROS_DOMAIN_ID", "0 (default)")}\n'
    )
    launches = [('comparator', node_args), ('estimator', node_args), ('replay', replay_args)]
    run_nodes(launches, env, timeout_s or _default_timeout(scenario, rate), out)
    return folder, _read_report(folder)
