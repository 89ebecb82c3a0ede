"""The ``vmv`` command line: one module per command (or family of commands) in this package.

Every module registers its subcommands with ``add_parsers(subparsers)``. Every command that
reports takes ``--json`` (one JSON object, the last line printed); bad input ends with one line
``vmv <command>: error: ...`` and exit status 2.
"""

import argparse
import importlib
import sys
from collections.abc import Callable
from typing import Any

from vmv.errors import PipelineError, ScenarioError

__all__ = ['main']

#: The command modules, in the order ``vmv --help`` lists them.
_COMMANDS: tuple[str, ...] = (
    'vmv.cli.run',
    'vmv.cli.scenario',
    'vmv.cli.sweep',
    'vmv.cli.contact',
    'vmv.cli.rim',
    'vmv.cli.bag',
    'vmv.cli.kinematic',
    'vmv.cli.stability',
    'vmv.cli.invert',
    'vmv.cli.analysis',
)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='vmv',
        description='Virtual measurement vehicle: simulate a railway vehicle over a known track, '
        'reconstruct the lateral rail geometry from axle measurements, and measure where the '
        'inversion fails.',
    )
    commands = parser.add_subparsers(
        title='commands', metavar='COMMAND', dest='command', required=True
    )
    for module in _COMMANDS:
        add_parsers: Callable[[Any], None] = importlib.import_module(module).add_parsers
        add_parsers(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``vmv``."""
    args = _parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (ScenarioError, PipelineError, ValueError) as error:
        print(f'vmv {args.command}: error: {error}', file=sys.stderr)  # as argparse's own
        return 2
    except KeyboardInterrupt:
        print(f'vmv {args.command}: interrupted', file=sys.stderr)
        return 130
