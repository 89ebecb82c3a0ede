"""`vmv kinematic`: exact kinematic wheelset motion (seed 000), linear and finite-amplitude wavelength.

The scenario is a ROS 2 params file whose ``/**: ros__parameters: kinematic:`` section holds the
case (other sections are left to their own loaders)::

    /**:
      ros__parameters:
        kinematic:
          support: tangent            # tangent | roller_rig (then roller_radius_m)
          profiles: toroidal          # toroidal (seed 000 §2.3) | tabulated (wheel/rail files)
          contact_half_distance_m: 0.75
          ...
"""

import argparse
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from sim_core.contact_geometry import TrackDimensions, WheelsetDimensions
from sim_core.errors import ContactError, ParameterError, ProfileError
from sim_core.kinematic_wheelset import (
    KinematicWheelset,
    ProfileSide,
    SideGeometry,
    ToroidalSide,
    closed_form_linear_wavelength_m,
)
from sim_core.profiles import load_profile
from vmv.errors import ScenarioError
from vmv.params_yaml import load_params_yaml
from vmv.shipped import case_argument

__all__ = ['KinematicCase', 'add_parsers', 'load_kinematic_case']

_SECTION = 'kinematic'


@dataclass(frozen=True, slots=True, kw_only=True)
class KinematicCase:
    """The ``kinematic`` section of a scenario: support, profiles and default amplitudes."""

    support: str = 'tangent'
    roller_radius_m: float = 1.0
    profiles: str = 'toroidal'
    contact_half_distance_m: float = 0.75
    rolling_radius_m: float = 0.45
    cone_angle_rad: float = math.radians(5.0)
    wheel_profile_radius_m: float = 0.7
    rail_profile_radius_m: float = 0.3
    wheel: str = 's1002'
    rail: str = '60e1'
    rail_cant_rad: float = math.atan(1.0 / 40.0)
    gauge_m: float = 1.435
    flange_back_distance_m: float = 1.360
    nominal_radius_m: float = 0.46
    amplitudes_m: tuple[float, ...] = (0.02, 0.04, 0.06, 0.08, 0.1)

    def __post_init__(self) -> None:
        if self.support not in ('tangent', 'roller_rig'):
            raise ScenarioError(
                f"kinematic.support must be 'tangent' or 'roller_rig', got {self.support!r}"
            )
        if self.profiles not in ('toroidal', 'tabulated'):
            raise ScenarioError(
                f"kinematic.profiles must be 'toroidal' or 'tabulated', got {self.profiles!r}"
            )
        if not (math.isfinite(self.roller_radius_m) and self.roller_radius_m > 0.0):
            raise ScenarioError(
                f'kinematic.roller_radius_m must be > 0, got {self.roller_radius_m!r}'
            )
        for amplitude in self.amplitudes_m:
            if not (math.isfinite(amplitude) and amplitude > 0.0):
                raise ScenarioError(
                    f'kinematic.amplitudes_m must be finite and > 0, got {amplitude!r}'
                )

    def wheelset(self) -> KinematicWheelset:
        """The :class:`KinematicWheelset` of this case (ScenarioError naming the bad key)."""
        try:
            side: SideGeometry
            if self.profiles == 'toroidal':
                side = ToroidalSide(
                    contact_half_distance_m=self.contact_half_distance_m,
                    rolling_radius_m=self.rolling_radius_m,
                    cone_angle_rad=self.cone_angle_rad,
                    wheel_profile_radius_m=self.wheel_profile_radius_m,
                    rail_profile_radius_m=self.rail_profile_radius_m,
                )
            else:
                side = ProfileSide.from_profiles(
                    load_profile(self.wheel, kind='wheel'),
                    load_profile(self.rail, kind='rail', cant_rad=self.rail_cant_rad),
                    track=TrackDimensions(gauge_m=self.gauge_m),
                    wheelset=WheelsetDimensions(
                        flange_back_distance_m=self.flange_back_distance_m,
                        nominal_radius_m=self.nominal_radius_m,
                    ),
                )
            radius = self.roller_radius_m if self.support == 'roller_rig' else math.inf
            return KinematicWheelset(left=side, roller_radius_m=radius)
        except (ParameterError, ProfileError, ContactError) as error:
            raise ScenarioError(f'kinematic: {error}') from error


_FIELDS = {name: type(getattr(KinematicCase(), name)) for name in KinematicCase.__slots__}


