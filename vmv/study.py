"""Study files: a base scenario and the axes to vary, expanded into one task per offline run.

```yaml
study:
  name: ci_small
  base: ../demo.yaml                 # scenario file, relative to this file
  mode: grid                         # grid: every combination; list: the i-th value of each axis
  overrides: {run.distance_m: 300.0} # applied to every task
  axes:
    run.speed_m_s: [30.0, 60.0]      # an axis named by a scenario key sets that key
    wavelength_m: [5.0, 10.0]        # a named axis (no dot) is only referenced, as $wavelength_m
    kind:                            # a named axis of cases: each value sets several keys
      - {label: centreline, track.alignment_wavelength_m: $wavelength_m}
      - {label: gauge, track.gauge_wavelength_m: $wavelength_m, track.alignment_amplitude_m: 0.0}
```

A case value ``$name`` takes the named axis' value, ``2*$name`` twice it (a gauge variation whose
left rail moves by the amplitude, as in seed 002, has a gauge amplitude of twice that).

Unknown keys and malformed files are refused before anything runs; a point of the grid whose
scenario is non-physical becomes a failed task with the reason. A task's identity is the hash of
its complete parameter set, so a study can be resumed and identical tasks run once.
"""

import hashlib
import itertools
import json
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from vmv.errors import ScenarioError
from vmv.paper_cases import PaperCase, paper_cases
from vmv.scenario import SCHEMA, Scenario, load_scenario, scenario_from_flat

__all__ = ['MapSpec', 'Study', 'Task', 'load_study']

_STUDY_KEYS = {'name', 'base', 'mode', 'overrides', 'axes', 'maps', 'paper'}


@dataclass(frozen=True, slots=True, kw_only=True)
class Task:
    """One offline run of a study: its axis values (for the table) and its full scenario."""

    index: int
    labels: dict[str, Any]
    flat: dict[str, Any]
    invalid: str | None = None  # why the scenario is refused, if it is

    @property
    def key(self) -> str:
        """Hash of the task's complete parameters (its name in the cache)."""
        values = {k: v for k, v in self.flat.items() if k != 'scenario'}
        digest = hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()
        return digest[:16]

    def scenario(self) -> Scenario:
        """The validated scenario of this task."""
        return scenario_from_flat(self.flat)


@dataclass(frozen=True, slots=True, kw_only=True)
class MapSpec:
    """Failure maps: axis columns for x and y, the facets (one map per value), what to colour."""

    x: str
    y: str
    facets: tuple[str, ...] = ()
    channel: str = 'alignment'
    band: str = 'D1'


@dataclass(frozen=True, slots=True, kw_only=True)
class Study:
    """A validated study: its name, the tasks it expands to and how to map the results."""

    name: str
    tasks: tuple[Task, ...]
    maps: MapSpec | None = None
    paper: tuple[PaperCase, ...] = ()


_REFERENCE = re.compile(r'^(?:(?P<factor>[0-9.eE+-]+)\*)?\$(?P<name>\w+)$')


def _resolve(value: Any, named: dict[str, Any], where: str) -> Any:
    """``$axis`` is the axis' value, ``<number>*$axis`` that value scaled."""
    if not isinstance(value, str) or '$' not in value:
        return value
    match = _REFERENCE.match(value)
    if match is None:
        raise ScenarioError(f'{where}: {value!r} is neither $axis nor <number>*$axis')
    name = match['name']
    if name not in named:
        raise ScenarioError(f'{where}: ${name} names no axis; known: {sorted(named)}')
    if match['factor'] is None:
        return named[name]
    try:
        factor = float(match['factor'])
    except ValueError:
        raise ScenarioError(f'{where}: {value!r}: {match["factor"]!r} is not a number') from None
    return factor * named[name]


