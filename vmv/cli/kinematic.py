"""`vmv kinematic`: exact kinematic wheelset motion (seed 000), linear and finite-amplitude wavelength.

The scenario's ``kinematic`` section (vmv/kinematic_section.py) holds the case::

    /**:
      ros__parameters:
        scenario: meijaard2016
        kinematic:
          support: tangent            # tangent | roller_rig (then roller_radius_m)
          profiles: toroidal          # toroidal (seed 000 §2.3) | tabulated (wheel/rail files)
          contact_half_distance_m: 0.75
          amplitudes_m: [0.01, 0.1]   # ŷ of the finite-amplitude wavelengths
          ...
"""

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

from sim_core.errors import ContactError, ParameterError
from sim_core.wheelset.kinematic import ToroidalSide, closed_form_linear_wavelength_m
from vmv.errors import ScenarioError
from vmv.scenario import load_scenario
from vmv.shipped import case_argument

__all__ = ['add_parsers']


def _kinematic(args: argparse.Namespace) -> int:
    try:
        case = load_scenario(Path(args.scenario)).kinematic
        if args.amplitudes_m is not None:
            case = dataclasses.replace(case, amplitudes_m=tuple(args.amplitudes_m))
        amplitudes = case.amplitudes_m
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
        'scenario', type=case_argument, help='scenario file (its kinematic section) or case name'
    )
    parser.add_argument(
        '--amplitudes-m', type=float, nargs='+', metavar='A',
        help='lateral amplitudes ŷ [m] (default: kinematic.amplitudes_m of the scenario)',
    )  # fmt: skip
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.set_defaults(func=_kinematic)
