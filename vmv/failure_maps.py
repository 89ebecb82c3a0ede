"""Failure maps of a study: verdict, gain, phase and coherence over two axes, one map per facet.

Per facet value and estimator: the band verdict, Welch gain, phase and coherence of the mapped
band, the estimate's amplitude ratio and phase at a sinusoidal forcing, and the wheelset's gain.
Per facet value also one map of the vehicle's motion in seed 002's vocabulary (none, 1:1, 2:1,
2:2, 2:3, 2:5, other periodic, quasi-periodic, chaotic, or stopped: the task failed, e.g. the
vehicle derailed), with its label written in each cell, beside the wheelset's amplitude and offset.
"""

import itertools
import math
from pathlib import Path
from typing import Any

from vmv.paper_cases import paper_table
from vmv.study import MapSpec, Study

__all__ = ['study_markdown', 'write_maps']

_VERDICT_CODE = {'pass': 1.0, 'fail': 0.0, 'no-signal': 0.5}


def _facet_values(rows: list[dict[str, Any]], facets: tuple[str, ...]) -> list[tuple[Any, ...]]:
    seen: dict[tuple[Any, ...], None] = {}
    for row in rows:
        seen[tuple(row.get(f) for f in facets)] = None
    return list(seen)


def _methods(rows: list[dict[str, Any]]) -> list[str]:
    methods: dict[str, None] = {}
    for row in rows:
        for column in row:
            if column.endswith('.D1.verdict') and '.alignment.' in column:
                methods[column.split('.')[0]] = None
    return list(methods)


def write_maps(rows: list[dict[str, Any]], spec: MapSpec, out_dir: Path) -> list[Path]:
    """One PNG per facet value and estimator; returns their paths."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np

    out_dir.mkdir(parents=True, exist_ok=True)
    xs = sorted({r[spec.x] for r in rows})
    ys = sorted({r[spec.y] for r in rows})
    paths = []
    for facet, method in itertools.product(_facet_values(rows, spec.facets), _methods(rows)):
        chosen = [r for r in rows if tuple(r.get(f) for f in spec.facets) == facet]
        prefix = f'{method}.{spec.channel}.{spec.band}'
        panels = {
            f'verdict ({spec.channel} {spec.band})': (f'{prefix}.verdict', 'RdYlGn', (0, 1)),
            'gain': (f'{prefix}.gain', 'viridis', (0, 2)),
            'phase [deg]': (f'{prefix}.phase_rad', 'twilight_shifted', (-180, 180)),
            'coherence': (f'{prefix}.coherence', 'magma', (0, 1)),
            'amplitude ratio at the forcing': (
                f'{method}.{spec.channel}.forcing.amplitude_ratio',
                'viridis',
                (0, 2),
            ),
            'phase at the forcing [deg]': (
                f'{method}.{spec.channel}.forcing.phase_rad',
                'twilight_shifted',
                (-180, 180),
            ),
            'wheelset response gain': ('response.gain', 'viridis', (0, 3)),
        }
        fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.8))
        for ax, (title, (column, cmap, limits)) in zip(axes, panels.items(), strict=True):
            grid = np.full((len(ys), len(xs)), np.nan)
            for r in chosen:
                value = r.get(column)
                if r.get('status') != 'ok' or value is None or value == '':
                    continue
                silent = r.get(f'{prefix}.verdict') == 'no-signal'
                if silent and column.startswith(prefix) and not column.endswith('verdict'):
                    continue  # nothing to reconstruct in this band: its ratios mean nothing
                if column.endswith('verdict'):
                    value = _VERDICT_CODE[str(value)]
                elif column.endswith('phase_rad'):
                    value = math.degrees(float(value))
                grid[ys.index(r[spec.y]), xs.index(r[spec.x])] = float(value)
            colours = matplotlib.colormaps[cmap].with_extremes(bad='lightgrey')
            image = ax.imshow(
                grid, origin='lower', aspect='auto', cmap=colours, vmin=limits[0], vmax=limits[1]
            )
            ax.set_xticks(range(len(xs)), [f'{x:g}' for x in xs], rotation=45)
            ax.set_yticks(range(len(ys)), [f'{y:g}' for y in ys])
            ax.set_xlabel(spec.x)
            ax.set_ylabel(spec.y)
            ax.set_title(title)
            fig.colorbar(image, ax=ax, shrink=0.8)
        label = ', '.join(f'{f}={v}' for f, v in zip(spec.facets, facet, strict=True))
        fig.suptitle(
            f'{method}: {label or "all tasks"} (grey: failed, or no signal in the band; verdict: '
            'green pass, yellow no-signal, red fail)'
        )
        fig.tight_layout()
        name = '_'.join([method, *(f'{f}-{v}' for f, v in zip(spec.facets, facet, strict=True))])
        path = out_dir / f'{name.replace("/", "-").replace(" ", "")}.png'
        fig.savefig(path, dpi=90)
        plt.close(fig)
        paths.append(path)
    for facet in _facet_values(rows, spec.facets):
        chosen = [r for r in rows if tuple(r.get(f) for f in spec.facets) == facet]
        paths.append(_motion_map(chosen, spec, facet, xs, ys, out_dir))
    return paths


#: Motions of seed 002 with a colour each; other periodic motions share one.
_MOTIONS = ('none', '1:1', '2:1', '2:2', '2:3', '2:5', 'periodic', 'quasi-periodic', 'chaotic')
_MOTION_COLOURS = (
    '#f7f7f7', '#4daf4a', '#377eb8', '#984ea3', '#ff7f00', '#a65628', '#f781bf', '#ffff33',
    '#e41a1c', '#404040',
)  # fmt: skip


def _motion(row: dict[str, Any]) -> tuple[int, str]:
    """Colour index and cell label of a task's motion; the last colour: the task did not run."""
    if row.get('status') != 'ok':
        return len(_MOTIONS), 'stop' if row.get('status') == 'stopped' else 'fail'
    ratio = row.get('response.period_ratio') or ''
    kind = str(row.get('response.kind') or '')
    if ratio in _MOTIONS:
        return _MOTIONS.index(ratio), ratio
    if ratio:
        return _MOTIONS.index('periodic'), ratio
    if kind in _MOTIONS:
        return _MOTIONS.index(kind), {'quasi-periodic': 'qp', 'chaotic': 'ch'}.get(kind, '')
    return len(_MOTIONS), '?'


