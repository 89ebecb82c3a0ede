"""Published cases beside the computed ones: the ``paper`` list of a study file, as a table.

Each case names the figure, what the paper says, optionally the motion it reports (``expect``:
a period ratio such as '2:1', or 'none' for no wheelset response) and the axis values it
applies to (``where``; an axis left out matches all its values):

```yaml
  paper:
    - {figure: 7(c), where: {speed: 30, kind: gauge, wavelength_m: 10.0, amplitude_m: 0.005},
       paper: the wheelset oscillations vanish, expect: none}
```

The table lists, for every task a case matches, the project's response (period ratio or kind,
gain and phase at the forcing, amplitude, offset, the 0–1 test's K) and whether the motion type
agrees with ``expect``; a task that failed (for example, the vehicle derailed) shows its error.
"""

import math
from dataclasses import dataclass
from typing import Any

from vmv.errors import ScenarioError

__all__ = ['PaperCase', 'paper_cases', 'paper_table']

_KEYS = {'figure', 'where', 'paper', 'expect'}


@dataclass(frozen=True, slots=True, kw_only=True)
class PaperCase:
    """One published case: figure, the axis values it applies to, the paper's words, its motion."""

    figure: str
    where: tuple[tuple[str, Any], ...]
    paper: str
    expect: str | None = None

    def matches(self, row: dict[str, Any]) -> bool:
        """True if the task's axis values agree with every value of ``where``."""
        return all(_same(row.get(axis), value) for axis, value in self.where)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, int | float) and isinstance(b, int | float):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
    return str(a) == str(b)


def paper_cases(spec: Any, axes: dict[str, list[Any]], where: str) -> tuple[PaperCase, ...]:
    """Validate the ``paper`` list of a study file against its axes."""
    if not isinstance(spec, list):
        raise ScenarioError(f'{where}: paper must be a list of cases')
    cases = []
    for i, item in enumerate(spec):
        if not isinstance(item, dict) or not {'figure', 'paper'} <= set(item) <= _KEYS:
            raise ScenarioError(
                f'{where}: paper[{i}] needs figure and paper (and optionally where, expect), '
                f'got {item!r}'
            )
        values = item.get('where') or {}
        unknown = sorted(set(values) - set(axes))
        if unknown:
            raise ScenarioError(f'{where}: paper[{i}].where names no axis: {unknown}')
        cases.append(
            PaperCase(
                figure=str(item['figure']),
                where=tuple(sorted(values.items())),
                paper=str(item['paper']),
                expect=None if item.get('expect') is None else str(item['expect']),
            )
        )
    return tuple(cases)


def _motion(row: dict[str, Any]) -> str:
    return str(row.get('response.period_ratio') or row.get('response.kind') or '?')


def _project(row: dict[str, Any]) -> str:
    if row['status'] != 'ok':
        return f'{row["status"]}: {row["error"]}'
    parts = [f'**{_motion(row)}**']
    gain, phase = row.get('response.gain'), row.get('response.phase_rad')
    if gain is not None and phase is not None:
        parts.append(f'gain {gain:.2f}, phase {math.degrees(phase):+.0f}°')
    for key, label in (('response.amplitude_m', 'amplitude'), ('response.offset_m', 'offset')):
        if row.get(key) is not None:
            parts.append(f'{label} {row[key] * 1e3:.2f} mm')
    if row.get('response.chaos_k') is not None:
        parts.append(f'K {row["response.chaos_k"]:.2f}')
    if row.get('stopped'):
        parts.append(f'then stopped: {row["stopped"]}')
    return ', '.join(parts)


def _agrees(case: PaperCase, row: dict[str, Any]) -> str:
    if case.expect is None:
        return '–'
    if row['status'] != 'ok':
        return 'no'
    return 'yes' if _motion(row) == case.expect else 'no'


def paper_table(cases: tuple[PaperCase, ...], rows: list[dict[str, Any]]) -> list[str]:
    """Markdown lines: one row per (case, matching task), and the count of agreements."""
    lines = [
        '| figure | case | paper | project | same motion |',
        '|---|---|---|---|---|',
    ]
    agreed = judged = 0
    for case in cases:
        fixed = {axis for axis, _ in case.where}
        matched = [r for r in rows if case.matches(r)]
        if not matched:
            lines.append(
                f'| {case.figure} | {dict(case.where)} | {case.paper} | no such task | – |'
            )
        for row in matched:
            free = {
                k: v
                for k, v in row.items()
                if k not in fixed
                and k not in ('task', 'key', 'status', 'error', 'wall_s')
                and not k.startswith(('response.', 'dropped', 'stopped'))
                and '.' not in k
            }
            label = ', '.join(f'{k} {v}' for k, v in (*case.where, *free.items()))
            verdict = _agrees(case, row)
            judged += verdict in ('yes', 'no')
            agreed += verdict == 'yes'
            lines.append(
                f'| {case.figure} | {label} | {case.paper} | {_project(row)} | {verdict} |'
            )
    lines += ['', f'Same type of motion as the paper in {agreed} of {judged} judged rows.']
    return lines
