"""Fold-speed sensitivity: linear and nonlinear critical speeds of the half car and the full car
against the parameters seed 002 does not publish, and against the contact table.

Each row changes one thing from the vehicle's defaults (:class:`~sim_core.half_car.HalfCarParams`:
the seed-002 half car, G = 8.1e10 Pa; :class:`~sim_core.full_car.FullCarParams`: DYTSI's full
car, G = 1.44e11 Pa) on DTU's RSGEO 1:40 table: the friction coefficient, the secondary yaw
stiffness and damping, the car-body mass and roll inertia, the wheelset mass, the shear modulus
(textbook against DYTSI's), the creep law (Polach: the half car only, the compiled full car has
Shen–Hedrick–Elkins only) and the contact (S1002 on 60E1 at 1:40 from the project's profiles).
A third column is the half car that corresponds to the full car
(:attr:`~sim_core.full_car.FullCarParams.half_car_params`: same bogie, half the car body, DYTSI's
G), which isolates what the second bogie and the car's yaw and pitch add. Critical speeds from
:func:`sim_core.stability.analyse_stability` (eigenvalue scan, then the ramp-down and the
constant-speed holds of the fold). A markdown table goes to stdout; with --json the last line is
one JSON object.
"""

import argparse
import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from sim_core.contact.geometry import build_contact_geometry
from sim_core.contact.profiles import rail_60e1, wheel_s1002
from sim_core.contact.table import load_rsgeo_table
from sim_core.full_car import FullCarModel, FullCarParams
from sim_core.half_car import (
    HalfCarContact,
    HalfCarModel,
    HalfCarParams,
    contact_from_geometry,
    contact_from_rsgeo,
)
from sim_core.stability import analyse_stability

_TABLE = Path(__file__).resolve().parents[1] / 'data' / 'dtu-rsgeo' / 'RSGEO_1o40.dat'
_TEXTBOOK_G = 8.1e10
_DYTSI_G = FullCarParams().shear_modulus_pa

#: (row name, field, factor or value, is a factor)
_ROWS: list[tuple[str, str | None, Any, bool]] = [
    ('defaults', None, None, True),
    ('friction coefficient 0.10', 'friction_coefficient', 0.10, False),
    ('friction coefficient 0.20', 'friction_coefficient', 0.20, False),
    ('secondary yaw stiffness x0.5', 'secondary_longitudinal_stiffness_n_per_m', 0.5, True),
    ('secondary yaw stiffness x2', 'secondary_longitudinal_stiffness_n_per_m', 2.0, True),
    ('secondary yaw damping x0.5', 'secondary_yaw_damping_n_s_per_m', 0.5, True),
    ('secondary yaw damping x2', 'secondary_yaw_damping_n_s_per_m', 2.0, True),
    ('car-body mass x0.8', 'car_mass_kg', 0.8, True),
    ('car-body mass x1.2', 'car_mass_kg', 1.2, True),
    ('car-body roll inertia x0.5', 'car_roll_inertia_kg_m2', 0.5, True),
    ('car-body roll inertia x2', 'car_roll_inertia_kg_m2', 2.0, True),
    ('wheelset mass x0.8', 'wheelset_mass_kg', 0.8, True),
    ('wheelset mass x1.2', 'wheelset_mass_kg', 1.2, True),
    ('shear modulus 8.1e10 (textbook)', 'shear_modulus_pa', _TEXTBOOK_G, False),
    ('shear modulus 1.44e11 (DYTSI)', 'shear_modulus_pa', _DYTSI_G, False),
    ('creep law Polach', 'creep_law', 'polach', False),
    ('contact S1002 / 60E1 1:40', 'contact', 's1002_60e1', False),
]


def _vehicles() -> dict[str, Any]:
    return {
        'half car (seed-002 defaults)': HalfCarParams(),
        'half car of the full car': FullCarParams().half_car_params,
        'full car (DYTSI)': FullCarParams(),
    }


def _critical(params: Any, contact: HalfCarContact) -> tuple[float, float]:
    model: HalfCarModel | FullCarModel
    if isinstance(params, FullCarParams):
        model = FullCarModel.build(params, contact)
    else:
        model = HalfCarModel.build(params, contact)
    result = analyse_stability(model, speeds_m_s=np.linspace(20.0, 240.0, 23))
    v_lin, v_nl = result.linear_critical_speed_m_s, result.nonlinear_critical_speed_m_s
    return (math.nan if v_lin is None else v_lin), (math.nan if v_nl is None else v_nl)


def main(argv: list[str] | None = None) -> int:
    """Compute the table; see the module docstring."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--table', type=Path, default=_TABLE, help='DTU RSGEO contact table')
    parser.add_argument('--row', action='append', help='only the rows of these names')
    parser.add_argument('--json', action='store_true')
    args = parser.parse_args(argv)
    rsgeo = contact_from_rsgeo(load_rsgeo_table(args.table))
    geometry = build_contact_geometry(wheel_s1002(), rail_60e1())
    vehicles = _vehicles()
    table: dict[str, dict[str, tuple[float, float] | None]] = {}
    print('| change | ' + ' | '.join(f'{name}: v_L / v_N [m/s]' for name in vehicles) + ' |')
    print('|---|' + '---|' * len(vehicles))
    for row, name, value, factor in _ROWS:
        if args.row and row not in args.row:
            continue
        cells: dict[str, tuple[float, float] | None] = {}
        for vehicle, base in vehicles.items():
            if name == 'creep_law' and isinstance(base, FullCarParams):
                cells[vehicle] = None  # the compiled full car has Shen–Hedrick–Elkins only
                continue
            params = base
            contact = rsgeo
            if name == 'contact':
                contact = contact_from_geometry(geometry, getattr(base, 'half_car_params', base))
            elif name is not None:
                new = getattr(base, name) * value if factor else value
                params = dataclasses.replace(base, **{name: new})
            cells[vehicle] = _critical(params, contact)
        table[row] = cells
        text = ['n/a' if c is None else f'{c[0]:.1f} / {c[1]:.1f}' for c in cells.values()]
        print(f'| {row} | ' + ' | '.join(text) + ' |', flush=True)
    if args.json:
        print(json.dumps({'rows': table}, allow_nan=True))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