def _motion_map(
    rows: list[dict[str, Any]],
    spec: MapSpec,
    facet: tuple[Any, ...],
    xs: list[Any],
    ys: list[Any],
    out_dir: Path,
) -> Path:
    """The vehicle's motion over the two axes, with the wheelset's amplitude and offset."""
    import matplotlib
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.colors import ListedColormap

    codes = np.full((len(ys), len(xs)), np.nan)
    amplitude = np.full((len(ys), len(xs)), np.nan)
    offset = np.full((len(ys), len(xs)), np.nan)
    fig, axes = plt.subplots(1, 3, figsize=(17, 4.6))
    for row in rows:
        i, j = ys.index(row[spec.y]), xs.index(row[spec.x])
        code, text = _motion(row)
        codes[i, j] = code
        axes[0].text(j, i, text, ha='center', va='center', fontsize=6)
        if row.get('status') == 'ok' and row.get('response.amplitude_m') not in (None, ''):
            amplitude[i, j] = 1e3 * float(row['response.amplitude_m'])
            offset[i, j] = 1e3 * float(row['response.offset_m'])
    colours = ListedColormap(_MOTION_COLOURS).with_extremes(bad='white')
    axes[0].imshow(codes, origin='lower', aspect='auto', cmap=colours, vmin=-0.5,
                   vmax=len(_MOTION_COLOURS) - 0.5)  # fmt: skip
    axes[0].set_title('motion (p:q; qp quasi-periodic, ch chaotic, stop: derailed)')
    limit = max(float(np.nanmax(np.abs(offset))) if np.isfinite(offset).any() else 0.0, 1e-3)
    for ax, grid, title, cmap, limits in (
        (axes[1], amplitude, 'wheelset amplitude [mm]', 'viridis', (0.0, None)),
        (axes[2], offset, 'wheelset offset [mm]', 'coolwarm', (-limit, limit)),
    ):
        image = ax.imshow(
            grid, origin='lower', aspect='auto', vmin=limits[0], vmax=limits[1],
            cmap=matplotlib.colormaps[cmap].with_extremes(bad='lightgrey'),
        )  # fmt: skip
        ax.set_title(title)
        fig.colorbar(image, ax=ax, shrink=0.8)
    for ax in axes:
        ax.set_xticks(range(len(xs)), [f'{x:g}' for x in xs], rotation=45)
        ax.set_yticks(range(len(ys)), [f'{y:g}' for y in ys])
        ax.set_xlabel(spec.x)
        ax.set_ylabel(spec.y)
    label = ', '.join(f'{f}={v}' for f, v in zip(spec.facets, facet, strict=True))
    fig.suptitle(f"vehicle's motion: {label or 'all tasks'}")
    fig.tight_layout()
    name = '_'.join(['motion', *(f'{f}-{v}' for f, v in zip(spec.facets, facet, strict=True))])
    path = out_dir / f'{name.replace("/", "-").replace(" ", "")}.png'
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def trust_table(rows: list[dict[str, Any]]) -> list[str]:
    """Confusion table of the truth-free trust flag against the D1 verdict, over every window
    of every run, per estimator (the columns ``<method>.alignment.windows.<flag>.<verdict>``)."""
    from vmv.sweep import trust_label

    methods = sorted({k.split('.')[0] for r in rows for k in r if '.alignment.windows.' in k})
    if not methods:
        return []
    lines = [
        '## Trust flag against the D1 verdict, over all 200 m windows',
        '',
        '| estimator | fail, untrusted | fail, trusted | pass, untrusted | pass, trusted | '
        'fails flagged | passes flagged |',
        '|---|---|---|---|---|---|---|',
    ]

    def count(method: str, trusted: bool, verdict: str) -> int:
        key = f'{method}.alignment.windows.{trust_label(trusted)}.{verdict}'
        return int(sum(r.get(key) or 0 for r in rows))

    def share(part: int, whole: int) -> str:
        return f'{part / whole:.0%}' if whole else '—'

    totals = [0, 0, 0, 0]
    for method in methods:
        cells = [
            count(method, False, 'fail'),
            count(method, True, 'fail'),
            count(method, False, 'pass'),
            count(method, True, 'pass'),
        ]
        totals = [t + c for t, c in zip(totals, cells, strict=True)]
        lines.append(_trust_row(method, cells, share))
    lines += [_trust_row('**all**', totals, share), '']
    return lines


