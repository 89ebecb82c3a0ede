"""Metrics of a reconstruction per wavelength band, verdicts, and the response to a sinusoid.

Truth x and estimate y are sampled on the same uniform distance grid. Per band (EN 13848-1
D1 3-25 m, D2 25-70 m and the sub-bands of REFERENCE.md §8) both are band-passed with a
zero-phase ideal filter in the wavenumber domain and compared: RMS error, NRMSE (error RMS over
truth RMS), correlation; and, from Welch spectra, the transfer function H1 = S_xy/S_xx (gain and
phase) and the coherence |S_xy|²/(S_xx S_yy), each summed over the band's wavenumbers.
"""

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.signal import csd, detrend, welch

from inverse.errors import MetricsError

__all__ = [
    'BANDS',
    'BandSums',
    'VerdictRule',
    'band_entry',
    'band_metrics',
    'band_pass',
    'band_sums',
    'band_table',
    'section_std',
    'sinusoid_amplitude',
    'window_verdicts',
]

#: Wavelength bands [m]: EN 13848-1 D1 and D2 and the sub-bands of REFERENCE.md §8.
BANDS: dict[str, tuple[float, float]] = {
    'D1': (3.0, 25.0),
    'D2': (25.0, 70.0),
    '3-8': (3.0, 8.0),
    '8-15': (8.0, 15.0),
    '15-25': (15.0, 25.0),
}


@dataclass(frozen=True, slots=True, kw_only=True)
class VerdictRule:
    """Failure rule of REFERENCE.md §8 (a proposal, not a standard).

    A band fails if coherence < ``min_coherence``, gain outside [``min_gain``, ``max_gain``],
    |phase| > ``max_phase_rad`` or NRMSE > ``max_nrmse``. A band whose truth RMS is below
    ``no_signal_fraction`` of the truth RMS over 3-70 m (or below ``no_signal_floor_m``) has
    nothing to reconstruct and gets 'no-signal'.
    """

    min_coherence: float = 0.5
    min_gain: float = 0.8
    max_gain: float = 1.25
    max_phase_rad: float = math.radians(30.0)
    max_nrmse: float = 0.5
    no_signal_fraction: float = 0.05
    no_signal_floor_m: float = 1e-5

    def verdict(
        self, metrics: dict[str, float], truth_rms_m: float, reference_rms_m: float
    ) -> str:
        """'pass', 'fail' or 'no-signal' for one band's metrics."""
        if truth_rms_m < max(self.no_signal_fraction * reference_rms_m, self.no_signal_floor_m):
            return 'no-signal'
        ok = (
            metrics['coherence'] >= self.min_coherence
            and self.min_gain <= metrics['gain'] <= self.max_gain
            and abs(metrics['phase_rad']) <= self.max_phase_rad
            and metrics['nrmse'] is not None
            and metrics['nrmse'] <= self.max_nrmse
        )
        return 'pass' if ok else 'fail'

    def describe(self) -> str:
        """The rule in words, for reports."""
        return (
            f'fail if coherence < {self.min_coherence}, gain outside {self.min_gain}-{self.max_gain}, '
            f'|phase| > {math.degrees(self.max_phase_rad):.0f} deg or NRMSE > {self.max_nrmse}; '
            f'no-signal if the truth band RMS is below {self.no_signal_fraction:.0%} of its 3-70 m '
            f'RMS or below {self.no_signal_floor_m * 1e3:g} mm'
        )


def _check_pair(truth: NDArray[np.float64], estimate: NDArray[np.float64]) -> None:
    if truth.shape != estimate.shape or truth.ndim != 1:
        raise MetricsError(
            f'truth and estimate must be 1-D of equal length, got {truth.shape} and {estimate.shape}'
        )
    if truth.size < 64:
        raise MetricsError(f'need at least 64 samples to compare, got {truth.size}')
    if not (np.all(np.isfinite(truth)) and np.all(np.isfinite(estimate))):
        raise MetricsError('truth and estimate must be finite')


def band_pass(
    signal: NDArray[np.float64], spacing_m: float, shortest_m: float, longest_m: float
) -> NDArray[np.float64]:
    """Zero-phase ideal band-pass keeping wavelengths in [shortest_m, longest_m], shape (n,).

    The linear trend is removed first so that the periodic extension of the FFT has no jump.
    """
    x = detrend(np.asarray(signal, dtype=np.float64), type='linear')
    k = np.fft.rfftfreq(x.size, d=spacing_m)
    keep = (k >= 1.0 / longest_m) & (k <= 1.0 / shortest_m)
    return np.asarray(np.fft.irfft(np.fft.rfft(x) * keep, n=x.size), dtype=np.float64)


