"""Regularised linear inverse: multi-channel Wiener deconvolution with a linear vehicle model.

At the run's speed v the vehicle maps the track alignment a(s) to the measured wheelset's lateral
displacement and yaw through the transfer functions of wavenumber Ω [rad/m] (distance domain,
ω = vΩ). For the linear wheelset (``sim_core.wheelset.linear``)

    H(Ω) = [H_y, H_ψ] = rows 0, 1 of (iωI - A)⁻¹ B;

any other linear model is given as a :class:`LinearVehicleModel`, an object whose
``alignment_response(v, Ω)`` returns [H_y, H_ψ] — for the half car of seed 002
:class:`sim_core.bogie.half_car_linear.HalfCarResponse`, the half car linearised at its static
equilibrium with the trailing wheelset's delayed input (sim_core/bogie/half_car_linear.py).

With independent white sensor noise of variance σ_c² on channel c and the alignment a stationary
process whose (per-sample normalised) periodogram density is P_a(Ω), the linear minimum-variance
estimate of each Fourier coefficient and its error variance are (Wiener 1949; Kay, Fundamentals
of Statistical Signal Processing I, eq. 12.61 in the frequency domain)

    Â = P_a Σ_c H_c* Y_c/σ_c² / (1 + P_a Σ_c |H_c|²/σ_c²),
    E = P_a / (1 + P_a Σ_c |H_c|²/σ_c²).

The prior P_a is either the German spectrum (``prior='german'``: P_a = π S(Ω)/Δs for the
one-sided S of REFERENCE.md §7, so that Σ_j P_a / N = ∫ S dΩ) or estimated from the data
(``prior='empirical'``, empirical Bayes): the maximum-likelihood deconvolution
Â_ML = Σ_c H_c* Y_c/σ_c² / Σ_c |H_c|²/σ_c² has the noise density N_ML = 1/Σ_c |H_c|²/σ_c²,
so P_a = max(⟨|Â_ML|²⟩/N - N_ML, 0) with ⟨·⟩ a moving average over ``smoothing_bins`` bins. The
empirical prior adapts to sinusoidal tracks, which any fixed spectrum misrepresents.

Ends and padding: the linear trend of y_w and the mean of ψ are removed (the trend is returned
divided by the static gain H_y(0), wavelengths longer than the record being passed with it); the
remainders are extended at both ends by ``pad_m`` of odd reflection (as ``inverse.fir``) faded
to zero by a half-cosine, then zero-padded to a fast FFT length, so the circular convolution of
the FFT wraps only across the faded pads. The estimate is band limited like the kinematic
estimator, by the frequency response of the same Kaiser low-pass (wavelengths ≥
``pass_wavelength_m``). Gauge does not enter the linear model: it is not observable (NaN).

The posterior standard deviation is the stationary one, √(mean_j |L_j|² E_j) over the FFT grid
(L the band limit), the error with respect to the band-limited truth; it does not grow toward
the ends of the record, where the estimate is less reliable over about one pad length.
"""

import math
from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.fft import irfft, next_fast_len, rfft, rfftfreq

from inverse.errors import EstimatorError, require_positive
from inverse.fir import LowPassDesign, apply_centred
from inverse.shaping import GERMAN_LOW_A, german_alignment_psd
from sim_core.sensor import AxleSensor
from sim_core.wheelset.linear import LinearWheelset

__all__ = [
    'NOISE_FLOOR_M',
    'NOISE_FLOOR_RAD',
    'LinearVehicleModel',
    'WienerParams',
    'WienerResult',
    'deconvolve',
    'modelled_noise',
    'transfer_functions',
    'vehicle_response',
    'wiener_batch',
]

#: A perfect sensor is modelled as one with this noise [m], [rad] (keeps the inverse finite).
NOISE_FLOOR_M = 1e-6
NOISE_FLOOR_RAD = 1e-7


def modelled_noise(sensor: AxleSensor) -> tuple[float, float]:
    """(σ_y [m], σ_ψ [rad]) the estimators model: the sensor's white noise, raised to the floors."""
    return (
        max(sensor.lateral_noise_std_m, NOISE_FLOOR_M),
        max(sensor.yaw_noise_std_rad, NOISE_FLOOR_RAD),
    )


Prior = Literal['empirical', 'german']


@runtime_checkable
class LinearVehicleModel(Protocol):
    """A linear vehicle model by its transfer functions from alignment to (y_w, ψ)."""

    def alignment_response(
        self, speed_m_s: float, omega_rad_m: ArrayLike
    ) -> NDArray[np.complex128]:
        """[H_y, H_ψ] (n_Ω, 2) at wavenumbers Ω [rad/m]; H_ψ in rad/m."""
        ...


