"""Precomputed contact tables written by other codes: the DTU RSGEO format.

RSGEO (the contact-geometry preprocessor of DTU's DYTSI Cooperrider-bogie code) tabulates one
wheel's contact against the wheelset lateral displacement; the other wheel follows from y → -y.
The file is whitespace-separated: an optional ``#`` line, one header line of quoted column names,
then one row per displacement, SI units (see ``data/README.md``). The table is read as the *left*
wheel in REP 103 (y > 0 toward it: its rolling radius grows with y).
"""

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim_core.errors import ContactError, ProfileError

__all__ = ['RSGEO_COLUMNS', 'RsgeoTable', 'load_rsgeo_table']

Array = NDArray[np.float64]

# Header names of the 13 RSGEO columns and the field each is read into (data/README.md).
RSGEO_COLUMNS = (
    ('rh(51)', 'y_m'),
    ('Normalforce', 'normal_force_n'),
    ('DATAN(TANDJA(1,1))', 'contact_angle_rad'),
    ('a(1,1)', 'a_m'),
    ('b(1,1)', 'b_m'),
    ('BJA(2,1,1)+0,75', 'wheel_contact_y_m'),
    ('R0J(1,1)', 'rolling_radius_m'),
    ('c11', 'c11'),
    ('c22', 'c22'),
    ('c23', 'c23'),
    ('BJA(3,1,1)', 'contact_z_m'),
    ('Penetration', 'penetration_m'),
    ('BJA(2,1,1)+0.75+rh(51)', 'track_contact_y_m'),
)


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class RsgeoTable:
    """One wheel's tabulated contact, each field of shape (n,) over increasing ``y_m`` [m].

    Fields: static normal force [N], contact angle [rad], Hertz semi-axes a (longitudinal) and
    b [m], contact position on the wheel from the wheelset centre [m], rolling radius [m],
    Kalker's C11, C22, C23, vertical contact position [m], static penetration [m] and the lateral
    contact position in the track frame [m] (zero in the DYTSI file).
    """

    y_m: Array
    normal_force_n: Array
    contact_angle_rad: Array
    a_m: Array
    b_m: Array
    wheel_contact_y_m: Array
    rolling_radius_m: Array
    c11: Array
    c22: Array
    c23: Array
    contact_z_m: Array
    penetration_m: Array
    track_contact_y_m: Array
    name: str = 'table'

    def __post_init__(self) -> None:
        for _, field_name in RSGEO_COLUMNS:
            array = np.array(getattr(self, field_name), dtype=np.float64)
            array.flags.writeable = False
            object.__setattr__(self, field_name, array)
        if np.any(np.diff(self.y_m) <= 0.0):
            raise ProfileError(f'{self.name}: y_m must be strictly increasing')
        if np.max(np.abs(self.y_m)) > 0.1:
            raise ProfileError(f'{self.name}: |y_m| must stay below 0.1 m (a table in mm?)')
        radius = self.rolling_radius_m
        if not np.all((radius > 0.2) & (radius < 0.7)):
            raise ProfileError(
                f'{self.name}: rolling radii must lie between 0.2 and 0.7 m, got '
                f'{np.min(radius)!r}..{np.max(radius)!r} (wrong unit?)'
            )

    def _at(self, column: Array, y: Array) -> Array:
        if np.min(y) < self.y_m[0] or np.max(y) > self.y_m[-1]:
            raise ContactError(
                f'{self.name}: y_m must lie within {self.y_m[0]:.6g}..{self.y_m[-1]:.6g} m'
            )
        return np.asarray(np.interp(y, self.y_m, column), dtype=np.float64)

    def left_right(self, name: str, y_m: ArrayLike) -> tuple[Array, Array]:
        """Column ``name`` for the left (table at y) and right (table at -y) wheel at ``y_m``."""
        column = getattr(self, name)
        y = np.asarray(y_m, dtype=np.float64)
        return self._at(column, y), self._at(column, -y)

    def delta_r_m(self, y_m: ArrayLike) -> Array:
        """Rolling-radius difference Δr = r_left - r_right [m] at ``y_m`` (odd in y)."""
        left, right = self.left_right('rolling_radius_m', y_m)
        return left - right

    def symmetric_y_m(self) -> Array:
        """The table's displacements that have their mirror image inside the table."""
        limit = min(-float(self.y_m[0]), float(self.y_m[-1]))
        return np.asarray(self.y_m[np.abs(self.y_m) <= limit + 1e-12], dtype=np.float64)


def load_rsgeo_table(path: str | Path) -> RsgeoTable:
    """Read a DTU RSGEO contact table (13 columns, SI units; the header names are checked)."""
    path = Path(path)
    try:
        lines = path.read_text(encoding='utf-8', errors='replace').splitlines()
    except OSError as exc:
        raise ProfileError(f'cannot read contact table {path}: {exc}') from exc
    rows: list[list[float]] = []
    header_seen = False
    expected = [name for name, _ in RSGEO_COLUMNS]
    for number, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text.startswith('#'):
            continue
        if not header_seen:
            names = [part.strip('"') for part in text.split()]
            if names != expected:
                raise ProfileError(
                    f'{path}:{number}: expected the RSGEO header {expected}, got {names}'
                )
            header_seen = True
            continue
        parts = text.split()
        if len(parts) != len(expected):
            raise ProfileError(
                f'{path}:{number}: expected {len(expected)} columns, got {len(parts)}'
            )
        try:
            values = [float(part) for part in parts]
        except ValueError as exc:
            raise ProfileError(f'{path}:{number}: not a number in {text!r}') from exc
        if not all(math.isfinite(v) for v in values):
            raise ProfileError(f'{path}:{number}: non-finite value in {text!r}')
        rows.append(values)
    if len(rows) < 2:
        raise ProfileError(f'{path}: expected a header and at least two rows')
    table = np.array(rows)
    columns = {field: table[:, k] for k, (_, field) in enumerate(RSGEO_COLUMNS)}
    return RsgeoTable(name=str(path), **columns)
