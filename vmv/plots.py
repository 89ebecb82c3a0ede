"""PNG figures of a run: truth, estimate and measurement along s; verdicts per band."""

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np

from bags import ESTIMATE, MEASUREMENT, TRUTH, RunBag
from vmv.scenario import Scenario

__all__ = ['plot_run']

_COLOURS = {'pass': 'tab:green', 'fail': 'tab:red', 'no-signal': 'tab:gray'}


def plot_run(folder: Path, bag: RunBag, scenario: Scenario, report: dict[str, Any]) -> list[str]:
    """Write the figures into ``folder``; return their file names."""
    speed = scenario.run.speed_m_s
    fig, axes = plt.subplots(2, 1, figsize=(11, 7))
    curves: list[tuple[str, str, str, dict[str, Any]]] = [
        (TRUTH.name, 'alignment', 'truth: alignment', dict(color='black', lw=1.6)),
        (
            MEASUREMENT.name,
            'wheelset_1/lateral',
            'measured wheelset lateral (raw)',
            dict(color='tab:orange', lw=0.9),
        ),
        (
            ESTIMATE.name,
            'alignment',
            f'estimate ({scenario.estimator.method})',
            dict(color='tab:blue', lw=1.0, ls='--'),
        ),
    ]
    end_m = scenario.run.distance_m
    zoom = (max(0.0, end_m / 2 - 30.0), min(end_m, end_m / 2 + 30.0))
    for ax, window in zip(axes, ((0.0, end_m), zoom), strict=True):
        for topic, joint, label, style in curves:
            series = bag.joints.get(topic)
            if series is not None and series.stamps_ns.size:
                s_m = series.stamps_ns * 1e-9 * speed
                keep = (s_m >= window[0]) & (s_m <= window[1])
                ax.plot(s_m[keep], series.position(joint)[keep] * 1e3, label=label, **style)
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
