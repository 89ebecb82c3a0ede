"""Profile files: SIMPACK ``.prw``/``.prr`` and plain two-column text in millimetres, and the
one entry point that takes a built-in profile's name or a file (:func:`load_profile`)."""

import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from sim_core.contact.profiles import Profile, ProfileKind, rail_60e1, wheel_s1002
from sim_core.errors import ProfileError

__all__ = ['load_profile', 'load_profile_text_mm', 'load_simpack_profile']


def _read_lines(path: Path) -> list[str]:
    try:
        return path.read_text(encoding='utf-8', errors='replace').splitlines()
    except OSError as exc:
        raise ProfileError(f'cannot read profile file {path}: {exc}') from exc


def _parse_point(path: Path, number: int, line: str) -> tuple[float, float]:
    fields = line.replace(',', ' ').split()
    try:
        y, z = float(fields[0]), float(fields[1])
    except (IndexError, ValueError) as exc:
        raise ProfileError(
            f'{path}:{number}: expected two numbers y z, got {line.strip()!r}'
        ) from exc
    if not (math.isfinite(y) and math.isfinite(z)):
        raise ProfileError(f'{path}:{number}: point is not finite: {line.strip()!r}')
    return y, z


def _ordered(
    path: Path, numbers: list[int], y: NDArray[np.float64], z: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Points in increasing y, or a ProfileError naming the file line where y turns back."""
    if y.size < 4:
        raise ProfileError(f'{path}: expected at least 4 profile points, got {y.size}')
    if y[-1] < y[0]:
        y, z, numbers = y[::-1], z[::-1], numbers[::-1]
    bad = np.flatnonzero(np.diff(y) <= 0.0)
    if bad.size:
        i = int(bad[0]) + 1
        raise ProfileError(
            f'{path}:{numbers[i]}: profile is not single-valued in y '
            f'(y = {y[i]!r} does not continue the order of line {numbers[i - 1]})'
        )
    return y, z


def load_profile_text_mm(
    path: str | Path, *, kind: ProfileKind, mirror_y: bool = False, z_down: bool = False
) -> Profile:
    """Load a two-column text profile ``y z`` in **millimetres** ('#' or '!' start comments).

    By default the file is in this module's convention (y toward the field side, z up; a wheel's
    tape circle at y = 0). ``mirror_y`` flips y, ``z_down`` flips z (SIMPACK style).
    """
    path = Path(path)
    numbers, points = [], []
    for number, line in enumerate(_read_lines(path), start=1):
        text = line.strip()
        if not text or text[0] in '#!%':
            continue
        points.append(_parse_point(path, number, text))
        numbers.append(number)
    array = np.array(points, dtype=np.float64).reshape(-1, 2)
    y = array[:, 0] * (-1.0 if mirror_y else 1.0)
    z = array[:, 1] * (-1.0 if z_down else 1.0)
    y, z = _ordered(path, numbers, y, z)
    return Profile(y_m=y * 1e-3, z_m=z * 1e-3, kind=kind, name=str(path))


def load_simpack_profile(path: str | Path, *, kind: ProfileKind | None = None) -> Profile:
    """Load a SIMPACK ``.prw`` (wheel) or ``.prr`` (rail) profile file.

    Honours the header's ``type``, ``units.len.f`` (file length unit per metre), ``shift.y``,
    ``shift.z``, ``mirror.y`` and ``mirror.z``; SIMPACK's z axis points down, so z is negated.
    A wheel file must have its tape circle at y = 0 after these operations.
    """
    path = Path(path)
    header: dict[str, str] = {}
    numbers: list[int] = []
    points: list[tuple[float, float]] = []
    in_points = False
    for number, line in enumerate(_read_lines(path), start=1):
        text = line.split('!', 1)[0].strip()
        if not text:
            continue
        if text == 'point.begin':
            in_points = True
        elif text == 'point.end':
            in_points = False
        elif in_points:
            points.append(_parse_point(path, number, text))
            numbers.append(number)
        elif '=' in text:
            key, value = (part.strip() for part in text.split('=', 1))
            header.setdefault(key, value.strip("'"))  # 'type' is repeated: the first is the kind
    if not points:
        raise ProfileError(f'{path}: no points between point.begin and point.end')

    def number_of(key: str, default: float) -> float:
        try:
            return float(header.get(key, default))
        except ValueError as exc:
            raise ProfileError(f'{path}: header {key} = {header[key]!r} is not a number') from exc

    file_kind: ProfileKind = 'wheel' if number_of('type', 0.0) == 1.0 else 'rail'
    if kind is not None and kind != file_kind:
        raise ProfileError(f'{path}: header type says {file_kind} profile, but kind={kind!r}')
    per_m = number_of('units.len.f', 1000.0)
    if per_m <= 0.0:
        raise ProfileError(f'{path}: units.len.f must be > 0, got {per_m!r}')
    array = np.array(points, dtype=np.float64)
    y = array[:, 0] + number_of('shift.y', 0.0)
    z = array[:, 1] + number_of('shift.z', 0.0)
    if number_of('mirror.y', 0.0) == 1.0:
        y = -y
    if number_of('mirror.z', 0.0) == 1.0:
        z = -z
    y, z = _ordered(path, numbers, y, -z)
    return Profile(y_m=y / per_m, z_m=z / per_m, kind=file_kind, name=str(path))


def load_profile(spec: str | Path, *, kind: ProfileKind, cant_rad: float = 0.0) -> Profile:
    """A profile by name (``'s1002'``, ``'60e1'``) or from a file (.prw/.prr or text in mm).

    ``cant_rad`` (rails only) inclines the rail toward the track centre: the built-in 60E1 is
    built canted, a file profile is rotated by it (0 keeps the file as it is).
    """
    if kind == 'wheel' and cant_rad != 0.0:
        raise ProfileError(f'cant_rad applies to rails only, got {cant_rad!r} for a wheel')
    name = str(spec).strip().lower()
    if kind == 'wheel' and name == 's1002':
        return wheel_s1002()
    if kind == 'rail' and name == '60e1':
        return rail_60e1(cant_rad=cant_rad)
    path = Path(spec)
    if not path.is_file():
        raise ProfileError(f'{kind} profile {str(spec)!r} is neither a built-in name nor a file')
    if path.suffix.lower() in ('.prw', '.prr'):
        profile = load_simpack_profile(path, kind=kind)
    else:
        profile = load_profile_text_mm(path, kind=kind)
    if cant_rad == 0.0:
        return profile
    rotated = profile.rotated(cant_rad)
    return Profile(y_m=rotated.y_m, z_m=rotated.z_m, kind=kind, name=f'{path} cant {cant_rad:.5g}')