@dataclass(frozen=True, slots=True, kw_only=True)
class WienerParams:
    """The Wiener estimator's model of the run: vehicle, speed, grid, sensor noise and prior.

    ``vehicle`` is a :class:`~sim_core.wheelset.linear.LinearWheelset` or any
    :class:`LinearVehicleModel`.
    """

    vehicle: LinearWheelset | LinearVehicleModel
    speed_m_s: float
    spacing_m: float
    lateral_noise_std_m: float
    yaw_noise_std_rad: float
    prior: Prior = 'empirical'
    spectrum_a: float = GERMAN_LOW_A
    smoothing_bins: int = 9
    pad_m: float = 100.0
    pass_wavelength_m: float = 3.0
    stop_wavelength_m: float = 2.0

    def __post_init__(self) -> None:
        if not isinstance(self.vehicle, (LinearWheelset, LinearVehicleModel)):
            raise EstimatorError(
                f'vehicle must be a LinearWheelset or have alignment_response(speed_m_s, '
                f'omega_rad_m), got {self.vehicle!r}'
            )
        require_positive(
            self,
            'speed_m_s',
            'spacing_m',
            'lateral_noise_std_m',
            'yaw_noise_std_rad',
            'spectrum_a',
            'pad_m',
        )
        if self.prior not in ('empirical', 'german'):
            raise EstimatorError(f"prior must be 'empirical' or 'german', got {self.prior!r}")
        if not (isinstance(self.smoothing_bins, int) and self.smoothing_bins >= 1):
            raise EstimatorError(
                f'smoothing_bins must be an integer >= 1, got {self.smoothing_bins!r}'
            )
        self.design()

    @classmethod
    def from_parts(
        cls,
        *,
        vehicle: LinearWheelset | LinearVehicleModel,
        speed_m_s: float,
        spacing_m: float,
        sensor: AxleSensor,
        prior: Prior = 'empirical',
        pass_wavelength_m: float = 3.0,
        stop_wavelength_m: float = 2.0,
    ) -> 'WienerParams':
        """Parameters from the scenario's pieces; noise below the floors is raised to them."""
        lateral_noise_std_m, yaw_noise_std_rad = modelled_noise(sensor)
        return cls(
            vehicle=vehicle,
            speed_m_s=speed_m_s,
            spacing_m=spacing_m,
            lateral_noise_std_m=lateral_noise_std_m,
            yaw_noise_std_rad=yaw_noise_std_rad,
            prior=prior,
            pass_wavelength_m=pass_wavelength_m,
            stop_wavelength_m=stop_wavelength_m,
        )

    def design(self) -> LowPassDesign:
        """The band-limiting low-pass (the kinematic estimator's)."""
        return LowPassDesign(
            spacing_m=self.spacing_m,
            pass_wavelength_m=self.pass_wavelength_m,
            stop_wavelength_m=self.stop_wavelength_m,
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class WienerResult:
    """Alignment estimate and its posterior standard deviation [m], each (n,)."""

    alignment_m: NDArray[np.float64]
    alignment_std_m: NDArray[np.float64]
    gauge_m: NDArray[np.float64]


def transfer_functions(
    vehicle: LinearWheelset, speed_m_s: float, omega_rad_m: ArrayLike
) -> NDArray[np.complex128]:
    """H_y, H_ψ from alignment to wheelset displacement and yaw, shape (n_Ω, 2).

    Rows 0 and 1 of (i v Ω I - A)⁻¹ B at each wavenumber Ω [rad/m]; H_ψ in rad/m.
    """
    A, B = vehicle.state_matrices(speed_m_s)
    omega = speed_m_s * np.asarray(omega_rad_m, dtype=np.float64).reshape(-1)
    M = 1j * omega[:, None, None] * np.eye(4) - A
    X = np.linalg.solve(M, np.broadcast_to(B.astype(np.complex128), (omega.size, 4))[..., None])
    return np.asarray(X[:, :2, 0], dtype=np.complex128)


def vehicle_response(
    vehicle: LinearWheelset | LinearVehicleModel, speed_m_s: float, omega_rad_m: ArrayLike
) -> NDArray[np.complex128]:
    """[H_y, H_ψ] (n_Ω, 2) of either kind of vehicle model (:func:`transfer_functions` for the
    linear wheelset, ``alignment_response`` otherwise)."""
    if isinstance(vehicle, LinearWheelset):
        return transfer_functions(vehicle, speed_m_s, omega_rad_m)
    H = np.asarray(vehicle.alignment_response(speed_m_s, omega_rad_m), dtype=np.complex128)
    size = np.asarray(omega_rad_m).size
    if H.shape != (size, 2) or not np.all(np.isfinite(H)):
        raise EstimatorError(
            f'alignment_response must return finite values of shape ({size}, 2), got {H.shape}'
        )
    return H


def _band_limit(design: LowPassDesign, omega_rad_m: NDArray[np.float64]) -> NDArray[np.float64]:
    """Zero-phase frequency response L(Ω) = h_0 + 2 Σ_n h_n cos(Ω n Δs) of the low-pass."""
    h, _ = design.kernels()
    M = (h.size - 1) // 2
    n = np.arange(1, M + 1)
    response = h[M] + 2.0 * np.cos(np.outer(omega_rad_m, n * design.spacing_m)) @ h[M + 1 :]
    return np.asarray(response, dtype=np.float64)


def _extend(x: NDArray[np.float64], pad: int, size: int) -> NDArray[np.float64]:
    """Odd reflection of ``pad`` samples at each end, faded to zero, zero-filled to ``size``."""
    head = 2.0 * x[0] - x[pad:0:-1]
    tail = 2.0 * x[-1] - x[-2 : -pad - 2 : -1]
    fade = 0.5 * (1.0 - np.cos(math.pi * np.arange(1, pad + 1) / (pad + 1)))
    out = np.zeros(size)
    out[:pad] = head * fade
    out[pad : pad + x.size] = x
    out[pad + x.size : 2 * pad + x.size] = tail * fade[::-1]
    return out


def deconvolve(params: WienerParams, lateral_m: ArrayLike, yaw_rad: ArrayLike) -> WienerResult:
    """Wiener estimate of the alignment from measured y_w [m] and ψ [rad], each (n,).

    See the module docstring for the equations, the prior and the end handling.
    """
    y = np.asarray(lateral_m, dtype=np.float64)
    psi = np.asarray(yaw_rad, dtype=np.float64)
    if y.ndim != 1 or y.shape != psi.shape:
        raise EstimatorError(
            f'lateral_m and yaw_rad must be 1-D of equal length, got {y.shape} and {psi.shape}'
        )
    if y.size < 64:
        raise EstimatorError(f'need at least 64 samples, got {y.size}')
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(psi))):
        raise EstimatorError('lateral_m and yaw_rad must be finite (bridge gaps first)')
    n, ds = y.size, params.spacing_m
    s = ds * np.arange(n)
    slope, intercept = np.polyfit(s, y, 1)
    trend = slope * s + intercept
    pad = min(n - 1, max(1, round(params.pad_m / ds)))
    size = next_fast_len(n + 2 * pad, real=True)
    Y = np.stack([rfft(_extend(y - trend, pad, size)), rfft(_extend(psi - psi.mean(), pad, size))])
    omega = 2.0 * math.pi * rfftfreq(size, d=ds)
    H = vehicle_response(params.vehicle, params.speed_m_s, omega).T  # (2, n_Ω)
    inv_var = np.array([params.lateral_noise_std_m**-2, params.yaw_noise_std_rad**-2])[:, None]
    information = np.sum(np.abs(H) ** 2 * inv_var, axis=0)  # Σ_c |H_c|²/σ_c²
    matched = np.sum(np.conj(H) * Y * inv_var, axis=0)  # Σ_c H_c* Y_c/σ_c²
    if params.prior == 'german':
        P_a = math.pi * german_alignment_psd(omega, params.spectrum_a) / ds
    else:
        fade = 0.5 * (1.0 - np.cos(math.pi * np.arange(1, pad + 1) / (pad + 1)))
        n_eff = n + 2.0 * float(np.sum(fade**2))  # samples' worth of energy in the extension
        periodogram = np.abs(matched / information) ** 2 / n_eff
        window = np.ones(params.smoothing_bins) / params.smoothing_bins
        smooth = np.convolve(periodogram, window, mode='same')
        P_a = np.maximum(smooth - 1.0 / information, 0.0)
    shrink = 1.0 + P_a * information
    L = _band_limit(params.design(), omega)
    estimate = irfft(L * P_a * matched / shrink, n=size)[pad : pad + n]
    error = (L**2 * P_a / shrink).astype(np.float64)
    # mean over the full two-sided grid from the one-sided rfft bins
    weights = np.full(omega.size, 2.0)
    weights[0] = 1.0
    if size % 2 == 0:
        weights[-1] = 1.0
    variance = float(np.sum(weights * error) / size)
    gain0 = float(vehicle_response(params.vehicle, params.speed_m_s, [0.0])[0, 0].real)
    return WienerResult(
        alignment_m=np.asarray(estimate + trend / gain0, dtype=np.float64),
        alignment_std_m=np.full(n, math.sqrt(variance)),
        gauge_m=np.full(n, math.nan),
    )


def wiener_batch(
    params: WienerParams,
    lateral_m: NDArray[np.float64],
    yaw_rad: NDArray[np.float64],
    vertical_m: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Alignment, level and alignment standard deviation [m], each (n,), on the sample grid.

    The level is the band-limited axle vertical displacement, as in ``inverse.kinematic``.
    """
    result = deconvolve(params, lateral_m, yaw_rad)
    h, _ = params.design().kernels()
    return result.alignment_m, apply_centred(h, vertical_m), result.alignment_std_m
