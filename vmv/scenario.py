"""Scenario files: ROS 2 params files that drive both ``ros2 run`` and ``vmv run``.

A scenario is ``/**: ros__parameters:`` with nested sections (``run``, ``track``, ``vehicle``,
``vertical``, ``sensor``, ``estimator``, ``comparator``, ``pipeline``) plus the run's name under ``scenario``.
Every node declares every key of :data:`SCHEMA` (dotted names such as ``track.wavelength_m``),
so the same file gives all of them one consistent scenario. Unknown keys, wrong types and
non-physical values are rejected here, before anything starts.
"""

import dataclasses
import math
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from inverse import EstimatorParams
from sim_core import (
    AxleSensor,
    LinearWheelset,
    RunParams,
    RunRecord,
    SinusoidalTrack,
    VerticalWheelset,
)
from sim_core.full_car import FullCarParams
from sim_core.half_car import HalfCarParams
from sim_core.track.random_track import RandomTrack
from sim_core.track.sinusoidal import TrackModel
from sim_core.vehicles import VehicleModel, run_chunks, vehicle_kind, vehicle_names
from vmv.errors import ScenarioError
from vmv.estimators import estimator_names, streaming_names
from vmv.kinematic_section import KinematicSection
from vmv.params_yaml import load_params_yaml, ros_scalar
from vmv.scenario_keys import DESCRIPTIONS

__all__ = [
    'SCHEMA',
    'ComparatorParams',
    'ParameterSpec',
    'PipelineParams',
    'Scenario',
    'load_scenario',
    'parse_scenario',
    'scenario_from_flat',
    'scenario_to_yaml',
]

_TRACK_MODELS = ('sinusoidal', 'random')
_NAME = re.compile(r'^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$')
#: Parameters every rclpy node has; a params file may set them.
_ROS_BUILTINS = {'use_sim_time'}
_NODE_SECTIONS = {
    '/**',
    'simulator',
    'estimator',
    'comparator',
    '/simulator',
    '/estimator',
    '/comparator',
}


