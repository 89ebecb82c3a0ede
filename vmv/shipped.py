"""The files shipped with vmv: scenarios, cases, studies and reference data, found by name.

They live in ``share/virtual_measurement_vehicle/`` (``config/``, ``config/cases/``,
``config/studies/``, ``data/``) in a colcon install and after ``pip install .``, and in the
repository's own ``config/`` and ``data/`` in a source checkout. Every command that takes a case
file also takes a shipped case by name: ``vmv stability true_christiansen_60``.
"""

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vmv.errors import ScenarioError

__all__ = [
    'PACKAGE',
    'ShippedCase',
    'case_argument',
    'config_dir',
    'key_value',
    'resolve_case',
    'share_dirs',
    'shipped_cases',
]

PACKAGE = 'virtual_measurement_vehicle'
_FOLDERS = {'config': 'scenario', 'config/cases': 'case', 'config/studies': 'study'}


def share_dirs() -> list[Path]:
    """Folders that may hold the shipped ``config/`` and ``data/``, most specific first.

    The source tree (this module's repository, for a checkout or an editable install), the share
    folder of the install prefix this module sits in (``<prefix>/lib/pythonX.Y/site-packages``,
    as colcon and pip lay it out), then ``sys.prefix``'s.
    """
    here = Path(__file__).resolve()
    candidates = [here.parents[1]]
    if len(here.parents) > 4:
        candidates.append(here.parents[4] / 'share' / PACKAGE)
    candidates.append(Path(sys.prefix) / 'share' / PACKAGE)
    return [c for c in candidates if (c / 'config' / 'demo.yaml').is_file()]


def config_dir() -> Path:
    """The folder of the shipped scenario files (it holds ``demo.yaml``)."""
    found = share_dirs()
    if not found:
        raise ScenarioError(
            f'cannot find the shipped scenarios (config/demo.yaml) next to {Path(__file__).parent} '
            f'or under {Path(sys.prefix) / "share" / PACKAGE}: reinstall vmv'
        )
    return found[0] / 'config'


@dataclass(frozen=True, slots=True, kw_only=True)
class ShippedCase:
    """One shipped file: its name (the file stem), kind, path and the first line of its header."""

    name: str
    kind: str
    path: Path
    summary: str


def _summary(path: Path) -> str:
    """The first sentence of the file's leading comment block."""
    words: list[str] = []
    for line in path.read_text(encoding='utf-8').splitlines():
        if not line.startswith('#'):
            break
        words.append(line.lstrip('#').strip())
    text = ' '.join(w for w in words if w)
    end = text.find('. ')
    return text if end < 0 else text[: end + 1]


def shipped_cases() -> list[ShippedCase]:
    """Every shipped scenario, case and study, by kind then name."""
    root = config_dir().parent
    cases = []
    for folder, kind in _FOLDERS.items():
        for path in sorted((root / folder).glob('*.yaml')):
            cases.append(ShippedCase(name=path.stem, kind=kind, path=path, summary=_summary(path)))
    return cases


def resolve_case(text: str | Path) -> Path:
    """A case file: an existing path as given, else the shipped case of that name.

    Raises
    ------
    ScenarioError
        If ``text`` is neither a file nor the name of a shipped case.
    """
    path = Path(text)
    if path.is_file():
        return path
    name = path.name.removesuffix('.yaml')
    if path.parent == Path('.'):
        for case in shipped_cases():
            if case.name == name:
                return case.path
    raise ScenarioError(
        f'{str(text)!r} is neither a file nor a shipped case (`vmv cases` lists them)'
    )


def case_argument(text: str) -> Path:
    """``argparse`` type for a case argument: a path or a shipped case name."""
    try:
        return resolve_case(text)
    except ScenarioError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def key_value(text: str) -> tuple[str, Any]:
    """argparse type of ``--set KEY=VALUE``: the value typed as a params file types it (empty:
    the empty string)."""
    from vmv.params_yaml import ros_scalar

    key, equals, value = text.partition('=')
    if not equals or not key:
        raise argparse.ArgumentTypeError(f'expected KEY=VALUE, got {text!r}')
    return key, ros_scalar(value) if value else ''
