"""Classification of a sinusoidally forced response in the vocabulary of seed 002 (p:q motions).

A response y(s) (e.g. the leading wheelset's lateral displacement) to a forcing of wavelength
λ_f is analysed over the last M whole forcing cycles of the record, resampled by a cubic spline
on N phases per cycle (N ≥ the samples per cycle):

    Y[j, i] = y(s0 + (j + i/N) λ_f),    j = 0..M-1,  i = 0..N-1,

i.e. the stroboscopic (Poincaré) sections of the forced system at N forcing phases at once.

**Period p** (True & Christiansen's first number): the smallest p ≤ ``max_periods`` with

    d_p = rms_{j,i}( Y[j+p, i] - Y[j, i] ) / A ≤ min(tolerance, max(3 min_p' d_p', 10⁻³)),

with A = (max y - min y)/2. All N phases are compared because one section phase can be blind to
a subharmonic (sin(πs/λ_f) vanishes at every s0 + jλ_f with s0 = 0). The second bound keeps a
small subharmonic from passing as period 1 when the record repeats much better after 2 periods
(the half car's 15 m gauge case repeats to 4.5 % of A after one period, to 3·10⁻⁵ after two: a
2:2 motion); white noise of standard deviation σ adds about √2 σ/A to every d_p alike, so the
default ``tolerance`` 0.05 tolerates noise up to ≈ 3 % of A.

**Oscillations q** (the second number): the number of local maxima per repetition of the mean
repetition Z(φ) = mean_m y(s0 + (m p + φ) λ_f), φ ∈ [0, p), taken on its periodic extension and
counted with a prominence ≥ ``prominence`` (max Z - min Z), so that q counts the loops of the
phase portrait as the seed does (its 2:3 and 2:5 motions are one large swing per two forcing
periods with one or two extra swings, 'clearly seen as the small loops on the phase portrait').
In this convention a pure sinusoid is 1:1, a response at half the forcing wavenumber 2:1 (the
gauge cases, Fig. 6–7(a)), and sin(k s) + 0.5 sin(k s/2) is 2:2 ('two periods of the forcing as
well as of the lateral oscillation of the wheel set are needed before the motion is repeated').
Limits: q depends on the prominence threshold for swings smaller than it (a shoulder is not a
maximum); a non-sinusoidal 1:1 shape with two maxima per period is 1:2 (a superharmonic). The
count of the strongest Fourier line of Z, h* = argmax_{h≥1} |Ẑ_h| (so k_dominant = h*/(p λ_f)),
is reported as ``dominant_oscillations``; it equals q for near-sinusoidal shapes.

**Gain and phase** at the forcing wavenumber k = 2π/λ_f: least squares of
y ≈ c + Re(X_y e^{iks}) and f ≈ c' + Re(X_f e^{iks}) over the original samples of the M cycles;
gain = |X_y/X_f|, phase_rad = arg(X_y/X_f) ∈ (-π, π]. If y(s) = G f(s - δ), phase = -kδ:
**negative phase = the response lags** the forcing.

**0–1 test for chaos** (Gottwald & Melbourne 2004, 2009) on the section φ_j = Y[j, i*] at the
phase i* where the section varies most: p_c(n) = Σ_{j≤n} φ_j cos jc, q_c(n) = Σ_{j≤n} φ_j sin jc,

    M_c(n) = mean_j [(p_c(j+n) - p_c(j))² + (q_c(j+n) - q_c(j))²],
    D_c(n) = M_c(n) - (E φ)² (1 - cos nc)/(1 - cos c),   n = 1..n_cut = M/10,

K_c = corr(n, D_c(n)) (the correlation method, Gottwald & Melbourne 2009 §3), K = median of K_c
over ``chaos_draws`` values of c drawn uniformly in (π/5, 4π/5) from the given generator. K ≈ 0
for periodic and quasi-periodic, K ≈ 1 for chaotic sections. White noise also gives K ≈ 1, so
``chaotic`` requires K > ``chaos_threshold`` and no period; K is nan for fewer than 40 cycles.

**Kind**: 'none' if A ≤ max(``relative_floor`` |X_f|, ``absolute_floor_m``) (the wheelset does not
respond: the seed's 'no-displacement' cases, Fig. 7(c), 8(d), 10(d)); else 'periodic' if a p was
found; else 'chaotic' if K > threshold; else 'quasi-periodic' (which also covers periods beyond
``max_periods`` and transients that have not died out, cf. seed Fig. 9(c)).

References: True, H., Christiansen, L. E. (seed 002), §4; Gottwald, G. A., Melbourne, I. (2004)
Proc. R. Soc. A 460, 603–611; Gottwald, G. A., Melbourne, I. (2009) SIAM J. Appl. Dyn. Syst. 8,
129–145, eqs. (2.1)–(2.5), (3.1).
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline
from scipy.signal import find_peaks

from sim_core.errors import ParameterError
from sim_core.validate import finite, non_negative, positive

__all__ = ['RESPONSE_KINDS', 'ResponseClass', 'classify_response', 'zero_one_test']

Array = NDArray[np.float64]

RESPONSE_KINDS = ('none', 'periodic', 'quasi-periodic', 'chaotic')
_MIN_SAMPLES_PER_CYCLE = 8
_MIN_CHAOS_CYCLES = 40
_GAP = 3.0  # d_p may exceed the smallest return error by this factor ...
_RESOLUTION = 1e-3  # ... or be below this (an exact repetition)


@dataclass(frozen=True, slots=True, kw_only=True)
class ResponseClass:
    """Classification of a forced response (see the module docstring for every definition).

    ``period_ratio`` 'p:q' (None unless ``kind`` is 'periodic'), ``forcing_periods`` p and
    ``oscillations`` q, ``dominant_oscillations`` h*; ``gain`` |X_y/X_f| and ``phase_rad``
    arg(X_y/X_f) (negative = lag; meaningless when the gain is ≈ 0, e.g. for a 2:1 motion) at
    the forcing wavenumber, over the last whole repetitions of the motion; ``amplitude_m``
    (max - min)/2 over the analysed cycles and ``offset_m`` mean of y - reference over the same
    repetitions as the gain; ``chaos_k`` the 0–1 test's K (not meaningful for periodic motion);
    ``periodicity_error`` d_p at the period found (else the smallest d_p), ``return_errors``
    (d_1, ..., d_max_periods); ``cycles`` M.
    """

    kind: str
    period_ratio: str | None
    forcing_periods: int | None
    oscillations: int | None
    dominant_oscillations: int | None
    gain: float
    phase_rad: float
    amplitude_m: float
    offset_m: float
    chaos_k: float
    periodicity_error: float
    return_errors: tuple[float, ...]
    cycles: int

    def __post_init__(self) -> None:
        if self.kind not in RESPONSE_KINDS:
            raise ParameterError(f'kind must be one of {RESPONSE_KINDS}, got {self.kind!r}')
        periodic = self.kind == 'periodic'
        fields = (self.period_ratio, self.forcing_periods, self.oscillations)
        if periodic != all(field is not None for field in fields):
            raise ParameterError(
                f'period_ratio, forcing_periods and oscillations must be set exactly when kind '
                f'is periodic, got kind {self.kind!r} with {fields!r}'
            )
        non_negative('gain', self.gain)
        finite('phase_rad', self.phase_rad)
        non_negative('amplitude_m', self.amplitude_m)
        finite('offset_m', self.offset_m)

    @property
    def responds(self) -> bool:
        """True unless the response is indistinguishable from zero."""
        return self.kind != 'none'

    @property
    def chaotic(self) -> bool:
        """True if the 0–1 test's K is above the threshold and no period was found."""
        return self.kind == 'chaotic'

    @property
    def label(self) -> str:
        """'p:q' for a periodic response, else the kind ('none', 'quasi-periodic', 'chaotic')."""
        return self.period_ratio if self.period_ratio is not None else self.kind