#: Welch segments resolve the longest standard band (D2, 70 m) four times over, for every band,
#: so a band's metrics do not depend on which other bands are computed with it.
_WELCH_SEGMENT_M = 4 * 70.0


@dataclass(frozen=True, slots=True, kw_only=True)
class BandSums:
    """Additive sums of one band over one record (or several: add them), from which
    :func:`band_entry` computes the metrics of :func:`band_table`.

    ``n`` samples of the band-passed truth xt and estimate xe: Σxt, Σxt², Σxe, Σxe², Σxt·xe and
    Σ(xe - xt)²; ``segments`` Welch segments, and the in-band sums of their averaged cross and
    auto spectra times ``segments`` (so spectra of several records average by segment count);
    ``reference_n`` and ``reference_sq`` the samples and Σ of the truth's 3-70 m band squared.
    """

    n: int
    truth_sum: float
    truth_sq: float
    estimate_sum: float
    estimate_sq: float
    cross: float
    error_sq: float
    segments: int
    sxy: complex
    sxx: float
    syy: float
    reference_n: int
    reference_sq: float

    def __add__(self, other: 'BandSums') -> 'BandSums':
        return BandSums(
            **{name: getattr(self, name) + getattr(other, name) for name in self.__slots__}
        )


def band_sums(
    truth: NDArray[np.float64],
    estimate: NDArray[np.float64],
    spacing_m: float,
    bands: dict[str, tuple[float, float]],
) -> dict[str, BandSums]:
    """The :class:`BandSums` of every band of one record (truth and estimate (n,))."""
    _check_pair(truth, estimate)
    nperseg = min(truth.size, max(256, round(_WELCH_SEGMENT_M / spacing_m)))
    segments = (truth.size - nperseg) // (nperseg - nperseg // 2) + 1
    fs = 1.0 / spacing_m
    k, Sxy = csd(truth, estimate, fs=fs, nperseg=nperseg, detrend='linear')
    _, Sxx = welch(truth, fs=fs, nperseg=nperseg, detrend='linear')
    _, Syy = welch(estimate, fs=fs, nperseg=nperseg, detrend='linear')
    reference_sq = float(np.sum(band_pass(truth, spacing_m, 3.0, 70.0) ** 2))
    sums = {}
    for name, (shortest, longest) in bands.items():
        xt = band_pass(truth, spacing_m, shortest, longest)
        xe = band_pass(estimate, spacing_m, shortest, longest)
        in_band = (k >= 1.0 / longest) & (k <= 1.0 / shortest)
        sums[name] = BandSums(
            n=truth.size,
            truth_sum=float(np.sum(xt)),
            truth_sq=float(np.sum(xt**2)),
            estimate_sum=float(np.sum(xe)),
            estimate_sq=float(np.sum(xe**2)),
            cross=float(np.sum(xt * xe)),
            error_sq=float(np.sum((xe - xt) ** 2)),
            segments=segments,
            sxy=complex(Sxy[in_band].sum()) * segments,
            sxx=float(Sxx[in_band].sum()) * segments,
            syy=float(Syy[in_band].sum()) * segments,
            reference_n=truth.size,
            reference_sq=reference_sq,
        )
    return sums


def band_entry(sums: BandSums, rule: VerdictRule) -> dict[str, Any]:
    """Metrics (keys of DESIGN.md's B) and verdict of one band from its sums."""
    n = sums.n
    truth_rms = math.sqrt(sums.truth_sq / n)
    error_rms = math.sqrt(sums.error_sq / n)
    truth_var = max(sums.truth_sq / n - (sums.truth_sum / n) ** 2, 0.0)
    estimate_var = max(sums.estimate_sq / n - (sums.estimate_sum / n) ** 2, 0.0)
    denominator = math.sqrt(truth_var * estimate_var)
    sxy, sxx, syy = sums.sxy / sums.segments, sums.sxx / sums.segments, sums.syy / sums.segments
    metrics: dict[str, Any] = {
        'rms_error_m': error_rms,
        'nrmse': error_rms / truth_rms if truth_rms > 0 else None,
        'correlation': sums.cross / n / denominator if denominator > 0 else 0.0,
        'gain': abs(sxy) / sxx if sxx > 0 else 0.0,
        'phase_rad': float(np.angle(sxy)),
        'coherence': abs(sxy) ** 2 / (sxx * syy) if sxx * syy > 0 else 0.0,
        'truth_rms_m': truth_rms,
    }
    reference_rms = math.sqrt(sums.reference_sq / sums.reference_n)
    metrics['verdict'] = rule.verdict(metrics, truth_rms, reference_rms)
    return metrics


