"""Running a study on Dask: one offline run per task, cached by task hash, into one table.

By default an embedded ``LocalCluster`` bound to 127.0.0.1 with one single-threaded worker
process per requested worker; with a scheduler address, the user's cluster. Each task runs
:func:`vmv.offline.run_offline` in a scratch folder and returns one row: the task's axis values,
the vehicle's response and every estimator's band metrics and verdicts. Rows are cached as
``<out>/tasks/<hash>.json`` the moment they arrive, so an interrupted study resumes where it
stopped; a failed task is recorded with its error and does not stop the study.
"""

import csv
import json
import shutil
import sys
import tempfile
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

from vmv.errors import VehicleStoppedError
from vmv.study import Study, Task

__all__ = ['flatten_report', 'run_study', 'run_task', 'trust_label', 'write_table']


def trust_label(trusted: bool) -> str:
    """Column word of a window's trust flag."""
    return 'trusted' if trusted else 'untrusted'


def flatten_report(report: dict[str, Any]) -> dict[str, Any]:
    """Table columns of one run: response and per estimator/channel/band metrics."""
    row: dict[str, Any] = {}
    for key, value in report['response'].items():
        row[f'response.{key}'] = value
    for method, entry in report['estimators'].items():
        for channel in ('alignment', 'gauge', 'level'):
            for band, metrics in entry[channel]['bands'].items():
                for name, value in metrics.items():
                    row[f'{method}.{channel}.{band}.{name}'] = value
            forcing = entry[channel].get('forcing')
            for name, value in (forcing or {}).items():
                row[f'{method}.{channel}.forcing.{name}'] = value
        windows = entry['alignment'].get('windows', [])
        for trusted in (True, False):
            for verdict in ('pass', 'fail', 'no-signal'):
                row[f'{method}.alignment.windows.{trust_label(trusted)}.{verdict}'] = sum(
                    w['trusted'] == trusted and w['verdict'] == verdict for w in windows
                )
    row['dropped'] = report['dropped']
    row['stopped'] = report.get('stopped', '')  # why and where the vehicle stopped early
    return row


def run_task(task: Task) -> dict[str, Any]:
    """Run one task in a scratch folder; return its row (never raises)."""
    from vmv.offline import run_offline

    row: dict[str, Any] = {'task': task.index, 'key': task.key, **task.labels}
    if task.invalid is not None:
        return row | {'status': 'failed', 'error': task.invalid, 'wall_s': 0.0}
    start = time.perf_counter()
    scratch = Path(tempfile.mkdtemp(prefix='vmv-task-'))
    try:
        _, report = run_offline(task.scenario(), scratch, plots=False, bag=False, live=False)
        row |= {'status': 'ok', 'error': ''} | flatten_report(report)
    except (
        VehicleStoppedError
    ) as error:  # a result: the vehicle derailed before it could be scored
        row |= {'status': 'stopped', 'error': str(error)}
    except Exception as error:  # a task's failure is data: the study goes on
        last = traceback.extract_tb(error.__traceback__)[-1]
        where = f'{Path(last.filename).name}:{last.lineno}'
        row |= {'status': 'failed', 'error': f'{type(error).__name__}: {error} ({where})'}
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    row['wall_s'] = time.perf_counter() - start
    return row


def _progress(done: int, failed: int, cached: int, total: int, start: float, out: IO[str]) -> None:
    finished = done + failed
    elapsed = time.monotonic() - start
    ran = finished - cached
    rate = ran / elapsed if elapsed > 0 and ran > 0 else 0.0
    left = (total - finished) / rate if rate > 0 else float('nan')
    bar = '#' * round(30 * finished / total) if total else ''
    eta = f'{left:5.0f} s left' if left == left else '  ?   s left'
    out.write(f'\r[{bar:<30}] {finished}/{total} done, {failed} failed, {cached} cached, {eta}')
    out.flush()


def _cluster(workers: int, scheduler: str | None) -> Any:
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    cluster = LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        host='127.0.0.1',
        dashboard_address='127.0.0.1:0',  # loopback, any free port: studies may run side by side
    )
    return Client(cluster), cluster


def run_study(
    study: Study,
    out_dir: Path,
    workers: int = 2,
    scheduler: str | None = None,
    out: IO[str] | None = None,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> list[dict[str, Any]]:
    """Run every task not yet cached in ``out_dir/tasks``; return all rows in task order."""
    stream = out or sys.stderr
    cache = Path(out_dir) / 'tasks'
    cache.mkdir(parents=True, exist_ok=True)
    rows: dict[int, dict[str, Any]] = {}
    pending = []
    for task in study.tasks:
        cached = cache / f'{task.key}.json'
        if cached.is_file():
            rows[task.index] = json.loads(cached.read_text()) | {'task': task.index, **task.labels}
        else:
            pending.append(task)
    n_cached = len(rows)
    failed = sum(1 for r in rows.values() if r['status'] == 'failed')
    start = time.monotonic()
    _progress(len(rows) - failed, failed, n_cached, len(study.tasks), start, stream)
    if pending:
        from distributed import as_completed

        client, cluster = _cluster(workers, scheduler)
        try:
            futures = client.map(run_task, pending, pure=False)
            for future in as_completed(futures):
                row = future.result()
                (cache / f'{row["key"]}.json').write_text(json.dumps(row, allow_nan=True))
                rows[row['task']] = row
                failed += row['status'] == 'failed'
                if on_row is not None:
                    on_row(row)
                _progress(len(rows) - failed, failed, n_cached, len(study.tasks), start, stream)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    stream.write('\n')
    return [rows[i] for i in sorted(rows)]


def write_table(rows: list[dict[str, Any]], path: Path) -> None:
    """All rows as one CSV table (columns: the union over rows, in first-seen order)."""
    columns: dict[str, None] = {}
    for row in rows:
        columns.update(dict.fromkeys(row))
    with Path(path).open('w', newline='') as stream:
        writer = csv.DictWriter(stream, fieldnames=list(columns), restval='')
        writer.writeheader()
        writer.writerows(rows)
