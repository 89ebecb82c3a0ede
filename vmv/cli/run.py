"""`vmv demo`, `vmv run` and `vmv replay`: a run of the pipeline (DDS or in-process) into a run
folder, and a recorded bag played again; each prints the run's headline or, with ``--json``, its
report."""

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from vmv.errors import PipelineError
from vmv.scenario import load_scenario
from vmv.shipped import case_argument, config_dir

__all__ = ['add_parsers', 'print_run']


def _headline(folder: Path, report: dict[str, Any]) -> str:
    lines = [
        f'run folder: {folder}',
        f'  bag: {folder / "bag"}   report: {folder / "report.md"}',
        f'  samples {report["samples"]}, dropped {report["dropped"]}, duplicated '
        f'{report["duplicated"]}, out of order {report["out_of_order"]}',
    ]
    if report.get('stopped'):
        lines.append(
            f'  THE RUN STOPPED after {report["samples"]} of {report["planned_samples"]} '
            f'samples: {report["stopped"]}'
        )
    if 'error' in report:  # too little was recorded to score
        return '\n'.join([*lines, f'  no metrics: {report["error"]}'])
    response = report['response']
    if response.get('kind') is not None:
        lines.append(
            f'  wheelset response at {response["wavelength_m"]:g} m: '
            f'{response["period_ratio"] or response["kind"]}, gain {response["gain"]:.3f}, '
            f'phase {math.degrees(response["phase_rad"]):.1f} deg'
        )
    for method, entry in report['estimators'].items():
        if 'unavailable' in entry:
            lines.append(f'  {method:9s} not available: {entry["unavailable"]}')
            continue
        for channel in ('alignment', 'level'):
            d1 = entry[channel]['bands']['D1']
            if d1['verdict'] == 'no-signal':
                continue
            forcing = entry[channel].get('forcing')
            at_forcing = (
                f', amplitude ratio {forcing["amplitude_ratio"]:.3f} phase '
                f'{math.degrees(forcing["phase_rad"]):.1f} deg at {forcing["wavelength_m"]:g} m'
                if forcing
                else ''
            )
            lines.append(
                f'  {method:9s} {channel:9s} D1: {d1["verdict"]:4s} NRMSE {d1["nrmse"]:.3f}, '
                f'coherence {d1["coherence"]:.3f}{at_forcing}'
            )
        lines.append(f'  {method:9s} gauge     not observable by this method')
    return '\n'.join(lines)


def print_run(folder: Path, report: dict[str, Any], as_json: bool) -> None:
    """What a command that makes a run folder prints: its headline, or with ``--json`` one JSON
    object (the report, with the folder), last line."""
    print(json.dumps({'folder': str(folder), **report}) if as_json else _headline(folder, report))


def _run(scenario_file: Path, offline: bool, output_dir: Path | None, as_json: bool) -> int:
    scenario = load_scenario(scenario_file)
    if offline:
        from vmv.offline import run_offline

        folder, report = run_offline(scenario, output_dir or Path(scenario.comparator.output_dir))
    else:
        from vmv.estimators import streaming_estimator
        from vmv.pipeline import run_dds

        streaming_estimator(scenario)  # what the node would refuse, before any node starts
        folder, report = run_dds(scenario_file, scenario, output_dir)
    print_run(folder, report, as_json)
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    return _run(args.scenario, args.offline, args.output, args.json)


def _cmd_demo(args: argparse.Namespace) -> int:
    return _run(config_dir() / 'demo.yaml', args.offline, args.output, args.json)


def _cmd_replay(args: argparse.Namespace) -> int:
    import tempfile

    from bags import read_run_bag
    from vmv.pipeline import dds_environment, replay_dds, run_nodes

    bag = args.bag
    if not (bag / 'metadata.yaml').is_file():
        raise PipelineError(f'{bag} is not a rosbag2 directory (no metadata.yaml)')
    if not args.estimate:
        parameters = {
            'bag': str(bag.resolve()),
            'rate': repr(args.rate),
            'min_subscribers': str(args.wait_for_subscribers),
            'start_offset_s': repr(args.start_offset),
            'loop': str(args.loop).lower(),
        }
        if args.topics:
            parameters['topics'] = f'[{",".join(args.topics)}]'
        ros_args = ['--ros-args']
        for name, value in parameters.items():
            ros_args += ['-p', f'{name}:={value}']
        run_nodes([('replay', ros_args)], dds_environment(), 1e9, sys.stdout)
        return 0
    recorded = read_run_bag(bag).custom_data.get('vmv/scenario')
    if recorded is None:
        raise PipelineError(f'{bag} holds no vmv scenario; --estimate needs a bag written by vmv')
    with tempfile.TemporaryDirectory() as tmp:
        scenario_file = Path(tmp) / 'scenario.yaml'
        scenario_file.write_text(recorded)
        scenario = load_scenario(scenario_file)
        folder, report = replay_dds(bag, scenario_file, scenario, args.output, rate=args.rate)
    print_run(folder, report, args.json)
    return 0


def add_parsers(commands: 'argparse._SubParsersAction[argparse.ArgumentParser]') -> None:
    """Register ``demo``, ``run`` and ``replay``."""

    def run_options(p: argparse.ArgumentParser) -> None:
        p.add_argument('--offline', action='store_true', help='run in-process without DDS')
        p.add_argument(
            '-o',
            '--output',
            type=Path,
            help='folder for the run folder '
            '(default: comparator.output_dir of the scenario, normally runs/)',
        )
        p.add_argument('--json', action='store_true', help='print the report as one JSON object')

    demo = commands.add_parser('demo', help='run the three nodes on the shipped demo scenario')
    run_options(demo)
    demo.set_defaults(func=_cmd_demo)
    run = commands.add_parser('run', help='run a scenario file (DDS pipeline, or --offline)')
    run.add_argument(
        'scenario', type=case_argument, help='scenario (ROS 2 params) file or shipped case name'
    )
    run_options(run)
    run.set_defaults(func=_cmd_run)
    replay = commands.add_parser(
        'replay', help='republish a recorded bag (with --estimate: re-estimate it into a new run)'
    )
    replay.add_argument('bag', type=Path, help='rosbag2 directory')
    replay.add_argument(
        '--rate', type=float, default=1.0, help='speed-up (0: as fast as possible)'
    )
    replay.add_argument('--topics', nargs='+', help='replay only these topics')
    replay.add_argument(
        '--wait-for-subscribers',
        type=int,
        default=0,
        metavar='N',
        help='wait until each replayed topic has N subscribers (default 0: publish at once)',
    )
    replay.add_argument('--loop', action='store_true', help='play again until interrupted')
    replay.add_argument(
        '--start-offset-s',
        dest='start_offset',
        type=float,
        default=0.0,
        metavar='S',
        help='start S seconds into the bag',
    )
    replay.add_argument(
        '--estimate',
        action='store_true',
        help='run estimator and comparator on '
        'the replayed measurement (recorded estimates are not replayed)',
    )
    replay.add_argument(
        '-o',
        '--output',
        type=Path,
        default=Path('runs/replayed'),
        help='folder for the new run folder (with --estimate)',
    )
    replay.add_argument(
        '--json', action='store_true', help='with --estimate: print the report as one JSON object'
    )
    replay.set_defaults(func=_cmd_replay)