@dataclass(frozen=True, slots=True, kw_only=True)
class EstimatorSection:
    """Which estimator the estimator node runs and its band limit."""

    method: str = 'kinematic'
    pass_wavelength_m: float = 3.0
    stop_wavelength_m: float = 2.0
    kalman_lag_m: float = 10.0
    unscented_lag_m: float = 20.0
    estimate_conicity: bool = False
    model_stiffness_error: float = 0.0
    model_friction_error: float = 0.0
    model_mass_error: float = 0.0
    model_contact_table: str = ''

    def __post_init__(self) -> None:
        for name in ('model_stiffness_error', 'model_friction_error', 'model_mass_error'):
            value = getattr(self, name)
            if not (math.isfinite(value) and -0.9 <= value <= 10.0):
                raise ScenarioError(f'{name} must be in [-0.9, 10] (a fraction), got {value!r}')
        streaming = streaming_names()
        if self.method not in streaming:
            offline = ', '.join(m for m in estimator_names() if m not in streaming)
            raise ScenarioError(
                f'method must be one of {list(streaming)}, got {self.method!r} (every report '
                f'also scores {offline} offline)'
            )
        if not (math.isfinite(self.kalman_lag_m) and 0.0 <= self.kalman_lag_m <= 200.0):
            raise ScenarioError(f'kalman_lag_m must be in [0, 200] m, got {self.kalman_lag_m!r}')
        if not (math.isfinite(self.unscented_lag_m) and 0.0 <= self.unscented_lag_m <= 200.0):
            raise ScenarioError(
                f'unscented_lag_m must be in [0, 200] m, got {self.unscented_lag_m!r}'
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class StabilitySection:
    """`vmv stability`: the eigenvalue scan for the Hopf point and the ramp down the hunting
    branch for the fold (sim_core/stability.py)."""

    scan_first_m_s: float = 10.0
    scan_last_m_s: float = 250.0
    scan_count: int = 25
    ramp_m_s2: float = -0.5

    def __post_init__(self) -> None:
        if not (math.isfinite(self.scan_first_m_s) and self.scan_first_m_s > 0):
            raise ScenarioError(f'scan_first_m_s must be > 0, got {self.scan_first_m_s!r}')
        if not (math.isfinite(self.scan_last_m_s) and self.scan_last_m_s > self.scan_first_m_s):
            raise ScenarioError(
                f'scan_last_m_s must be > scan_first_m_s {self.scan_first_m_s!r}, got '
                f'{self.scan_last_m_s!r}'
            )
        if self.scan_count < 2:
            raise ScenarioError(f'scan_count must be >= 2, got {self.scan_count!r}')
        if not (math.isfinite(self.ramp_m_s2) and self.ramp_m_s2 < 0):
            raise ScenarioError(
                f'ramp_m_s2 must be < 0 (a ramp down the branch), got {self.ramp_m_s2!r}'
            )


#: The vertical wheelset's own defaults (one definition, sim_core/vertical_wheelset.py).
_VERTICAL_DEFAULTS: dict[str, float] = {
    f.name: f.default for f in dataclasses.fields(VerticalWheelset) if isinstance(f.default, float)
}


@dataclass(frozen=True, slots=True, kw_only=True)
class VerticalSection:
    """Vertical suspension and contact of the wheelset (defaults: :class:`VerticalWheelset`'s);
    its mass and wheel load are in ``vehicle``."""

    primary_stiffness_n_per_m: float = _VERTICAL_DEFAULTS['primary_stiffness_n_per_m']
    primary_damping_n_s_per_m: float = _VERTICAL_DEFAULTS['primary_damping_n_s_per_m']
    static_penetration_m: float = _VERTICAL_DEFAULTS['static_penetration_m']


@dataclass(frozen=True, slots=True, kw_only=True)
class ComparatorParams:
    """Where the comparator writes the run folder, how long it waits, what it evaluates.

    The metrics, verdicts and the response classification use the record from the end of the
    track's run-in or of ``transient_s`` of simulated time, whichever is later (seed 002 lets
    100 s of transient pass at 60 m/s before it looks at the motion).
    """

    output_dir: str = 'runs'
    idle_timeout_s: float = 10.0
    transient_s: float = 0.0
    section_m: float = 10000.0

    def __post_init__(self) -> None:
        if not self.output_dir:
            raise ScenarioError('comparator.output_dir must not be empty')
        if not (math.isfinite(self.idle_timeout_s) and self.idle_timeout_s > 0):
            raise ScenarioError(
                f'comparator.idle_timeout_s must be > 0, got {self.idle_timeout_s!r}'
            )
        if not (math.isfinite(self.transient_s) and self.transient_s >= 0):
            raise ScenarioError(f'comparator.transient_s must be >= 0, got {self.transient_s!r}')
        if not (math.isfinite(self.section_m) and self.section_m >= 500.0):
            raise ScenarioError(f'comparator.section_m must be >= 500 m, got {self.section_m!r}')


@dataclass(frozen=True, slots=True, kw_only=True)
class PipelineParams:
    """Pacing of the DDS pipeline."""

    real_time_factor: float = 2.0
    subscriber_timeout_s: float = 30.0
    min_subscribers: int = 1
    estimators: int = 1

    def __post_init__(self) -> None:
        if not (math.isfinite(self.real_time_factor) and self.real_time_factor >= 0):
            raise ScenarioError(
                'pipeline.real_time_factor must be >= 0 (0: as fast as possible), got '
                f'{self.real_time_factor!r}'
            )
        if not (math.isfinite(self.subscriber_timeout_s) and self.subscriber_timeout_s > 0):
            raise ScenarioError(
                f'pipeline.subscriber_timeout_s must be > 0, got {self.subscriber_timeout_s!r}'
            )
        if self.min_subscribers < 0 or self.estimators < 0:
            raise ScenarioError(
                'pipeline.min_subscribers and pipeline.estimators must be >= 0, got '
                f'{self.min_subscribers!r} and {self.estimators!r}'
            )


_SECTIONS: dict[str, type] = {
    'run': RunParams,
    'track': SinusoidalTrack,
    'random_track': RandomTrack,
    'half_car': HalfCarParams,
    'full_car': FullCarParams,
    'vehicle': LinearWheelset,
    'vertical': VerticalSection,
    'sensor': AxleSensor,
    'estimator': EstimatorSection,
    'comparator': ComparatorParams,
    'pipeline': PipelineParams,
    'stability': StabilitySection,
    'kinematic': KinematicSection,
}

#: Ranges declared to ROS for numeric parameters (inclusive; the parameter objects check the
#: physics, e.g. strictly positive, on top of these).
_RANGES: dict[str, tuple[float, float]] = {
    'run.speed_m_s': (0.0, 200.0),
    'run.distance_m': (0.0, 1e7),
    'run.spacing_m': (0.0, 1.0),
    'run.flange_clearance_m': (0.0, 0.05),
    'run.initial_lateral_m': (-0.05, 0.05),
    'track.alignment_wavelength_m': (0.0, 1e4),
    'track.alignment_amplitude_m': (0.0, 0.05),
    'track.gauge_wavelength_m': (0.0, 1e4),
    'track.gauge_amplitude_m': (0.0, 0.05),
    'track.level_wavelength_m': (0.0, 1e4),
    'track.level_amplitude_m': (0.0, 0.05),
    'track.run_in_m': (0.0, 1e4),
    'vehicle.mass_kg': (0.0, 1e5),
    'vehicle.yaw_inertia_kg_m2': (0.0, 1e6),
    'vehicle.contact_semi_distance_m': (0.0, 2.0),
    'vehicle.rolling_radius_m': (0.0, 2.0),
    'vehicle.conicity': (0.0, 1.0),
    'vehicle.friction_coefficient': (0.0, 2.0),
    'pipeline.real_time_factor': (0.0, 1000.0),
    'pipeline.subscriber_timeout_s': (0.0, 3600.0),
    'pipeline.min_subscribers': (0, 100),
    'pipeline.estimators': (0, 100),
    'comparator.idle_timeout_s': (0.0, 3600.0),
    'estimator.model_stiffness_error': (-0.9, 10.0),
    'estimator.model_friction_error': (-0.9, 10.0),
    'estimator.model_mass_error': (-0.9, 10.0),
    'comparator.transient_s': (0.0, 1e5),
    'comparator.section_m': (500.0, 1e7),
}


@dataclass(frozen=True, slots=True)
class ParameterSpec:
    """One scenario parameter: dotted name, Python type, default, description, declared range."""

    name: str
    kind: type
    default: Any
    description: str
    range: tuple[float, float] | None = None


def _schema() -> dict[str, ParameterSpec]:
    specs = {
        'scenario': ParameterSpec('scenario', str, 'demo', DESCRIPTIONS['scenario']),
        'track_model': ParameterSpec(
            'track_model', str, 'sinusoidal', DESCRIPTIONS['track_model']
        ),
        'vehicle_model': ParameterSpec(
            'vehicle_model',
            str,
            'linear_wheelset',
            ' | '.join(f'{n} ({vehicle_kind(n).description})' for n in vehicle_names()),
        ),
        'half_car_contact_table': ParameterSpec(
            'half_car_contact_table', str, '', DESCRIPTIONS['half_car_contact_table']
        ),
    }
    for section, cls in _SECTIONS.items():
        for f in dataclasses.fields(cls):
            if not f.init or f.default is None:  # optional values stay at their default
                continue
            name = f'{section}.{f.name}'
            if name not in DESCRIPTIONS:
                raise KeyError(f'scenario key {name} has no description in vmv/scenario_keys.py')
            default = f.default
            specs[name] = ParameterSpec(
                name, type(default), default, DESCRIPTIONS[name], _RANGES.get(name)
            )
    return specs


#: Every scenario parameter by dotted name.
SCHEMA: dict[str, ParameterSpec] = _schema()


@dataclass(frozen=True, slots=True, kw_only=True)
class Scenario:
    """A validated scenario: the parameter objects of every part of the pipeline."""

    name: str = 'demo'
    track_model: str = 'sinusoidal'
    vehicle_model: str = 'linear_wheelset'
    half_car_contact_table: str = ''
    run: RunParams = field(default_factory=RunParams)
    track: SinusoidalTrack = field(default_factory=SinusoidalTrack)
    random_track: RandomTrack = field(default_factory=RandomTrack)
    half_car: HalfCarParams = field(default_factory=HalfCarParams)
    full_car: FullCarParams = field(default_factory=FullCarParams)
    vehicle: LinearWheelset = field(default_factory=LinearWheelset)
    vertical: VerticalSection = field(default_factory=VerticalSection)
    sensor: AxleSensor = field(default_factory=AxleSensor)
    estimator: EstimatorSection = field(default_factory=EstimatorSection)
    comparator: ComparatorParams = field(default_factory=ComparatorParams)
    pipeline: PipelineParams = field(default_factory=PipelineParams)
    stability: StabilitySection = field(default_factory=StabilitySection)
    kinematic: KinematicSection = field(default_factory=KinematicSection)

    def __post_init__(self) -> None:
        if not _NAME.match(self.name):
            raise ScenarioError(
                'scenario must be a folder name of letters, digits, _ . - (at most 64), got '
                f'{self.name!r}'
            )
        if self.track_model not in _TRACK_MODELS:
            raise ScenarioError(
                f'track_model must be one of {list(_TRACK_MODELS)}, got {self.track_model!r}'
            )
        self.estimator_params()  # validates the estimator against the vehicle and grid
        self.vertical_wheelset()
        try:
            vehicle_kind(self.vehicle_model).check(self)
        except ValueError as error:
            raise ScenarioError(str(error)) from error

    def vertical_wheelset(self) -> VerticalWheelset:
        """The vertical model: the ``vertical`` section with the vehicle's mass and wheel load."""
        return VerticalWheelset(
            mass_kg=self.vehicle.mass_kg,
            wheel_load_n=self.vehicle.wheel_load_n,
            primary_stiffness_n_per_m=self.vertical.primary_stiffness_n_per_m,
            primary_damping_n_s_per_m=self.vertical.primary_damping_n_s_per_m,
            static_penetration_m=self.vertical.static_penetration_m,
        )

    def build_vehicle(self) -> VehicleModel:
        """The vehicle ``vehicle_model`` names, built from its sections (sim_core/vehicles)."""
        return vehicle_kind(self.vehicle_model).build(self)

    def simulate(self) -> RunRecord:
        """Run the vehicle over the track (the one core call of the simulator)."""
        return self.build_vehicle().simulate(self.run, self.track_input(), self.sensor)

    def simulate_chunks(self, chunk_samples: int) -> tuple[int, str, Iterator[RunRecord]]:
        """The run's samples, why it stopped early ('' if it did not) and its record in
        consecutive chunks of ``chunk_samples`` samples, the same numbers as :meth:`simulate`
        (:func:`sim_core.vehicles.run_chunks`: a vehicle that simulates chunk by chunk, as the
        linear wheelset, in the memory of one chunk; the others as a whole, handed out in chunks)."""
        return run_chunks(
            self.build_vehicle(), self.run, self.track_input(), self.sensor, chunk_samples
        )

    def track_input(self) -> TrackModel:
        """The track the vehicle runs over (``track_model`` selects the section)."""
        return self.random_track if self.track_model == 'random' else self.track

    def estimator_params(self, method: str = 'kinematic') -> EstimatorParams:
        """Kinematic-family estimator (raw or kinematic) with the vehicle model and spacing."""
        return EstimatorParams(
            method=method,
            spacing_m=self.run.speed_m_s * self.run.period_ns * 1e-9,
            contact_semi_distance_m=self.vehicle.contact_semi_distance_m,
            rolling_radius_m=self.vehicle.rolling_radius_m,
            conicity=self.vehicle.conicity,
            pass_wavelength_m=self.estimator.pass_wavelength_m,
            stop_wavelength_m=self.estimator.stop_wavelength_m,
        )

    def flat(self) -> dict[str, Any]:
        """Every parameter by dotted name (the inverse of :func:`scenario_from_flat`)."""
        values: dict[str, Any] = {
            'scenario': self.name,
            'track_model': self.track_model,
            'vehicle_model': self.vehicle_model,
            'half_car_contact_table': self.half_car_contact_table,
        }
        for section in _SECTIONS:
            obj = getattr(self, section)
            for f in dataclasses.fields(obj):
                if not f.init or f.default is None:  # as in SCHEMA
                    continue
                values[f'{section}.{f.name}'] = getattr(obj, f.name)
        return values


def _coerce(spec: ParameterSpec, value: Any) -> Any:
    if spec.kind is tuple:  # a list of doubles (a ROS double array)
        if not isinstance(value, (list, tuple)) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
        ):
            raise ScenarioError(f'{spec.name} must be a list of numbers, got {value!r}')
        return tuple(_coerce(ParameterSpec(spec.name, float, 0.0, ''), v) for v in value)
    if spec.kind is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if type(value) is not spec.kind:
        raise ScenarioError(
            f'{spec.name} must be of type {spec.kind.__name__}, got {value!r} '
            f'({type(value).__name__})'
        )
    if isinstance(value, float) and not math.isfinite(value):  # ROS reads .inf, nan as doubles
        raise ScenarioError(f'{spec.name} must be finite, got {value!r}')
    return value


