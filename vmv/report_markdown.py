"""report.md: a run's report.json for people (headline, losses, response, band tables, the
extra sensors' ablation, figures)."""

import math
from typing import Any

__all__ = ['report_markdown', 'who_stopped']


def who_stopped(reason: str) -> str:
    """'The run was interrupted' for a Ctrl-C or SIGTERM, else 'The vehicle stopped'."""
    return 'The run was interrupted' if reason.startswith('interrupted') else 'The vehicle stopped'


def _fmt(value: Any, scale: float = 1.0, digits: int = 3) -> str:
    if value is None:
        return '—'
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    return f'{value * scale:.{digits}g}'


def report_markdown(report: dict[str, Any], plots: list[str]) -> str:
    """The report for people: headline, losses, response, band tables, plots."""
    lines = [
        f'# vmv run `{report["scenario"]}`',
        '',
        f'{report["distance_m"]:.0f} m at {report["speed_m_s"]:g} m/s, {report["samples"]} samples '
        f'every {report["spacing_m"]:.4g} m; metrics from s = {report["evaluated_from_m"]:.0f} m.',
        '',
        f'Samples dropped {report["dropped"]}, duplicated {report["duplicated"]}, out of order '
        f'{report["out_of_order"]}'
        + (
            ' — **the run has losses**.'
            if report['dropped'] or report['duplicated'] or report['out_of_order']
            else ' (clean).'
        ),
        '',
        f'Kinematic (Klingel) wavelength {report["kinematic_wavelength_m"]:.2f} m; linear critical '
        f'speed {report["critical_speed_m_s"]:.1f} m/s.',
        '',
    ]
    if report.get('sections'):
        lines += [
            f'Scored in {len(report["sections"])} sections of about '
            f"{report['section_m'] / 1e3:g} km: the tables pool all of them, each section's "
            'figures are in report.json (`sections`), and along_s.png shows the last section.',
            '',
        ]
    if report.get('stopped'):
        lines += [
            f'**{who_stopped(report["stopped"])} before the end of the run** '
            f'({report["samples"]} of {report["planned_samples"]} samples): {report["stopped"]}.',
            '',
        ]
    response = report['response']
    if response.get('kind') is not None:
        ratio = response['period_ratio'] or response['kind']
        chaos = '' if response['chaos_k'] is None else f', 0-1 test K {response["chaos_k"]:.2f}'
        lines += [
            f'Wheelset response to the {response["forcing"]} forcing at {response["wavelength_m"]:g} '
            f'm ({response["cycles"]} cycles after the transient): {ratio}, gain '
            f'{response["gain"]:.3f}, phase {math.degrees(response["phase_rad"]):.1f} deg, '
            f'amplitude {response["amplitude_m"] * 1e3:.3f} mm, offset '
            f'{response["offset_m"] * 1e3:.3f} mm{chaos}.',
            '',
        ]
    for method, entry in report['estimators'].items():
        lines += [f'## Estimator `{method}` ({entry["source"]})', '']
        for channel in ('alignment', 'level'):
            forcing = entry[channel].get('forcing')
            if forcing:
                lines += [
                    f'{channel.capitalize()} at its forcing wavelength {forcing["wavelength_m"]:g} m: '
                    f'amplitude ratio {forcing["amplitude_ratio"]:.3f}, phase '
                    f'{math.degrees(forcing["phase_rad"]):.1f} deg.',
                    '',
                ]
        lines += [
            '| quantity | band | verdict | RMS error [mm] | NRMSE | correlation | gain | phase [deg] | coherence |',
            '|---|---|---|---|---|---|---|---|---|',
        ]
        for quantity in ('alignment', 'gauge', 'level'):
            for band, b in entry[quantity]['bands'].items():
                phase = None if b['phase_rad'] is None else math.degrees(b['phase_rad'])
                lines.append(
                    f'| {quantity} | {band} | {b["verdict"]} | {_fmt(b["rms_error_m"], 1e3)} | '
                    f'{_fmt(b["nrmse"])} | {_fmt(b["correlation"])} | {_fmt(b["gain"])} | '
                    f'{_fmt(phase, 1.0, 3)} | {_fmt(b["coherence"])} |'
                )
        lines += _ablation_lines(entry['alignment'].get('sensor_ablation'))
        lines += [
            '',
            'Gauge is not observable by this method (a symmetric gauge change exerts no '
            'first-order force on a conical wheelset); it is published as NaN.',
            '',
        ]
    lines += [f'Verdict rule: {report["verdict_rule"]}.', '']
    lines += [f'![{name}]({name})' for name in plots]
    return '\n'.join(lines) + '\n'


def _ablation_lines(ablation: dict[str, Any] | None) -> list[str]:
    """The alignment's D1 and 3–8 m NRMSE per sensor set (report.json's sensor_ablation)."""
    if not ablation:
        return []
    lines = [
        '',
        'What the extra sensors add (alignment NRMSE per sensor set):',
        '',
        '| sensors | D1 | 3-8 m |',
        '|---|---|---|',
    ]
    for name, entry in ablation.items():
        sensors = ', '.join(entry['sensors']) or 'lateral displacement and yaw only'
        if 'unavailable' in entry:
            lines.append(f'| {sensors} | unavailable: {entry["unavailable"]} | |')
            continue
        bands = entry['bands']
        lines.append(
            f'| {sensors} ({name}) | {_fmt(bands["D1"]["nrmse"])} | {_fmt(bands["3-8"]["nrmse"])} |'
        )
    return lines
