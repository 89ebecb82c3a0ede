"""Wheel rolling on sinusoidally corrugated rail: centre path and acceleration (seed 001, sec. 4).

Geometry (Fig. 15)
------------------
The rail head follows z(x) = a cos(2πx/λ) (crest at x = 0, trough at x = λ/2); its smallest
radius of curvature, at crests and troughs, is ρ = 1/(a k²) with k = 2π/λ. A rigid wheel of
radius r whose centre moves horizontally at constant speed v sits at the upper envelope::

    z_c(x_c) = max_x [ z(x) + √(r² − (x − x_c)²) ]

While r < ρ the wheel touches in one point x and the centre path is the parallel curve of the rail
at distance r: x_c = x − r z'/√(1 + z'²), z_c = z + r/√(1 + z'²), with slope dz_c/dx_c = z'(x)
and curvature::

    d²z_c/dx_c² = z''(x) / (1 − r z''(x)/(1 + z'(x)²)^{3/2})

so the vertical acceleration of the centre is a_z = v² d²z_c/dx_c², at the trough
a_z = v²/(ρ − r) and at the crest −v²/(ρ + r). In the small-wheel limit r ≪ ρ this is the rail's
own −v² a k² cos kx. As r → ρ the acceleration at the trough tends to infinity (seed 001: "wheel
curvature approaching curvature of corrugation"); the contact point then races through the
trough at v/(1 − r z''/(1 + z'²)^{3/2}). For r > ρ the wheel bridges the trough, touches in two
points at once and the centre path has a kink — an acceleration impulse.

Elastic contact
---------------
With a contact spring k_c (viscous damping c_c, damping ratio ζ = c_c/(2√(k_c m))) between the
rigid-wheel path u(t) = z_c(vt) and a wheel of unsprung mass m under the static load P0,
``m z̈ = k_c (u − z) + c_c (u̇ − ż)`` and the contact force is P = P0 + m z̈. Its periodic steady
state is exact per harmonic, Z = H U with H(ω) = (k_c + iωc_c)/(k_c − mω² + iωc_c): the spring
limits the acceleration peaks and adds the contact resonance √(k_c/m) = n 2πv/λ. The linear model
is only valid while P > 0; the result says when contact is lost.
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim_core.rim.errors import (
    CorrugationError,
    RimParameterError,
    check_non_negative,
    check_positive,
)
from sim_core.rim.params import SEED_CONTACT_FORCE_N

__all__ = [
    'DEFAULT_WHEEL_RADIUS_M',
    'ElasticContact',
    'ElasticWheelResponse',
    'SinusoidalCorrugation',
    'WheelCentrePath',
    'elastic_wheel_response',
    'rigid_wheel_acceleration_m_s2',
    'trough_acceleration_m_s2',
    'wheel_centre_path',
]

#: Running radius of a nominal 920 mm railway wheel [m] (not given in seed 001).
DEFAULT_WHEEL_RADIUS_M = 0.46

_SEARCH_POINTS = 801  # samples of the envelope search per centre position
_NEWTON_STEPS = 8


def _readonly(array: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.array(array, dtype=np.float64)
    out.flags.writeable = False
    return out


@dataclass(frozen=True, slots=True, kw_only=True)
class SinusoidalCorrugation:
    """Rail-head corrugation z(x) = a cos(2πx/λ).

    Parameters
    ----------
    wavelength_m : float
        λ > 0 [m]; default 50 mm (short-pitch corrugation; seed 001 gives no value).
    amplitude_m : float
        a > 0 [m]; default 50 µm.
    """

    wavelength_m: float = 0.05
    amplitude_m: float = 50e-6

    def __post_init__(self) -> None:
        check_positive('wavelength_m', self.wavelength_m)
        check_positive('amplitude_m', self.amplitude_m)

    @property
    def wavenumber_1_m(self) -> float:
        """k = 2π/λ [1/m]."""
        return 2.0 * math.pi / self.wavelength_m

    @property
    def min_radius_of_curvature_m(self) -> float:
        """ρ = 1/(a k²) [m], the radius of curvature at the crests and troughs."""
        return 1.0 / (self.amplitude_m * self.wavenumber_1_m**2)

    def height_m(self, x_m: ArrayLike) -> NDArray[np.float64]:
        """z(x) [m]."""
        return self.amplitude_m * np.cos(self.wavenumber_1_m * np.asarray(x_m, dtype=float))

    def slope(self, x_m: ArrayLike) -> NDArray[np.float64]:
        """z'(x) (dimensionless)."""
        k = self.wavenumber_1_m
        return -self.amplitude_m * k * np.sin(k * np.asarray(x_m, dtype=float))

    def second_derivative_1_m(self, x_m: ArrayLike) -> NDArray[np.float64]:
        """z''(x) [1/m]."""
        k = self.wavenumber_1_m
        return -self.amplitude_m * k**2 * np.cos(k * np.asarray(x_m, dtype=float))


