"""PNG figures of a run: truth, estimate and measurement along s; verdicts per band."""

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import NDArray

from vmv.grid_span import GridSpan
from vmv.scenario import Scenario

__all__ = ['plot_run']

_COLOURS = {'pass': 'tab:green', 'fail': 'tab:red', 'no-signal': 'tab:gray'}


def plot_run(
    folder: Path, span: GridSpan, scenario: Scenario, report: dict[str, Any]
) -> list[str]:
    """Write the figures into ``folder`` (along s: the samples of ``span``, the whole run or,
    for a run of several sections, its last section and margin); return their file names."""
    speed = scenario.run.speed_m_s
    fig, axes = plt.subplots(2, 1, figsize=(11, 7))
    s_m = speed * (np.arange(span.start, span.stop) * scenario.run.period_ns) * 1e-9
    curves: list[tuple[NDArray[np.float64] | None, str, dict[str, Any]]] = [
        (span.alignment_m, 'truth: alignment', dict(color='black', lw=1.6)),
        (span.lateral_m, 'measured wheelset lateral (raw)', dict(color='tab:orange', lw=0.9)),
        (
            None if span.published is None else span.published.alignment_m,
            f'estimate ({scenario.estimator.method})',
            dict(color='tab:blue', lw=1.0, ls='--'),
        ),
    ]
    start_m, end_m = (0.0, scenario.run.distance_m) if span.start == 0 else (s_m[0], s_m[-1])
    middle = 0.5 * (start_m + end_m)
    zoom = (max(start_m, middle - 30.0), min(end_m, middle + 30.0))
    for ax, window in zip(axes, ((start_m, end_m), zoom), strict=True):
        for values, label, style in curves:
            if values is not None:
                keep = (s_m >= window[0]) & (s_m <= window[1])
                ax.plot(s_m[keep], values[keep] * 1e3, label=label, **style)
        ax.set_xlim(*window)
        ax.set_xlabel('distance s [m]')
        ax.set_ylabel('lateral [mm]')
        ax.grid(alpha=0.3)
    axes[0].set_title(
        f'{scenario.name}: alignment truth, measurement and estimate at {speed:g} m/s'
    )
    axes[1].set_title(f'zoom on {zoom[0]:.0f}-{zoom[1]:.0f} m')
    axes[0].legend(loc='upper right')
    fig.tight_layout()
    fig.savefig(folder / 'along_s.png', dpi=110)
    plt.close(fig)

    methods = list(report['estimators'])
    bands = list(next(iter(report['estimators'].values()))['alignment']['bands'])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    width = 0.8 / len(methods)
    for i, method in enumerate(methods):
        entry = report['estimators'][method]['alignment']['bands']
        x = np.arange(len(bands)) + i * width
        nrmse = [min(entry[b]['nrmse'] or 0.0, 3.0) for b in bands]
        coherence = [entry[b]['coherence'] or 0.0 for b in bands]  # None: unavailable
        colours = [_COLOURS[entry[b]['verdict']] for b in bands]
        axes[0].bar(x, nrmse, width, color=colours, edgecolor='black', label=method)
        axes[1].bar(x, coherence, width, color=colours, edgecolor='black')
        for xi in x:
            axes[0].text(xi, 0.02, method[0], ha='center', va='bottom', fontsize=8)
    for ax, title in zip(
        axes, ('alignment NRMSE (clipped at 3)', 'alignment coherence'), strict=True
    ):
        ax.set_xticks(
            np.arange(len(bands)) + 0.4 - width / 2,
            [f'{b} m' if b[0].isdigit() else b for b in bands],
        )
        ax.set_title(title)
        ax.grid(alpha=0.3, axis='y')
    axes[0].axhline(0.5, color='black', ls=':', lw=1)
    axes[1].axhline(0.5, color='black', ls=':', lw=1)
    fig.suptitle('per band: green pass, red fail, grey no signal; letters: r raw, k kinematic')
    fig.tight_layout()
    fig.savefig(folder / 'bands.png', dpi=110)
    plt.close(fig)
    return ['along_s.png', 'bands.png']