def zero_one_test(
    phi: ArrayLike, rng: np.random.Generator, *, draws: int = 100, cut_fraction: float = 0.1
) -> float:
    """K of the 0–1 test for chaos (correlation method) of a scalar series φ_j, shape (N,).

    Median over ``draws`` random c ∈ (π/5, 4π/5) of K_c = corr(n, D_c(n)), n = 1..N·cut_fraction,
    with the mean-square displacement D_c of the module docstring (Gottwald & Melbourne 2009,
    eqs. (2.1)–(2.5), (3.1)). A section with no variance returns 0 (it is periodic).
    """
    if not isinstance(rng, np.random.Generator):
        raise ParameterError(f'rng must be a numpy.random.Generator, got {type(rng).__name__}')
    series = np.asarray(phi, dtype=np.float64)
    if series.ndim != 1 or not np.all(np.isfinite(series)):
        raise ParameterError(f'phi must be a finite 1-D series, got shape {series.shape}')
    if isinstance(draws, bool) or not isinstance(draws, int) or draws < 1:
        raise ParameterError(f'draws must be an integer >= 1, got {draws!r}')
    n_cut = int(series.size * positive('cut_fraction', cut_fraction))
    if n_cut < 4 or cut_fraction >= 0.5:
        raise ParameterError(
            f'need N·cut_fraction >= 4 and cut_fraction < 0.5, got N = {series.size}, '
            f'cut_fraction = {cut_fraction!r}'
        )
    if np.ptp(series) <= 1e-12 * max(1.0, float(np.max(np.abs(series)))):
        return 0.0
    c = rng.uniform(math.pi / 5.0, 4.0 * math.pi / 5.0, size=draws)[:, None]
    j = np.arange(1, series.size + 1, dtype=np.float64)[None, :]
    p = np.cumsum(series * np.cos(j * c), axis=1)
    q = np.cumsum(series * np.sin(j * c), axis=1)
    lags = np.arange(1, n_cut + 1)
    msd = np.empty((draws, n_cut))
    for col, n in enumerate(lags):
        msd[:, col] = np.mean((p[:, n:] - p[:, :-n]) ** 2 + (q[:, n:] - q[:, :-n]) ** 2, axis=1)
    oscillatory = np.mean(series) ** 2 * (1.0 - np.cos(lags * c)) / (1.0 - np.cos(c))
    d = msd - oscillatory
    xi = lags - lags.mean()
    dev = d - d.mean(axis=1, keepdims=True)
    norm = np.sqrt(np.sum(xi**2) * np.sum(dev**2, axis=1))
    k = np.where(norm > 0.0, dev @ xi / np.where(norm > 0.0, norm, 1.0), 0.0)
    return float(np.median(k))