def _expand(axes: dict[str, list[Any]], mode: str) -> list[dict[str, Any]]:
    names = list(axes)
    combinations: Iterable[tuple[Any, ...]]
    if mode == 'grid':
        combinations = itertools.product(*(axes[n] for n in names))
    else:
        lengths = {len(v) for v in axes.values()}
        if len(lengths) > 1:
            raise ScenarioError(f'mode list needs axes of equal length, got {sorted(lengths)}')
        combinations = zip(*(axes[n] for n in names), strict=True)
    return [dict(zip(names, combination, strict=True)) for combination in combinations]


def load_study(path: Path, overrides: dict[str, Any] | None = None) -> Study:
    """Read a study file and validate every task's scenario.

    ``overrides`` (scenario keys) are applied to every task after the study's own ``overrides``,
    so the same study runs on another base, e.g. ``{'half_car_contact_table': ''}``.
    """
    try:
        document = yaml.safe_load(Path(path).read_text())
    except OSError as error:
        raise ScenarioError(f'cannot read study {path}: {error.strerror}') from error
    except yaml.YAMLError as error:
        raise ScenarioError(f'{path} is not valid YAML: {error}') from error
    if not isinstance(document, dict) or set(document) != {'study'}:
        raise ScenarioError(f'{path}: a study file holds one key, study')
    spec = document['study']
    unknown = set(spec) - _STUDY_KEYS
    if unknown:
        raise ScenarioError(
            f'{path}: unknown study key(s) {sorted(unknown)}; known {sorted(_STUDY_KEYS)}'
        )
    mode = spec.get('mode', 'grid')
    if mode not in ('grid', 'list'):
        raise ScenarioError(f"{path}: mode must be 'grid' or 'list', got {mode!r}")
    axes = spec.get('axes') or {}
    if (
        not isinstance(axes, dict)
        or not axes
        or not all(isinstance(v, list) and v for v in axes.values())
    ):
        raise ScenarioError(f'{path}: axes must map names to non-empty lists')
    base = load_scenario(Path(path).parent / str(spec['base'])).flat() if 'base' in spec else {}
    unknown_overrides = sorted(k for k in overrides or {} if k not in SCHEMA)
    if unknown_overrides:
        raise ScenarioError(f'{path}: --set of unknown scenario key(s) {unknown_overrides}')
    overrides = {**(spec.get('overrides') or {}), **(overrides or {})}
    name = str(spec.get('name', Path(path).stem))
    tasks = []
    for index, point in enumerate(_expand(axes, mode)):
        flat = {**base, **overrides}
        labels: dict[str, Any] = {}
        named = {k: v for k, v in point.items() if '.' not in k and not isinstance(v, dict)}
        for axis, value in point.items():
            if '.' in axis:
                if axis not in SCHEMA:
                    raise ScenarioError(f'{path}: axis {axis} is not a scenario key')
                flat[axis] = labels[axis] = value
            elif isinstance(value, dict):
                labels[axis] = value.get('label', json.dumps(value, sort_keys=True))
                for key, item in value.items():
                    if key != 'label':
                        flat[key] = _resolve(item, named, f'{path}: axis {axis}')
            else:
                labels[axis] = value
        flat['scenario'] = f'{name}-{index:04d}'
        unknown_keys = sorted(k for k in flat if k not in SCHEMA)
        if unknown_keys:
            raise ScenarioError(f'{path}: task {index} sets unknown key(s) {unknown_keys}')
        invalid = None
        try:
            scenario_from_flat(flat)
        except ScenarioError as error:  # a non-physical point of the grid is a failed task
            invalid = str(error)
        tasks.append(Task(index=index, labels=labels, flat=flat, invalid=invalid))
    maps = None
    if 'maps' in spec:
        try:
            options: dict[str, Any] = dict(spec['maps'])
            options['facets'] = tuple(options.get('facets', ()))
            maps = MapSpec(**options)
        except TypeError as error:
            raise ScenarioError(f'{path}: maps: {error}') from error
        for column in (maps.x, maps.y, *maps.facets):
            if column not in axes:
                raise ScenarioError(f'{path}: maps names {column!r}, which is not an axis')
    paper = paper_cases(spec['paper'], axes, str(path)) if 'paper' in spec else ()
    return Study(name=name, tasks=tuple(tasks), maps=maps, paper=paper)
