"""`vmv scenario` and `vmv cases`: the scenario format (defaults, keys, a file checked) and the
shipped scenarios, cases and studies."""

import argparse
import json

from vmv.estimators import streaming_estimator
from vmv.scenario import SCHEMA, Scenario, load_scenario, scenario_to_yaml
from vmv.shipped import case_argument, config_dir, shipped_cases

__all__ = ['add_parsers']


def _cmd_scenario(args: argparse.Namespace) -> int:
    if args.keys:
        for spec in SCHEMA.values():
            print(
                f'{spec.name}  ({spec.kind.__name__}, default {spec.default!r})  {spec.description}'
            )
    elif args.check:
        scenario = load_scenario(args.check)
        streaming_estimator(scenario)  # the live estimator refuses what it cannot represent
        if args.json:
            print(json.dumps({'file': str(args.check), 'scenario': scenario.name, 'valid': True}))
        else:
            print(f'{args.check}: valid scenario {scenario.name!r}')
    else:
        print(scenario_to_yaml(Scenario()), end='')
    return 0


def _cmd_cases(args: argparse.Namespace) -> int:
    listed = shipped_cases()
    if args.json:
        print(
            json.dumps(
                [
                    {'name': c.name, 'kind': c.kind, 'summary': c.summary, 'path': str(c.path)}
                    for c in listed
                ]
            )
        )
        return 0
    width = max(len(case.name) for case in listed)
    for case in listed:
        print(f'{case.name:{width}s}  {case.kind:8s}  {case.summary}')
    print(
        f'({len(listed)} files in {config_dir()}; pass a name wherever a case file is asked for)'
    )
    return 0


def add_parsers(commands: 'argparse._SubParsersAction[argparse.ArgumentParser]') -> None:
    """Register ``scenario`` and ``cases``."""
    scenario = commands.add_parser(
        'scenario', help='print the default scenario, its keys, or check a file'
    )
    group = scenario.add_mutually_exclusive_group()
    group.add_argument('--keys', action='store_true', help='list every key with type and default')
    group.add_argument(
        '--check', type=case_argument, metavar='FILE', help='validate a scenario file or case'
    )
    scenario.add_argument('--json', action='store_true', help='with --check: one JSON object')
    scenario.set_defaults(func=_cmd_scenario)
    cases = commands.add_parser(
        'cases', help='list the shipped scenarios, cases and studies (each usable by name)'
    )
    cases.add_argument('--json', action='store_true', help='print the list as one JSON array')
    cases.set_defaults(func=_cmd_cases)