@dataclass(frozen=True, slots=True, kw_only=True)
class WheelCentrePath:
    """Path of a rigid wheel's centre over the corrugation (Fig. 15 right).

    Attributes
    ----------
    centre_x_m, centre_z_m : ndarray, shape (n,)
        Centre position [m]; z is measured from the mean rail level.
    contact_x_m : ndarray, shape (n,)
        Horizontal position of the contact point [m].
    curvature_1_m : ndarray, shape (n,)
        d²z_c/dx_c² [1/m] between kinks (exact, from the parallel-curve formula).
    contact_speed_ratio : ndarray, shape (n,)
        dx/dx_c: horizontal speed of the contact point over the centre's speed.
    bridging : bool
        True if r > ρ: the wheel spans the troughs and the path has kinks.
    """

    centre_x_m: NDArray[np.float64]
    centre_z_m: NDArray[np.float64]
    contact_x_m: NDArray[np.float64]
    curvature_1_m: NDArray[np.float64]
    contact_speed_ratio: NDArray[np.float64]
    bridging: bool

    def __post_init__(self) -> None:
        for name in (
            'centre_x_m',
            'centre_z_m',
            'contact_x_m',
            'curvature_1_m',
            'contact_speed_ratio',
        ):
            object.__setattr__(self, name, _readonly(getattr(self, name)))


def _radius(corrugation: SinusoidalCorrugation, wheel_radius_m: float) -> float:
    del corrugation  # every positive radius is admissible; kept for a uniform signature
    return check_positive('wheel_radius_m', wheel_radius_m)


def wheel_centre_path(
    corrugation: SinusoidalCorrugation, wheel_radius_m: float, centre_x_m: ArrayLike
) -> WheelCentrePath:
    """Centre path of a rigid wheel rolling on the corrugation (the upper envelope).

    Parameters
    ----------
    corrugation : SinusoidalCorrugation
        Rail profile.
    wheel_radius_m : float
        Wheel running radius r > 0 [m].
    centre_x_m : array_like, shape (n,)
        Horizontal centre positions [m].

    Returns
    -------
    WheelCentrePath
    """
    r = _radius(corrugation, wheel_radius_m)
    xc = np.atleast_1d(np.asarray(centre_x_m, dtype=np.float64))
    if xc.ndim != 1 or not np.all(np.isfinite(xc)):
        raise RimParameterError(f'centre_x_m must be finite and 1-D, got shape {xc.shape}')
    half_width = min(0.95 * r, corrugation.wavelength_m)
    u = np.linspace(-half_width, half_width, _SEARCH_POINTS)
    height = corrugation.height_m(xc[:, None] + u[None, :]) + np.sqrt(r * r - u * u)[None, :]
    best = u[np.argmax(height, axis=1)]
    for _ in range(_NEWTON_STEPS):
        x = xc + best
        root = np.sqrt(r * r - best * best)
        g = corrugation.slope(x) - best / root
        dg = corrugation.second_derivative_1_m(x) - r * r / root**3
        best = np.clip(best - g / dg, -half_width, half_width)
    x = xc + best
    zc = corrugation.height_m(x) + np.sqrt(r * r - best * best)
    z1 = corrugation.slope(x)
    z2 = corrugation.second_derivative_1_m(x)
    dxc_dx = 1.0 - r * z2 / (1.0 + z1 * z1) ** 1.5
    return WheelCentrePath(
        centre_x_m=xc,
        centre_z_m=zc,
        contact_x_m=x,
        curvature_1_m=z2 / dxc_dx,
        contact_speed_ratio=1.0 / dxc_dx,
        bridging=r > corrugation.min_radius_of_curvature_m,
    )


def rigid_wheel_acceleration_m_s2(path: WheelCentrePath, speed_m_s: float) -> NDArray[np.float64]:
    """Vertical centre acceleration v² d²z_c/dx_c² [m/s²] at constant horizontal speed v.

    Kinks of a bridging path (impulses) are not included; see ``path.bridging``.
    """
    v = check_non_negative('speed_m_s', speed_m_s)
    return _readonly(v * v * path.curvature_1_m)


def trough_acceleration_m_s2(
    corrugation: SinusoidalCorrugation, wheel_radius_m: float, speed_m_s: float
) -> float:
    """Closed form a_z = v²/(ρ − r) at the trough; tends to infinity as r → ρ.

    Raises
    ------
    CorrugationError
        If r >= ρ: the wheel bridges the trough and the acceleration is an impulse.
    """
    r = _radius(corrugation, wheel_radius_m)
    v = check_non_negative('speed_m_s', speed_m_s)
    rho = corrugation.min_radius_of_curvature_m
    if r >= rho:
        raise CorrugationError(
            f'wheel_radius_m must be < the trough radius of curvature {rho:.6g} m for a finite '
            f'acceleration, got {r!r} (the wheel bridges the trough)'
        )
    return v * v / (rho - r)


