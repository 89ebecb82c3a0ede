"""`vmv sweep`: a parameter study on Dask (one offline run per task) into a study folder."""

import argparse
import json
from pathlib import Path

from vmv.shipped import case_argument, key_value

__all__ = ['add_parsers']


def _cmd_sweep(args: argparse.Namespace) -> int:
    import time

    from vmv.failure_maps import study_markdown, write_maps
    from vmv.study import load_study
    from vmv.sweep import run_study, write_table

    study = load_study(args.study, dict(args.set))
    out = args.output or Path('runs') / 'studies' / study.name
    start = time.monotonic()
    rows = run_study(study, out, workers=args.workers, scheduler=args.scheduler)
    wall = time.monotonic() - start
    write_table(rows, out / 'results.csv')
    maps = write_maps(rows, study.maps, out / 'maps') if study.maps else []
    (out / 'report.md').write_text(study_markdown(study, rows, maps, wall))
    failed = sum(r['status'] == 'failed' for r in rows)
    stopped = sum(r['status'] == 'stopped' for r in rows)
    if args.json:
        summary = {'study': study.name, 'tasks': len(rows), 'failed': failed, 'stopped': stopped}
        paths = {'results': str(out / 'results.csv'), 'report': str(out / 'report.md')}
        print(json.dumps(summary | {'wall_s': wall} | paths))
        return 0
    print(
        f'{len(rows)} tasks ({failed} failed, {stopped} stopped: the vehicle derailed) in '
        f'{wall:.1f} s: {out / "results.csv"}, '
        f'{out / "report.md"}'
    )
    return 0


def add_parsers(commands: 'argparse._SubParsersAction[argparse.ArgumentParser]') -> None:
    """Register ``sweep``."""
    sweep = commands.add_parser(
        'sweep', help='run a parameter study on Dask (one offline run per task)'
    )
    sweep.add_argument(
        'study', type=case_argument, help='study file (base scenario and axes) or shipped study'
    )
    where = sweep.add_mutually_exclusive_group()
    where.add_argument('--workers', type=int, default=2, help='local worker processes (127.0.0.1)')
    where.add_argument('--scheduler', help='address of an existing Dask scheduler')
    sweep.add_argument(
        '-o', '--output', type=Path, help='study folder (default runs/studies/<name>)'
    )
    sweep.add_argument(
        '--set',
        type=key_value,
        action='append',
        default=[],
        metavar='KEY=VALUE',
        help='scenario key for every task (typed as in a params file; empty: the empty string), '
        'repeatable',
    )
    sweep.add_argument('--json', action='store_true', help='print the summary as one JSON object')
    sweep.set_defaults(func=_cmd_sweep)
