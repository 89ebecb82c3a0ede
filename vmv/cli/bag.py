"""`vmv bag …`: inspect a recorded bag (``info``) and rebuild one a killed recorder left (``repair``)."""

import argparse
import json
from pathlib import Path

from bags.info import bag_info, format_info
from bags.repair import RepairReport, repair_bag

__all__ = ['add_parsers', 'format_repair']


def _info(args: argparse.Namespace) -> int:
    info = bag_info(args.bag)
    print(json.dumps(info.to_json(), indent=2) if args.json else format_info(info))
    return 0


def format_repair(report: RepairReport) -> str:
    """What ``vmv bag repair`` did, for people."""
    if not report.repaired:
        return f'{report.bag}: {report.mcap.name} is complete and indexed; nothing to repair'
    span = (
        'no messages'
        if report.start_ns is None or report.end_ns is None
        else f'log time {report.start_ns * 1e-9:.3f} s to {report.end_ns * 1e-9:.3f} s'
    )
    lines = [
        f'repaired {report.bag}: rebuilt {report.mcap.name} and metadata.yaml '
        f'(original kept as {report.mcap.name}.orig, metadata.yaml.orig if there was one)',
        *(f'  found: {problem}' for problem in report.problems),
        f'  recovered {report.messages} messages, {span}:',
        *(f'    {topic}  {count}' for topic, count in report.recovered.items()),
        f'  discarded {report.discarded_bytes} bytes after the last complete record',
    ]
    if report.lost_s is not None:
        spans = ', '.join(f'{a * 1e-9:.3f}–{b * 1e-9:.3f} s' for a, b in report.lost_spans_ns)
        lines.append(
            f'  lost: {report.lost_s:.3f} s of log time in cut-off or unreadable chunks ({spans})'
        )
    lines.append(
        '  lost: whatever the writer still held in memory (for vmv recordings less than one '
        'chunk, 1 s of log time, after the last chunk it wrote)'
    )
    return '\n'.join(lines)


def _repair(args: argparse.Namespace) -> int:
    print(format_repair(repair_bag(args.bag)))
    return 0


def add_parsers(subparsers: 'argparse._SubParsersAction[argparse.ArgumentParser]') -> None:
    """Register ``bag`` with ``info`` and ``repair``."""
    bag = subparsers.add_parser('bag', help='inspect or repair a recorded rosbag2 MCAP bag')
    sub = bag.add_subparsers(dest='bag_command', required=True)
    p = sub.add_parser(
        'info', help='topics, types, counts, duration, sample grid and losses of a bag'
    )
    p.add_argument('bag', type=Path, help='rosbag2 directory')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.set_defaults(func=_info)
    p = sub.add_parser(
        'repair',
        help='rebuild summary, index and metadata.yaml of a bag whose recording was killed',
    )
    p.add_argument('bag', type=Path, help='rosbag2 directory')
    p.set_defaults(func=_repair)