@dataclass(frozen=True, slots=True, kw_only=True)
class ElasticContact:
    """Linear elastic wheel–rail contact with an unsprung wheel mass.

    Parameters
    ----------
    unsprung_mass_kg : float
        m > 0 [kg]; default 900 kg (half a wheelset).
    contact_stiffness_n_per_m : float
        k_c > 0 [N/m]; default 1.4e9 N/m (Hertzian contact linearised near 100 kN).
    damping_ratio : float
        ζ = c_c/(2√(k_c m)) >= 0; default 0.02.
    static_load_n : float
        P0 >= 0 [N]; default the seed's contact force F = 1.2e5 N.
    """

    unsprung_mass_kg: float = 900.0
    contact_stiffness_n_per_m: float = 1.4e9
    damping_ratio: float = 0.02
    static_load_n: float = SEED_CONTACT_FORCE_N

    def __post_init__(self) -> None:
        check_positive('unsprung_mass_kg', self.unsprung_mass_kg)
        check_positive('contact_stiffness_n_per_m', self.contact_stiffness_n_per_m)
        check_non_negative('damping_ratio', self.damping_ratio)
        check_non_negative('static_load_n', self.static_load_n)

    @property
    def natural_frequency_rad_s(self) -> float:
        """√(k_c/m) [rad/s]."""
        return math.sqrt(self.contact_stiffness_n_per_m / self.unsprung_mass_kg)

    def transfer(self, omega_rad_s: NDArray[np.float64]) -> NDArray[np.complex128]:
        """H(ω) = Z/U = (k_c + iωc_c)/(k_c − mω² + iωc_c)."""
        m = self.unsprung_mass_kg
        k = self.contact_stiffness_n_per_m
        c = 2.0 * self.damping_ratio * math.sqrt(k * m)
        return np.asarray(
            (k + 1j * omega_rad_s * c) / (k - m * omega_rad_s**2 + 1j * omega_rad_s * c)
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class ElasticWheelResponse:
    """Periodic steady state of the elastic wheel over one corrugation wavelength.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
        Time over one period λ/v [s].
    input_m : ndarray, shape (n,)
        Rigid-wheel centre path u(t) [m].
    centre_z_m : ndarray, shape (n,)
        Wheel centre displacement z(t) [m].
    acceleration_m_s2 : ndarray, shape (n,)
        z̈(t) [m/s²].
    contact_force_n : ndarray, shape (n,)
        P(t) = P0 + m z̈ [N].
    loses_contact : bool
        True if P(t) < 0 somewhere (the linear model then no longer applies).
    """

    time_s: NDArray[np.float64]
    input_m: NDArray[np.float64]
    centre_z_m: NDArray[np.float64]
    acceleration_m_s2: NDArray[np.float64]
    contact_force_n: NDArray[np.float64]
    loses_contact: bool

    def __post_init__(self) -> None:
        for name in ('time_s', 'input_m', 'centre_z_m', 'acceleration_m_s2', 'contact_force_n'):
            object.__setattr__(self, name, _readonly(getattr(self, name)))


def elastic_wheel_response(
    corrugation: SinusoidalCorrugation,
    wheel_radius_m: float,
    speed_m_s: float,
    contact: ElasticContact,
    *,
    samples: int = 2048,
) -> ElasticWheelResponse:
    """Steady state of a wheel on an elastic contact spring over the corrugation.

    Parameters
    ----------
    corrugation : SinusoidalCorrugation
        Rail profile.
    wheel_radius_m : float
        Wheel running radius r [m]; the rigid-wheel path of this radius drives the spring.
    speed_m_s : float
        Horizontal speed v > 0 [m/s].
    contact : ElasticContact
        Spring, damper, mass and static load.
    samples : int
        Samples per wavelength, an even number >= 16.

    Returns
    -------
    ElasticWheelResponse
    """
    v = check_positive('speed_m_s', speed_m_s)
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 16 or samples % 2:
        raise CorrugationError(f'samples must be an even integer >= 16, got {samples!r}')
    xc = np.arange(samples, dtype=np.float64) * (corrugation.wavelength_m / samples)
    path = wheel_centre_path(corrugation, wheel_radius_m, xc)
    u = path.centre_z_m
    omega = np.arange(samples // 2 + 1, dtype=np.float64) * (
        2.0 * math.pi * v / corrugation.wavelength_m
    )
    spectrum = contact.transfer(omega) * np.fft.rfft(u)
    z = np.fft.irfft(spectrum, n=samples)
    acc = np.fft.irfft(-(omega**2) * spectrum, n=samples)
    force = contact.static_load_n + contact.unsprung_mass_kg * acc
    return ElasticWheelResponse(
        time_s=xc / v,
        input_m=u,
        centre_z_m=z,
        acceleration_m_s2=acc,
        contact_force_n=force,
        loses_contact=bool(np.min(force) < 0.0),
    )