def _check_range(spec: ParameterSpec, value: Any) -> None:
    """The range declared to ROS: a node refuses a value outside it with this message."""
    if spec.range is not None and not spec.range[0] <= value <= spec.range[1]:
        raise ScenarioError(
            f'{spec.name} must be in [{spec.range[0]:g}, {spec.range[1]:g}], got {value!r}'
        )


def scenario_from_flat(values: dict[str, Any]) -> Scenario:
    """Validated scenario from dotted parameter names; missing keys take their defaults."""
    unknown = sorted(set(values) - set(SCHEMA) - _ROS_BUILTINS)
    if unknown:
        raise ScenarioError(
            f'unknown scenario key(s) {", ".join(unknown)}; known keys are listed by '
            '`vmv scenario --keys`'
        )
    merged = {name: spec.default for name, spec in SCHEMA.items()}
    merged.update({k: _coerce(SCHEMA[k], v) for k, v in values.items() if k in SCHEMA})
    sections: dict[str, Any] = {}
    for section, cls in _SECTIONS.items():
        prefix = f'{section}.'
        kwargs = {k[len(prefix) :]: v for k, v in merged.items() if k.startswith(prefix)}
        try:
            sections[section] = cls(**kwargs)
        except ValueError as error:
            raise ScenarioError(f'{section}.{error}') from error
    for name, value in merged.items():  # after the physics checks, whose messages say more
        _check_range(SCHEMA[name], value)
    try:
        return Scenario(
            name=merged['scenario'],
            track_model=merged['track_model'],
            vehicle_model=merged['vehicle_model'],
            half_car_contact_table=merged['half_car_contact_table'],
            **sections,
        )
    except ScenarioError:
        raise
    except ValueError as error:
        raise ScenarioError(f'estimator: {error}') from error