def band_table(
    truth: NDArray[np.float64],
    estimate: NDArray[np.float64],
    spacing_m: float,
    bands: dict[str, tuple[float, float]],
    rule: VerdictRule,
) -> dict[str, dict[str, Any]]:
    """Metrics (keys of DESIGN.md's B) of every band, from one set of Welch spectra."""
    return {
        name: band_entry(sums, rule)
        for name, sums in band_sums(truth, estimate, spacing_m, bands).items()
    }


def window_verdicts(
    truth: NDArray[np.float64],
    estimate: NDArray[np.float64],
    spacing_m: float,
    windows: list[slice],
    rule: VerdictRule,
    band: tuple[float, float] = BANDS['D1'],
) -> list[str]:
    """The verdict of ``band`` in each window of one record (truth and estimate (n,)).

    Both are band-passed over the whole record first and then cut into the windows, so a window
    is judged on the record's ``band`` content: a band-pass of the window alone would let a
    wavelength just outside the band leak into it through the window's edges (a 30 m sinusoid
    puts over a quarter of its RMS into a 200 m window's D1 band) and judge an estimate on wavelengths
    the band does not hold. The no-signal reference is the record's 3-70 m truth in the window.
    """
    _check_pair(truth, estimate)
    xt, xe = (band_pass(x, spacing_m, *band) for x in (truth, estimate))
    reference = band_pass(truth, spacing_m, 3.0, 70.0)
    verdicts = []
    for window in windows:
        length_m = (window.stop - window.start) * spacing_m
        whole = (2.0 * spacing_m, length_m)  # every wavenumber of the window but its mean
        sums = band_sums(xt[window], xe[window], spacing_m, {'band': whole})['band']
        sums = replace(sums, reference_sq=float(np.sum(reference[window] ** 2)))
        verdicts.append(str(band_entry(sums, rule)['verdict']))
    return verdicts


def band_metrics(
    truth: NDArray[np.float64],
    estimate: NDArray[np.float64],
    spacing_m: float,
    band: tuple[float, float],
    rule: VerdictRule,
) -> dict[str, Any]:
    """Metrics of one band; the same numbers as that band's entry of :func:`band_table`."""
    return band_table(truth, estimate, spacing_m, {'band': band}, rule)['band']


def section_std(
    truth: NDArray[np.float64],
    estimate: NDArray[np.float64],
    spacing_m: float,
    section_m: float = 200.0,
    band: tuple[float, float] = BANDS['D1'],
) -> dict[str, Any]:
    """EN 13848-6 style indicator: standard deviation of the band-passed signal per section.

    Truth and estimate are band-passed (D1 by default) and cut into consecutive sections of
    ``section_m``; returns the per-section standard deviations of both and the largest absolute
    and relative differences (the quantity a track-quality index would get wrong).
    """
    _check_pair(truth, estimate)
    per = round(section_m / spacing_m)
    count = truth.size // per
    if count < 1:
        raise MetricsError(
            f'record of {truth.size * spacing_m:.0f} m is shorter than one {section_m} m section'
        )
    xt = band_pass(truth, spacing_m, *band)[: count * per].reshape(count, per)
    xe = band_pass(estimate, spacing_m, *band)[: count * per].reshape(count, per)
    truth_std, estimate_std = xt.std(axis=1), xe.std(axis=1)
    difference = np.abs(estimate_std - truth_std)
    relative = difference / np.where(truth_std > 0, truth_std, np.inf)
    return {
        'section_m': section_m,
        'truth_std_m': truth_std.tolist(),
        'estimate_std_m': estimate_std.tolist(),
        'max_std_error_m': float(difference.max()),
        'max_relative_std_error': float(relative.max()),
    }


def sinusoid_amplitude(
    signal: NDArray[np.float64], s_m: NDArray[np.float64], wavelength_m: float
) -> complex:
    """Complex amplitude X of signal ≈ c + Re(X e^{i 2π s/λ}), least squares over the samples.

    Fit over an integer number of wavelengths at the end of the record, where transients have
    decayed; phase is relative to sin-free cosine at s = 0: Re(X e^{iks}) = |X| cos(ks + arg X).
    """
    span = s_m[-1] - s_m[0]
    cycles = math.floor(span / wavelength_m)
    if cycles < 1:
        raise MetricsError(
            f'record of {span:.1f} m is shorter than one wavelength {wavelength_m} m'
        )
    use = s_m >= s_m[-1] - cycles * wavelength_m
    ks = 2.0 * math.pi * s_m[use] / wavelength_m
    basis = np.column_stack([np.ones(ks.size), np.cos(ks), np.sin(ks)])
    coef, *_ = np.linalg.lstsq(basis, signal[use], rcond=None)
    return complex(coef[1], -coef[2])
