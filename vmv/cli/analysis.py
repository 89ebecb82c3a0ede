"""``vmv compare`` and ``vmv estimate``: the report, or one method's estimate, of any recording.

Both read vmv's own bags, ``ros2 bag record`` recordings of the vmv topics and recordings of a
real vehicle (vmv/recording.py): ``--scenario FILE`` when the bag carries no vmv scenario,
``--topics ROLE=TOPIC ...`` and ``--namespace NS`` for other topic names.
"""

import argparse
import dataclasses
import json
from pathlib import Path
from typing import Any

from bags.topic_map import ROLES, TopicMap
from vmv.estimators import estimator_names
from vmv.recording import Recording, load_recording

__all__ = ['add_parsers', 'estimate_headline']


def _recording(args: argparse.Namespace, need_truth: bool = False) -> Recording:
    topics = TopicMap.parse(args.topics or (), args.namespace or '')
    return load_recording(args.bag, args.scenario, topics, need_truth=need_truth)


def _grid_line(recording: Recording) -> str:
    grid = recording.grid.as_dict()
    if grid['on_grid']:
        return f'  grid: recorded on the scenario grid ({grid["samples"]} samples)'
    speed = grid['recorded_speed_m_s']
    return (
        f'  grid: resampled to {grid["samples"]} samples every {grid["spacing_m"]:.4g} m '
        f'(s {grid["start_s_m"]:.1f} to {grid["end_s_m"]:.1f} m, speed {speed["min"]:.2f}-'
        f'{speed["max"]:.2f} m/s); {len(grid["gaps_m"])} gaps bridged, '
        f'{sum(grid["standstill_samples"].values())} standstill samples merged, '
        f'{sum(grid["repeated_stamps"].values())} repeated stamps dropped'
    )


def _cmd_compare(args: argparse.Namespace) -> int:
    from vmv.cli.run import print_run
    from vmv.report import write_report

    recording = _recording(args, need_truth=True)
    folder = args.output or recording.path.resolve().parent
    folder.mkdir(parents=True, exist_ok=True)
    extra = {'recording': recording.describe()}
    report = write_report(folder, recording.bag, recording.scenario, recording.losses(), extra)
    print_run(folder, report, args.json)
    if not recording.grid.on_grid and not args.json:
        print(_grid_line(recording))
    return 0


def estimate_headline(folder: Path, recording: Recording, report: dict[str, Any]) -> str:
    """What ``vmv estimate`` prints: where the outputs are, and the verdict or that there is none."""
    method = report.get('method') or ''
    lines = [f'estimate bag: {folder / "bag"}   report: {folder / "report.md"}']
    lines.append(_grid_line(recording))
    if recording.has_truth:
        return '\n'.join(lines)
    estimate = report['estimate']
    std = estimate['alignment_std_m']
    d1 = estimate['alignment']['bands']['D1']['rms_m']
    lines = [
        f'no track/truth in {recording.path}: no truth-based verdict exists (no error, NRMSE, '
        'pass or fail)',
        *lines,
        f'  {method} alignment D1 RMS {d1 * 1e3:.3f} mm; '
        + (
            f'posterior std median {std["median"] * 1e3:.3f} mm'
            if std
            else f'no uncertainty from {method}'
        ),
    ]
    health = report['health']
    if health is not None:
        lines.append(
            f'  health: NIS mean {health["nis_mean"]:.3f}, '
            + ('consistent' if health['consistent'] else 'NOT consistent')
        )
    windows = report['windows']
    lines.append(
        f'  trust flag: {sum(w["trusted"] for w in windows)} of {len(windows)} windows of 200 m '
        'trusted (no verdict beside them: no truth)'
    )
    return '\n'.join(lines)


def _cmd_estimate(args: argparse.Namespace) -> int:
    from vmv.estimate_run import estimate_recording
    from vmv.run_folder import prepare_run_folder

    recording = _recording(args)
    named = dataclasses.replace(
        recording.scenario, name=f'{recording.scenario.name}-{args.method}'
    )
    folder = prepare_run_folder(args.output or Path('runs') / 'estimates', named)
    report = estimate_recording(recording, args.method, folder)
    if recording.has_truth and args.json:
        print(json.dumps(report['estimators'][args.method]))
    elif args.json:
        print(json.dumps(report))
    else:
        print(estimate_headline(folder, recording, report | {'method': args.method}))
        if recording.has_truth:
            entry = report['estimators'][args.method]
            for channel in ('alignment', 'level'):
                for band, b in entry[channel]['bands'].items():
                    nrmse = '-' if b['nrmse'] is None else f'{b["nrmse"]:.3f}'
                    print(f'{args.method} {channel:9s} {band:5s} {b["verdict"]:9s} NRMSE {nrmse}')
    return 0


def _recording_options(p: argparse.ArgumentParser) -> None:
    p.add_argument('bag', type=Path, help='rosbag2 directory, directory of .mcap files, or .mcap')
    p.add_argument(
        '--scenario',
        type=Path,
        metavar='FILE',
        help='scenario (vehicle, sensor, estimator) for a bag without vmv/scenario custom data; '
        "overrides the bag's own",
    )
    p.add_argument(
        '--topics',
        nargs='+',
        metavar='ROLE=TOPIC',
        help=f'recorded topic of a role ({", ".join(ROLES)}), e.g. measurement=/car2/axle '
        '(give the bag before --topics)',
    )
    p.add_argument(
        '--namespace', metavar='NS', help='namespace of the unmapped vmv topics, e.g. /car2'
    )


def add_parsers(subparsers: 'argparse._SubParsersAction[argparse.ArgumentParser]') -> None:
    """Register ``compare`` and ``estimate``."""
    compare = subparsers.add_parser(
        'compare', help='recompute the report (metrics, verdicts) of any recording with truth'
    )
    _recording_options(compare)
    compare.add_argument(
        '-o', '--output', type=Path, help="folder for the report (default: the bag's parent)"
    )
    compare.add_argument('--json', action='store_true', help='print the report as one JSON object')
    compare.set_defaults(func=_cmd_compare)
    estimate = subparsers.add_parser(
        'estimate',
        help='estimate a recording with one method: estimate bag + report (with or without truth)',
    )
    _recording_options(estimate)
    estimate.add_argument('--method', required=True, choices=estimator_names())
    estimate.add_argument(
        '-o',
        '--output',
        type=Path,
        help='folder that receives <scenario>-<method>/ (default runs/estimates)',
    )
    estimate.add_argument(
        '--json',
        action='store_true',
        help="print the estimator's entry of report.json (with truth) or the whole report",
    )
    estimate.set_defaults(func=_cmd_estimate)