def _positive_int(name: str, value: int, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ParameterError(f'{name} must be an integer >= {minimum}, got {value!r}')
    return value


def _fraction(name: str, value: float) -> float:
    if not 0.0 < finite(name, value) < 1.0:
        raise ParameterError(f'{name} must be in (0, 1), got {value!r}')
    return float(value)


def _signal(name: str, value: ArrayLike, size: int | None = None) -> Array:
    array = np.asarray(value, dtype=np.float64)
    if array.ndim != 1:
        raise ParameterError(f'{name} must be one-dimensional, got shape {array.shape}')
    if size is not None and array.size != size:
        raise ParameterError(f'{name} must have {size} samples like response, got {array.size}')
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        raise ParameterError(
            f'{name} must be finite, got {float(array[bad[0]])!r} at sample {bad[0]}'
        )
    return array


def _fit(values: Array, ks: Array) -> complex:
    """X of values ≈ c + Re(X e^{iks}) by least squares."""
    basis = np.column_stack([np.ones(ks.size), np.cos(ks), np.sin(ks)])
    coef, *_ = np.linalg.lstsq(basis, values, rcond=None)
    return complex(coef[1], -coef[2])


def _count_maxima(z: Array, prominence: float) -> int:
    """Local maxima of the periodic signal z per period, with the given relative prominence."""
    span = float(np.ptp(z))
    if span == 0.0:
        return 0
    tiled = np.tile(z, 3)
    peaks, _ = find_peaks(tiled, prominence=prominence * span)
    return int(np.count_nonzero((peaks >= z.size) & (peaks < 2 * z.size)))


def classify_response(
    response: ArrayLike,
    forcing: ArrayLike,
    *,
    spacing_m: float,
    forcing_wavelength_m: float,
    rng: np.random.Generator,
    reference: ArrayLike = 0.0,
    transient_m: float = 0.0,
    max_periods: int = 12,
    tolerance: float = 0.05,
    prominence: float = 0.05,
    relative_floor: float = 0.01,
    absolute_floor_m: float = 1e-6,
    chaos_threshold: float = 0.5,
    chaos_draws: int = 100,
) -> ResponseClass:
    """Classify ``response`` y(s) forced by ``forcing`` f(s) of wavelength λ_f (seed 002's p:q).

    Parameters
    ----------
    response, forcing : array_like, shape (n,)
        y and f [m] sampled every ``spacing_m`` along s from the same s0 (f e.g. the centreline
        for centreline forcing, the left rail for gauge forcing, as in seed 002).
    spacing_m, forcing_wavelength_m : float
        Sample spacing and λ_f [m], > 0, λ_f at least 8 samples.
    rng : numpy.random.Generator
        Draws the c values of the 0–1 test (seeded by the caller).
    reference : float or array_like, shape (n,)
        Reference [m] for ``offset_m`` = mean(y - reference), e.g. the track centreline.
    transient_m : float
        Distance [m] at the start of the record left out (the transient).
    max_periods, tolerance, prominence, relative_floor, absolute_floor_m, chaos_threshold,
    chaos_draws
        p ≤ ``max_periods``; d_p ≤ ``tolerance``; maxima prominence fraction for q; no response
        if A ≤ max(relative_floor |X_f|, absolute_floor_m); chaotic if K > chaos_threshold.

    Returns
    -------
    ResponseClass
        Analysed over the last M = floor((n - 1)·spacing - transient)/λ_f) whole cycles, which
        must be at least 2·max_periods.
    """
    if not isinstance(rng, np.random.Generator):
        raise ParameterError(f'rng must be a numpy.random.Generator, got {type(rng).__name__}')
    y = _signal('response', response)
    f = _signal('forcing', forcing, y.size)
    if np.ndim(reference) == 0:
        ref = np.full(y.shape, finite('reference', float(reference)))  # type: ignore[arg-type]
    else:
        ref = _signal('reference', reference, y.size)
    h = positive('spacing_m', spacing_m)
    wavelength = positive('forcing_wavelength_m', forcing_wavelength_m)
    skip = non_negative('transient_m', transient_m)
    periods = _positive_int('max_periods', max_periods)
    for name, value in (('tolerance', tolerance), ('prominence', prominence)):
        _fraction(name, value)
    _fraction('chaos_threshold', chaos_threshold)
    non_negative('relative_floor', relative_floor)
    non_negative('absolute_floor_m', absolute_floor_m)
    _positive_int('chaos_draws', chaos_draws)
    if wavelength < _MIN_SAMPLES_PER_CYCLE * h:
        raise ParameterError(
            f'forcing_wavelength_m must span at least {_MIN_SAMPLES_PER_CYCLE} samples of '
            f'spacing_m {h!r}, got {wavelength!r}'
        )
    s = h * np.arange(y.size, dtype=np.float64)
    span = s[-1] - skip if y.size > 1 else 0.0
    cycles = math.floor(span / wavelength + 1e-9) if span > 0.0 else 0
    if cycles < 2 * periods:
        raise ParameterError(
            f'record too short: {span:.6g} m after transient_m {skip!r} holds {cycles} forcing '
            f'cycles of {wavelength!r} m, need at least 2·max_periods = {2 * periods}'
        )
    s0 = s[-1] - cycles * wavelength
    per_cycle = max(math.ceil(wavelength / h - 1e-9), _MIN_SAMPLES_PER_CYCLE)
    grid = s0 + wavelength * np.arange(cycles * per_cycle) / per_cycle
    lo = max(int(np.searchsorted(s, s0 - 1e-9 * wavelength)) - 3, 0)
    sections = CubicSpline(s[lo:], y[lo:])(grid).reshape(cycles, per_cycle)
    amplitude = 0.5 * float(np.ptp(y[s > s0 - 1e-9 * wavelength]))
    errors = [
        float(np.sqrt(np.mean((sections[p:] - sections[:-p]) ** 2))) / amplitude
        if amplitude > 0.0
        else 0.0
        for p in range(1, periods + 1)
    ]
    # a small subharmonic (the 2:2 period doubling) must not pass as 1:1: p's error must also
    # be close to the best one (noise makes all multiples of the true period equally good)
    bound = min(tolerance, max(_GAP * min(errors), _RESOLUTION))
    found = next((p for p, error in enumerate(errors, start=1) if error <= bound), None)
    # gain, phase and offset over whole repetitions of the motion (no leakage of a subharmonic)
    used = cycles - cycles % found if found else cycles
    use = s > s[-1] - (used - 1e-9) * wavelength  # one end only: exactly whole cycles
    ks = 2.0 * math.pi * s[use] / wavelength
    x_y, x_f = _fit(y[use], ks), _fit(f[use], ks)
    if abs(x_f) <= 1e-12 * max(1.0, float(np.max(np.abs(f[use])))):
        raise ParameterError(
            f'forcing has no component at forcing_wavelength_m {wavelength!r} over the analysed '
            'cycles'
        )
    ratio = x_y / x_f
    relative = CubicSpline(s[lo:], y[lo:] - ref[lo:])(grid[(cycles - used) * per_cycle :])
    enough = cycles >= _MIN_CHAOS_CYCLES
    phase = int(np.argmax(np.var(sections, axis=0)))
    k_chaos = zero_one_test(sections[:, phase], rng, draws=chaos_draws) if enough else math.nan
    responds = amplitude > max(relative_floor * abs(x_f), absolute_floor_m)
    q: int | None = None
    dominant: int | None = None
    if not responds:
        kind, found = 'none', None
    elif found is None:
        kind = 'chaotic' if enough and k_chaos > chaos_threshold else 'quasi-periodic'
    else:
        kind, repeats = 'periodic', cycles // found
        folded = sections[cycles - repeats * found :].reshape(repeats, -1).mean(axis=0)
        q = max(_count_maxima(folded, prominence), 1)
        dominant = int(np.argmax(np.abs(np.fft.rfft(folded))[1:])) + 1
    return ResponseClass(
        kind=kind,
        period_ratio=None if found is None else f'{found}:{q}',
        forcing_periods=found,
        oscillations=q,
        dominant_oscillations=dominant,
        gain=abs(ratio),
        phase_rad=math.atan2(ratio.imag, ratio.real),
        amplitude_m=amplitude,
        offset_m=float(np.mean(relative)),
        chaos_k=k_chaos,
        periodicity_error=errors[found - 1] if found else min(errors),
        return_errors=tuple(errors),
        cycles=cycles,
    )