def _value(key: str, value: Any, kind: type) -> Any:
    """``value`` checked against the type of the field ``key`` (ints count as floats)."""
    if kind is tuple:
        if not isinstance(value, list) or not value:
            raise ScenarioError(
                f'kinematic.{key} must be a non-empty list of numbers, got {value!r}'
            )
        return tuple(_value(key, item, float) for item in value)
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if not isinstance(value, kind) or isinstance(value, bool):
        raise ScenarioError(f'kinematic.{key} must be a {kind.__name__}, got {value!r}')
    return value


def load_kinematic_case(path: Path) -> KinematicCase:
    """Read and validate the ``kinematic`` section of the ROS 2 params file ``path``."""
    try:
        document = load_params_yaml(path.read_text(encoding='utf-8'))
    except (OSError, yaml.YAMLError) as error:
        raise ScenarioError(f'cannot read scenario {path}: {error}') from error
    try:
        section = document['/**']['ros__parameters'][_SECTION]
    except (KeyError, TypeError) as error:
        raise ScenarioError(
            f"{path}: no '/**: ros__parameters: {_SECTION}:' section (the kinematic case)"
        ) from error
    if not isinstance(section, dict):
        raise ScenarioError(f'{path}: kinematic must be a mapping of keys, got {section!r}')
    values = {}
    for key, value in section.items():
        if key not in _FIELDS:
            raise ScenarioError(
                f'{path}: unknown key kinematic.{key} (known: {", ".join(sorted(_FIELDS))})'
            )
        values[key] = _value(key, value, _FIELDS[key])
    return KinematicCase(**values)


def _kinematic(args: argparse.Namespace) -> int:
    try:
        case = load_kinematic_case(args.scenario)
        amplitudes = case.amplitudes_m if args.amplitudes_m is None else tuple(args.amplitudes_m)
        case = KinematicCase(
            **{**{k: getattr(case, k) for k in _FIELDS}, 'amplitudes_m': amplitudes}
        )
        wheelset = case.wheelset()
        linear = wheelset.linear_wavelength_m()
        # spline profiles are accurate to ~1e-8: a tighter integration only costs time
        rtol = 1e-11 if case.profiles == 'toroidal' else 1e-8
        wavelength = wheelset.wavelength_m(np.asarray(amplitudes, dtype=np.float64), rtol=rtol)
    except (ScenarioError, ContactError, ParameterError) as error:
        print(f'vmv kinematic: error: {error}', file=sys.stderr)
        return 2
    b, r0 = wheelset.left.contact_half_distance_m, wheelset.left.rolling_radius_m
    side = wheelset.left
    closed = (
        closed_form_linear_wavelength_m(side, roller_radius_m=wheelset.roller_radius_m)
        if isinstance(side, ToroidalSide)
        else None
    )
    result = {
        'linear_wavelength_m': linear,
        'equivalent_conicity': (2.0 * math.pi / linear) ** 2 * b * r0,
        'amplitude_m': list(amplitudes),
        'wavelength_m': wavelength.tolist(),
        'relative_change': (wavelength / linear - 1.0).tolist(),
        # seed 000 Eq. (22)/(23), for comparison (toroidal profiles only)
        'closed_form_linear_wavelength_m': closed,
    }
    if args.json:
        print(json.dumps(result))
        return 0
    print(f'linear wavelength {linear:.9f} m (γeq = {result["equivalent_conicity"]:.6f})')
    print('# amplitude [m]   wavelength [m]   change [%]')
    for amplitude, value in zip(amplitudes, wavelength, strict=True):
        print(f'  {amplitude:13.4f}   {value:14.6f}   {100.0 * (value / linear - 1.0):9.3f}')
    return 0


def add_parsers(subparsers: 'argparse._SubParsersAction[argparse.ArgumentParser]') -> None:
    """Register ``vmv kinematic`` on the ``vmv`` subcommand parser."""
    parser = subparsers.add_parser(
        'kinematic',
        help='exact kinematic wheelset motion (seed 000): wavelength, linear and vs amplitude',
    )
    parser.add_argument(
        'scenario', type=case_argument, help='params file with a kinematic: section, or case name'
    )
    parser.add_argument(
        '--amplitudes-m', type=float, nargs='+', metavar='A',
        help='lateral amplitudes ŷ [m] (default: kinematic.amplitudes_m of the scenario)',
    )  # fmt: skip
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.set_defaults(func=_kinematic)
