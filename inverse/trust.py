"""A truth-free trust flag per window: does the estimate explain the measurement, and does the
vehicle's linear model explain the measurement at all?

Two indicators per window of the record (200 m by default), both from the measurement alone:

1. **Model consistency** (one value per window, shared by every estimator): the mean normalised
   innovation squared of the steady-state Kalman filter on the vehicle's full linearised state
   space (:mod:`inverse.kalman_state_space`). Where the vehicle moves as its linearisation
   says, the NIS is χ²(2) with mean 2; flange contact, wheel unloading, a hunting limit cycle or a
   conicity far from the linearisation's make the one-step predictions wrong and the mean NIS
   grow. No estimator built on a linear model is to be trusted where that model fails.
2. **Explanation of the measurement** (per estimator): the estimated alignment â is passed
   through the vehicle's alignment transfer functions H_y(Ω), H_ψ(Ω) (the same linearisation)
   and compared with the measured lateral displacement and yaw in the D1 band; the residual RMS
   over the measured RMS, the larger of the two channels, is the fraction of the measured motion
   that the estimate leaves unexplained. A naive estimate (the raw wheelset displacement where
   the wheelset does not follow the track) leaves much unexplained; a consistent one little.

3. **Observability** (one value per window, shared): the D1 error RMS that the best linear
   estimator could reach from this measurement, from its posterior error spectrum (one-sided, in
   the wavenumber Ω, a the alignment with prior S_a of the German spectrum, measurement m = H a +
   n with white sensor noise of spectrum N = diag(σ_y², σ_ψ²) Δs/π)::

       S_e(Ω) = S_a / (1 + S_a Hᴴ N⁻¹ H),      e_D1² = ∫_D1 S_e dΩ,

   over the D1 RMS of the estimate in the window, with the prior scaled to that RMS. Where the wheelset barely responds to the
   track (a flat contact, a wavelength the vehicle filters out) e_D1 is as large as the track
   itself and no method can recover it, however well its model fits.

4. **The nonlinear posterior** (where the nonlinear smoother of :mod:`inverse.unscented` ran).
   The posterior is sound in a window where the nonlinear model explains the measurement (the
   smoother's own mean NIS) and is narrow (its spread: the RMS posterior std over the D1 RMS of
   its estimate). The smoother's own estimate is trusted where its posterior is sound; every
   other estimate, where the posterior is sound, by its disagreement with the smoother (the D1
   RMS of the difference over the smoother's D1 RMS), and by indicators 1–3 where it is not. The linear NIS of indicator 1 says only that the
   *linear* model fails, which condemns an estimate that is right for other reasons; the
   nonlinear posterior is the truth-free proxy the estimate is judged against instead.

An estimate is trusted in a window when the indicators are below the thresholds of
:class:`TrustRule`. The thresholds are a choice, set by measurement on runs
whose truth is known (see the rule's docstring) and reported with every report.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from inverse.errors import EstimatorError, require_positive
from inverse.metrics import BANDS, band_pass
from inverse.shaping import GERMAN_LOW_A, german_alignment_psd

__all__ = [
    'TrustRule',
    'nis_windows',
    'optimal_error_spectrum',
    'reference_indicators',
    'unexplained_fraction',
    'unobservable_fraction',
    'window_slices',
]

Array = NDArray[np.float64]


@dataclass(frozen=True, slots=True, kw_only=True)
class TrustRule:
    """Thresholds of the trust flag: mean NIS, unexplained and unobservable fractions per window.

    Set by measurement on five runs of the German-low track (the linear wheelset; the half car on
    the DTU table and on S1002, at full and at 0.2 amplitude): a mean NIS up to 3 (χ²(2)'s mean is
    2; 1.7-2.1 where the linear model holds, 2.1-7.5 where it does not), up to half of the
    measured D1 motion unexplained (0.03-0.45 for estimates that pass, 1-3 for the raw and
    the kinematic estimates under the half car) and a best linear D1 error up to half the
    estimate's D1 RMS (the verdict's NRMSE limit). Checked on other runs by the studies'
    confusion tables (README).

    With the nonlinear smoother as reference (indicator 4): its posterior is sound with a mean
    NIS up to ``max_reference_nis`` and a spread up to ``max_reference_spread``; another
    estimate is then trusted with a D1 difference from it up to ``max_disagreement`` of its D1
    RMS (above the verdict's 0.5: the difference holds the smoother's own error). The
    disagreement and spread limits were set on the 20 runs of ``config/studies/trust_random.yaml``
    (1080 estimator windows, 235 passing, computed offline): 0.6 and 0.7 flag 6.4 % of the
    passing and 91.4 % of the failing windows (without the fall-back to indicators 1–3 where the
    posterior is wide: 8.5 % and 93.0 %; 0.5 and 0.7: 19 % and 95 %; 0.7 and 0.7: 4.7 % and
    88.6 %), against 67 % and 92 % with indicators 1–3 alone. The NIS limit of 8 was set on
    seed 002's sinusoids (the 168 centreline runs of ``config/studies/true_christiansen.yaml``):
    there the smoother's prior, the German spectrum, misdescribes a single-wavelength track, and
    its NIS rises to 3-7 in windows where its estimate passes with a posterior std of 4-7 % of
    its D1 RMS; a model that fails (the wheels on their flanges at 5 m and 4 mm) gives 20 and
    more. On random track the smoother's NIS stays below 2.5, so the limit changes nothing there;
    with 3, 15 % of seed 002's passing windows are flagged, with 8, 11 % (README).
    """

    window_m: float = 200.0
    max_nis_mean: float = 3.0
    max_unexplained: float = 0.5
    max_unobservable: float = 0.5
    max_disagreement: float = 0.6
    max_reference_nis: float = 8.0
    max_reference_spread: float = 0.7

    def __post_init__(self) -> None:
        require_positive(
            self,
            'window_m',
            'max_nis_mean',
            'max_unexplained',
            'max_unobservable',
            'max_disagreement',
            'max_reference_nis',
            'max_reference_spread',
        )

    def trusted(self, nis_mean: float, unexplained: float, unobservable: float) -> bool:
        """The flag for one window's indicators (a NaN indicator is never trusted)."""
        return bool(
            nis_mean <= self.max_nis_mean
            and unexplained <= self.max_unexplained
            and unobservable <= self.max_unobservable
        )

    def trusted_by_reference(
        self,
        disagreement: float,
        nis_mean: float,
        spread: float,
        *,
        is_reference: bool,
        linear_trusted: bool,
    ) -> bool:
        """The flag from indicator 4 (a NaN indicator is never trusted): ``is_reference`` for
        the nonlinear smoother's own estimate, ``linear_trusted`` the flag of indicators 1–3
        (:meth:`trusted`), which decides where the posterior is not sound."""
        sound = nis_mean <= self.max_reference_nis and spread <= self.max_reference_spread
        if is_reference:
            return bool(sound)
        return bool(disagreement <= self.max_disagreement) if sound else linear_trusted

    def describe(self) -> str:
        """The rule in words, for reports."""
        return (
            f"trusted if, per {self.window_m:g} m window where the nonlinear smoother's mean NIS "
            f'is <= {self.max_reference_nis:g} and its posterior std <= '
            f'{self.max_reference_spread:.0%} of its D1 RMS, the estimate differs from its '
            f'estimate by <= {self.max_disagreement:.0%} of that RMS (the smoother itself: always); '
            'where that smoother did not run or its posterior is not so, '
            f'if the mean NIS of the full linear model is <= {self.max_nis_mean:g}, the estimate '
            'leaves <= '
            f'{self.max_unexplained:.0%} of the measured D1 motion unexplained and the best '
            f"linear estimator's D1 error is <= {self.max_unobservable:.0%} of the estimated D1 "
            'RMS'
        )