def _trust_row(name: str, cells: list[int], share: Any) -> str:
    fail_u, fail_t, pass_u, pass_t = cells
    return (
        f'| {name} | {fail_u} | {fail_t} | {pass_u} | {pass_t} | '
        f'{share(fail_u, fail_u + fail_t)} | {share(pass_u, pass_u + pass_t)} |'
    )


def study_markdown(
    study: Study, rows: list[dict[str, Any]], maps: list[Path], wall_s: float
) -> str:
    """report.md of a study: counts, failures, maps."""
    ok = [r for r in rows if r['status'] == 'ok']
    stopped = [r for r in rows if r['status'] == 'stopped']
    failed = [r for r in rows if r['status'] not in ('ok', 'stopped')]
    lines = [
        f'# Study `{study.name}`',
        '',
        f'{len(rows)} tasks: {len(ok)} ran, {len(stopped)} stopped before they could be scored '
        f'(the vehicle derailed, climbed or lost a wheel), {len(failed)} failed; wall time '
        f'{wall_s:.1f} s.',
        '',
    ]
    for title, chosen in (('Failed tasks', failed), ('Runs the vehicle did not finish', stopped)):
        if not chosen:
            continue
        lines += [f'## {title}', '', '| task | parameters | error |', '|---|---|---|']
        for r in chosen:
            labels = {
                k: v for k, v in r.items() if k not in ('task', 'key', 'status', 'error', 'wall_s')
            }
            lines.append(f'| {r["task"]} | {labels} | {r["error"]} |')
        lines.append('')
    if study.paper:
        lines += ['## The paper beside the project', '', *paper_table(study.paper, rows), '']
    lines += trust_table(ok)
    motion = [p for p in maps if p.name.startswith('motion_')]
    if motion:
        lines += [
            "## The vehicle's motion",
            '',
            *(f'![{p.stem}](maps/{p.name})' for p in motion),
            '',
        ]
    estimators = [p for p in maps if p not in motion]
    if estimators:
        lines += ['## Failure maps', '', *(f'![{p.stem}](maps/{p.name})' for p in estimators)]
    return '\n'.join(lines) + '\n'