def _flatten(tree: dict[str, Any], prefix: str = '') -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            flat.update(_flatten(value, f'{name}.'))
        else:
            flat[name] = value
    return flat


def load_scenario(path: Path) -> Scenario:
    """Read and validate a scenario (ROS 2 params) file; node sections are merged over ``/**``.

    A relative ``half_car_contact_table`` or ``estimator.model_contact_table`` is relative to the
    scenario file.
    """
    try:
        text = Path(path).read_text()
    except OSError as error:
        raise ScenarioError(f'cannot read scenario {path}: {error.strerror}') from error
    return parse_scenario(text, str(path), base_dir=Path(path).parent, name=Path(path).stem)


#: Keys naming a file, relative to the scenario file when they are relative.
_FILE_KEYS = ('half_car_contact_table', 'estimator.model_contact_table')


def _yaml_problem(error: yaml.YAMLError) -> str:
    """One line: what the YAML parser found, and where."""
    problem = getattr(error, 'problem', None) or str(error).splitlines()[0]
    mark = getattr(error, 'problem_mark', None)
    where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark is not None else ''
    return ' '.join(f'{problem}{where}'.split())


def parse_scenario(
    text: str, path: str = '<scenario>', base_dir: Path | None = None, name: str | None = None
) -> Scenario:
    """Validate scenario text (as a file or a bag's ``vmv/scenario`` custom data holds it);
    relative file keys are relative to ``base_dir`` (the working folder if None). Text without a
    ``scenario`` key is named ``name`` (a file's stem), or refused if there is none: a run folder
    is never silently named ``demo``."""
    try:
        document = load_params_yaml(text)  # scalars typed as ROS's own parser types them
    except yaml.YAMLError as error:
        raise ScenarioError(f'{path} is not valid YAML: {_yaml_problem(error)}') from error
    if not isinstance(document, dict):
        raise ScenarioError(f'{path}: expected a ROS 2 params file (/**: ros__parameters: ...)')
    values: dict[str, Any] = {}
    for section in sorted(document, key=lambda s: s != '/**'):
        body = document[section]
        if section not in _NODE_SECTIONS:
            raise ScenarioError(
                f'{path}: unknown top-level key {section!r}; expected one of '
                f'{sorted(_NODE_SECTIONS)}'
            )
        if not isinstance(body, dict) or set(body) != {'ros__parameters'}:
            raise ScenarioError(f'{path}: {section!r} must hold exactly one key, ros__parameters')
        parameters = body['ros__parameters']
        if not isinstance(parameters, dict):
            raise ScenarioError(f'{path}: {section}.ros__parameters must be a mapping')
        values.update(_flatten(parameters))
    if 'scenario' not in values:
        if name is None:
            raise ScenarioError(f'{path}: no scenario key (the name of the run and its folder)')
        values['scenario'] = name
    for key in _FILE_KEYS:
        file = values.get(key)
        if (
            base_dir is not None
            and isinstance(file, str)
            and file
            and not Path(file).is_absolute()
        ):
            values[key] = str((base_dir / file).resolve())
    try:
        return scenario_from_flat(values)
    except ScenarioError as error:
        raise ScenarioError(f'{path}: {error}') from error


def scenario_to_yaml(scenario: Scenario) -> str:
    """The scenario as a complete params file (every key, so a run can be repeated exactly)."""
    tree: dict[str, Any] = {}
    for name, value in scenario.flat().items():
        *parents, leaf = name.split('.')
        node = tree
        for parent in parents:
            node = node.setdefault(parent, {})
        node[leaf] = list(value) if isinstance(value, tuple) else value
    return yaml.dump({'/**': {'ros__parameters': tree}}, Dumper=_ParamsDumper, sort_keys=False)


class _ParamsDumper(yaml.SafeDumper):
    """Quotes every string ROS's parser would read as another type (``60e1`` is a double to it,
    a string to YAML), so a written scenario reads back as it was."""


def _represent_str(dumper: yaml.SafeDumper, value: str) -> yaml.ScalarNode:
    if ros_scalar(value) != value:
        return dumper.represent_scalar('tag:yaml.org,2002:str', value, style="'")
    return dumper.represent_str(value)


_ParamsDumper.add_representer(str, _represent_str)