def window_slices(samples: int, spacing_m: float, window_m: float) -> list[slice]:
    """Consecutive whole windows of ``window_m`` over ``samples`` (the remainder is dropped)."""
    per = round(window_m / spacing_m)
    if per < 64:
        raise EstimatorError(f'a window of {window_m} m holds {per} samples; need at least 64')
    return [slice(k * per, (k + 1) * per) for k in range(samples // per)]


def nis_windows(nis: Array, windows: list[slice]) -> Array:
    """Mean NIS per window (NaN where the window has no finite NIS)."""
    values = np.asarray(nis, dtype=np.float64)
    means = np.full(len(windows), np.nan)
    for i, window in enumerate(windows):
        finite = values[window][np.isfinite(values[window])]
        if finite.size:
            means[i] = float(finite.mean())
    return means


def reference_indicators(
    estimate_m: Array,
    reference_m: Array,
    reference_std_m: Array,
    reference_nis: Array,
    spacing_m: float,
    windows: list[slice],
) -> tuple[Array, Array, Array]:
    """Per window (disagreement, reference mean NIS, reference spread) of indicator 4.

    ``estimate_m`` and the nonlinear smoother's ``reference_m``, ``reference_std_m`` and
    ``reference_nis`` are (n,) on one grid; the disagreement is the D1 RMS of their difference,
    the spread the RMS posterior std, both over the D1 RMS of the reference (inf where it is 0).
    """
    estimate = np.asarray(estimate_m, dtype=np.float64)
    reference = np.asarray(reference_m, dtype=np.float64)
    if estimate.ndim != 1 or not (
        estimate.shape == reference.shape == np.shape(reference_std_m) == np.shape(reference_nis)
    ):
        raise EstimatorError('estimate and the reference arrays must be 1-D of equal length')
    difference = band_pass(estimate - reference, spacing_m, *BANDS['D1'])
    reference_band = band_pass(reference, spacing_m, *BANDS['D1'])
    std = np.asarray(reference_std_m, dtype=np.float64)
    out = np.empty((3, len(windows)))
    for i, window in enumerate(windows):
        scale = float(np.sqrt(np.mean(reference_band[window] ** 2)))
        out[0, i] = np.sqrt(np.mean(difference[window] ** 2)) / scale if scale else np.inf
        out[2, i] = np.sqrt(np.mean(std[window] ** 2)) / scale if scale else np.inf
    out[1] = nis_windows(np.asarray(reference_nis, dtype=np.float64), windows)
    return out[0], out[1], out[2]


def _respond(estimate: Array, H: NDArray[np.complex128], spacing_m: float) -> Array:
    """The vehicle's response to the alignment ``estimate`` through H at the rfft wavenumbers."""
    spectrum = np.fft.rfft(estimate - estimate.mean())
    return np.asarray(np.fft.irfft(spectrum * H, n=estimate.size), dtype=np.float64)


def unexplained_fraction(
    estimate_m: Array,
    lateral_m: Array,
    yaw_rad: Array,
    response: NDArray[np.complex128],
    spacing_m: float,
    windows: list[slice],
    band: tuple[float, float] = BANDS['D1'],
) -> Array:
    """Per window, the D1 residual RMS of the measurement not explained by ``estimate_m``.

    Parameters
    ----------
    estimate_m, lateral_m, yaw_rad : (n,) estimated alignment [m], measured y [m] and ψ [rad]
    response : (n // 2 + 1, 2) [H_y, H_ψ] of the vehicle at ``np.fft.rfftfreq(n, spacing_m)``
        wavenumbers (2π k rad/m)
    windows : slices of :func:`window_slices`
    """
    estimate = np.asarray(estimate_m, dtype=np.float64)
    if not (estimate.shape == np.shape(lateral_m) == np.shape(yaw_rad)) or estimate.ndim != 1:
        raise EstimatorError('estimate, lateral and yaw must be 1-D of equal length')
    if response.shape != (estimate.size // 2 + 1, 2):
        raise EstimatorError(
            f'response must have shape ({estimate.size // 2 + 1}, 2), got {response.shape}'
        )
    fractions = np.zeros(len(windows))
    for channel, measured in enumerate((lateral_m, yaw_rad)):
        measured_band = band_pass(np.asarray(measured, dtype=np.float64), spacing_m, *band)
        explained = band_pass(
            _respond(estimate, response[:, channel], spacing_m), spacing_m, *band
        )
        for i, window in enumerate(windows):
            scale = float(np.sqrt(np.mean(measured_band[window] ** 2)))
            residual = float(np.sqrt(np.mean((measured_band[window] - explained[window]) ** 2)))
            ratio = residual / scale if scale > 0 else np.inf
            fractions[i] = max(fractions[i], ratio)
    return fractions


def optimal_error_spectrum(
    response: NDArray[np.complex128],
    omega_rad_m: Array,
    noise_std: tuple[float, float],
    spacing_m: float,
    band: tuple[float, float] = BANDS['D1'],
    spectrum_a: float = GERMAN_LOW_A,
) -> tuple[Array, Array, float]:
    """(S_a (k,), Hᴴ N⁻¹ H (k,), ΔΩ) on the grid points of ``band``, from [H_y, H_ψ] (n, 2) at
    the uniformly spaced ``omega_rad_m`` (n,): the pieces of the posterior error spectrum."""
    omega = np.asarray(omega_rad_m, dtype=np.float64)
    shortest, longest = band
    inside = (omega >= 2.0 * np.pi / longest) & (omega <= 2.0 * np.pi / shortest)
    if inside.sum() < 2:
        raise EstimatorError(f'the wavenumber grid resolves band {band} with fewer than 2 points')
    prior = german_alignment_psd(omega[inside], spectrum_a)
    noise = np.asarray(noise_std, dtype=np.float64) ** 2 * spacing_m / np.pi
    information = np.sum(np.abs(response[inside]) ** 2 / noise, axis=1)
    return prior, information, float(omega[1] - omega[0])


def unobservable_fraction(
    estimate_m: Array,
    spectrum: tuple[Array, Array, float],
    spacing_m: float,
    windows: list[slice],
) -> Array:
    """Per window, e_D1 / (D1 RMS of the estimate), the prior scaled to that RMS (empirical
    Bayes: S_a → c² S_a with c² the estimate's D1 variance over the prior's), so a track smaller
    or larger than the German-low one is judged at its own amplitude. ``spectrum`` is
    :func:`optimal_error_spectrum`'s; the ratio tends to 1 where the measurement carries no
    information on the track and to 0 where it pins it down."""
    prior, information, step = spectrum
    prior_variance = float(np.sum(prior) * step)
    estimate_band = band_pass(np.asarray(estimate_m, dtype=np.float64), spacing_m, *BANDS['D1'])
    fractions = np.empty(len(windows))
    for i, window in enumerate(windows):
        variance = float(np.mean(estimate_band[window] ** 2))
        if variance <= 0:
            fractions[i] = np.inf
            continue
        scaled = prior * (variance / prior_variance)
        error_variance = float(np.sum(scaled / (1.0 + scaled * information)) * step)
        fractions[i] = np.sqrt(error_variance / variance)
    return fractions
