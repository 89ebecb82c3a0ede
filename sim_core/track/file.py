"""Measured track geometry from a CSV file: s, y_left, y_right in metres, optionally z_level.

File format: '#' starts a comment; the first other line is a header naming the columns ``s``,
``y_left``, ``y_right`` and optionally ``z_level`` (each also accepted with the suffix ``_m``), in
any order, comma-separated; then one row per position, s strictly increasing. y_left and y_right
are the lateral deviations of each rail's gauge point, y to the left (DESIGN.md); z_level is the
longitudinal level, z up. Between rows the geometry is interpolated linearly; outside the
measured range it is refused. A file that is not in metres (any |y| or |z| > 0.1 m, which is
what millimetres look like) is refused with the line where it shows.
"""

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim_core.errors import ParameterError
from sim_core.track.random_track import run_in_window
from sim_core.track.sinusoidal import RailGeometry
from sim_core.validate import non_negative, readonly_array

__all__ = ['MeasuredTrack']

Array = NDArray[np.float64]

_MAX_DEVIATION_M = 0.1  # beyond this a rail deviation is millimetres, not metres
_REQUIRED = ('s', 'y_left', 'y_right')
_OPTIONAL = ('z_level',)


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class MeasuredTrack:
    """Measured rail geometry at points s (shape (n,), n >= 2) interpolated linearly.

    Parameters
    ----------
    s_points_m : array_like, shape (n,)
        Distances along the track [m], strictly increasing.
    left_points_m, right_points_m : array_like, shape (n,)
        Lateral deviations of the left and right rail [m].
    level_points_m : array_like, shape (n,), optional
        Longitudinal level [m] (default zero).
    run_in_m : float
        Run-in window over the first metres of s (0: the data as measured).
    name : str
        Where the data came from (in error messages).
    """

    s_points_m: Array
    left_points_m: Array
    right_points_m: Array
    level_points_m: Array | None = None
    run_in_m: float = 0.0
    name: str = 'measured track'

    def __post_init__(self) -> None:
        s = readonly_array('s_points_m', self.s_points_m)
        arrays = {'s_points_m': s}
        for key in ('left_points_m', 'right_points_m', 'level_points_m'):
            value = getattr(self, key)
            if value is None:
                value = np.zeros_like(s)
            arrays[key] = readonly_array(key, value)
            if arrays[key].shape != s.shape:
                raise ParameterError(
                    f'{self.name}: {key} must have the shape of s_points_m {s.shape}, got '
                    f'{arrays[key].shape}'
                )
        if s.size < 2:
            raise ParameterError(f'{self.name}: need at least 2 points, got {s.size}')
        if np.any(np.diff(s) <= 0.0):
            i = int(np.flatnonzero(np.diff(s) <= 0.0)[0]) + 1
            raise ParameterError(
                f'{self.name}: s_points_m must increase strictly, point {i} has s = {s[i]!r} m '
                f'after {s[i - 1]!r} m'
            )
        non_negative('run_in_m', self.run_in_m)
        for key, value in arrays.items():
            object.__setattr__(self, key, value)

    @classmethod
    def from_csv(cls, path: str | Path, *, run_in_m: float = 0.0) -> 'MeasuredTrack':
        """Read a CSV file in the format of the module docstring.

        Raises
        ------
        ParameterError
            Unreadable file, missing column, a field that is not a finite number, s not
            increasing, or values in millimetres; the message names the file and line.
        """
        path = Path(path)
        try:
            lines = path.read_text(encoding='utf-8').splitlines()
        except (OSError, UnicodeDecodeError) as exc:
            raise ParameterError(f'cannot read track file {path}: {exc}') from exc
        rows = [(n, text.strip()) for n, text in enumerate(lines, 1)]
        rows = [(n, text) for n, text in rows if text and not text.startswith('#')]
        if not rows:
            raise ParameterError(f'{path}: no header line (expected columns s, y_left, y_right)')
        header_line, header = rows[0]
        columns = _columns(path, header_line, header)
        values: dict[str, list[float]] = {name: [] for name in columns}
        for number, text in rows[1:]:
            fields = [part.strip() for part in text.split(',')]
            if len(fields) != len(columns):
                raise ParameterError(
                    f'{path}:{number}: expected {len(columns)} comma-separated fields, got '
                    f'{len(fields)}: {text!r}'
                )
            for name, field_text in zip(columns, fields, strict=True):
                values[name].append(_number(path, number, name, field_text))
            _check_row(path, number, values)
        if len(values['s']) < 2:
            raise ParameterError(f'{path}: need at least 2 data rows, got {len(values["s"])}')
        level = values.get('z_level')
        return cls(
            s_points_m=np.array(values['s']),
            left_points_m=np.array(values['y_left']),
            right_points_m=np.array(values['y_right']),
            level_points_m=None if level is None else np.array(level),
            run_in_m=run_in_m,
            name=str(path),
        )

    def _interp(self, s_m: ArrayLike, points: Array) -> Array:
        s = np.asarray(s_m, dtype=np.float64)
        low, high = float(self.s_points_m[0]), float(self.s_points_m[-1])
        if s.size and (float(np.min(s)) < low or float(np.max(s)) > high):
            bad = float(np.min(s)) if float(np.min(s)) < low else float(np.max(s))
            raise ParameterError(
                f'{self.name}: s = {bad!r} m is outside the measured range {low!r}..{high!r} m'
            )
        return np.asarray(self.window(s) * np.interp(s, self.s_points_m, points))

    def window(self, s_m: ArrayLike) -> Array:
        """Run-in window w(s) in [0, 1]."""
        return run_in_window(s_m, self.run_in_m)

    def alignment_m(self, s_m: ArrayLike) -> Array:
        """(y_left + y_right)/2 [m]."""
        return self._interp(s_m, 0.5 * (self.left_points_m + self.right_points_m))

    def gauge_m(self, s_m: ArrayLike) -> Array:
        """y_left - y_right [m]."""
        return self._interp(s_m, self.left_points_m - self.right_points_m)

    def level_m(self, s_m: ArrayLike) -> Array:
        """Longitudinal level, z up [m]."""
        level = self.level_points_m
        return self._interp(s_m, np.zeros_like(self.s_points_m) if level is None else level)

    def sample(self, s_m: ArrayLike) -> RailGeometry:
        """Rail geometry at distances ``s_m`` [m]."""
        return RailGeometry(
            alignment_m=self.alignment_m(s_m), gauge_m=self.gauge_m(s_m), level_m=self.level_m(s_m)
        )


def _columns(path: Path, number: int, header: str) -> list[str]:
    names = [part.strip().lower() for part in header.split(',')]
    columns = [name[:-2] if name.endswith('_m') else name for name in names]
    unknown = [n for n, c in zip(names, columns, strict=True) if c not in _REQUIRED + _OPTIONAL]
    if unknown:
        raise ParameterError(
            f'{path}:{number}: unknown column {unknown[0]!r} (expected s, y_left, y_right and '
            'optionally z_level, in metres; is the header missing?)'
        )
    missing = [name for name in _REQUIRED if name not in columns]
    if missing:
        raise ParameterError(f'{path}:{number}: missing column(s) {", ".join(missing)}')
    if len(set(columns)) != len(columns):
        raise ParameterError(f'{path}:{number}: a column is named twice: {header!r}')
    return columns


def _number(path: Path, number: int, name: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError as exc:
        raise ParameterError(f'{path}:{number}: {name} is not a number: {text!r}') from exc
    if not math.isfinite(value):
        raise ParameterError(f'{path}:{number}: {name} is not finite: {text!r}')
    return value


def _check_row(path: Path, number: int, values: dict[str, list[float]]) -> None:
    """The row just read: s increasing, deviations in metres."""
    s = values['s']
    if len(s) >= 2 and s[-1] <= s[-2]:
        raise ParameterError(
            f'{path}:{number}: s must increase strictly, got {s[-1]!r} m after {s[-2]!r} m'
        )
    for name in ('y_left', 'y_right', 'z_level'):
        if name in values and abs(values[name][-1]) > _MAX_DEVIATION_M:
            raise ParameterError(
                f'{path}:{number}: |{name}| = {abs(values[name][-1])!r} exceeds '
                f'{_MAX_DEVIATION_M} m: the file looks like millimetres (columns must be in metres)'
            )
