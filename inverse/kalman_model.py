"""The Kalman filter's model parameters, and the sensor's drift as bias random walks.

The filter of ``inverse.kalman`` measures

    ỹ = y + b_y + v_y,      ψ̃ = ψ + b_ψ + v_ψ,      v ~ N(0, diag(σ_y², σ_ψ²)),

with the sensor biases b_y (``estimate_lateral_bias``) and b_ψ (``estimate_yaw_bias``) random
walks in distance, db/ds = q_b w_b, b(0) ~ N(0, σ_b0²). The sensor of ``sim_core.sensor`` has,
on each channel, a constant bias c, a random walk of intensity q [unit/√s] and a first-order
Gauss–Markov drift of std σ and correlation time τ, all in time. At speed v, t = s/v, their sum
has the two-sided wavenumber PSD (Ω [rad/m]; the random walk's as the limit of its increments)

    S(Ω) = (1/2π) [q²/(v Ω²) + 2σ² L/(1 + Ω² L²)],      L = v τ,

and for Ω L ≫ 1 (wavelengths shorter than 2π v τ, about 1 km for τ = 5 s at 30 m/s) both terms
are a random walk in distance, S ≈ q_b²/(2π Ω²) with

    q_b² = q_0² + (q² + 2σ²/τ)/v,      σ_b0² = σ_0² + σ²,                       (1)

q_0 and σ_0 the model's own floors (``*_walk_*`` and ``*_std_*`` defaults: a slowly wandering,
unknown constant bias). :meth:`KalmanParams.from_parts` sets the walks from (1), so the filter
knows how much of the low-wavenumber content of ỹ and ψ̃ may be drift. The random walk
over-states the Gauss–Markov part only at wavelengths > 2π v τ, far outside the 3–70 m bands.

Why the states help. A real alignment change moves the wheelset laterally *and* yaws it: at
wavelengths well above the kinematic one, y' ≈ ψ and ψ' ∝ -(y - a) (Klingel). A drift of ỹ comes
without the matching yaw, so the wheelset model tells it from track wherever the yaw channel
resolves the slope, i.e. across the 3–70 m bands for realistic sensors; unmodelled, the filter
must explain it as alignment and passes the drift's in-band content through. Only at very long
wavelengths (ψ below its noise and drift) do b_y and the alignment become indistinguishable;
there the filter splits ỹ by the prior spectra (the German shaping filter against q_b²/Ω²) and
the posterior variance of the alignment grows to the prior's long-wavelength variance, which is
conservative on a track without that content. An unmodelled yaw drift is read as yaw from the
track (ψ' ∝ y - a); b_ψ's walk from (1) absorbs it.
"""

import math
from dataclasses import dataclass

from inverse.errors import EstimatorError, require_positive
from inverse.shaping import GERMAN_LOW_A
from inverse.wiener import modelled_noise
from sim_core.sensor import AxleSensor
from sim_core.wheelset.linear import LinearWheelset

__all__ = ['KalmanParams', 'SensorBiasWalks', 'drift_walk']

#: The model's floors q_0 [unit/√m] and σ_0 of eq. (1), the defaults of the bias fields.
YAW_BIAS_WALK_FLOOR = 1e-7
YAW_BIAS_STD_FLOOR = 1e-3
LATERAL_BIAS_WALK_FLOOR = 1e-7
LATERAL_BIAS_STD_FLOOR = 1e-2


def drift_walk(
    speed_m_s: float, walk_per_sqrt_s: float, drift_std: float, drift_time_s: float
) -> float:
    """Random-walk intensity in distance (q² + 2σ²/τ)/v [unit²/m] of eq. (1), without the floor."""
    return (walk_per_sqrt_s**2 + 2.0 * drift_std**2 / drift_time_s) / speed_m_s


@dataclass(frozen=True, slots=True, kw_only=True)
class SensorBiasWalks:
    """The bias random walks q_b and priors σ_b0 of eq. (1) for the yaw and lateral channels."""

    yaw_walk_rad_per_sqrt_m: float
    yaw_std_rad: float
    lateral_walk_m_per_sqrt_m: float
    lateral_std_m: float
    lateral_drifts: bool  # the sensor's lateral channel drifts (worth a lateral bias state)

    @classmethod
    def from_sensor(
        cls, sensor: AxleSensor, speed_m_s: float, *, sensor_drift: bool = True
    ) -> 'SensorBiasWalks':
        """Eq. (1) from the sensor's drift at ``speed_m_s``; the floors only without drift."""
        yaw_walk, yaw_std = YAW_BIAS_WALK_FLOOR, YAW_BIAS_STD_FLOOR
        lateral_walk, lateral_std = LATERAL_BIAS_WALK_FLOOR, LATERAL_BIAS_STD_FLOOR
        if sensor_drift and speed_m_s > 0:
            yaw_walk = math.sqrt(
                yaw_walk**2
                + drift_walk(
                    speed_m_s,
                    sensor.yaw_drift_rad_per_sqrt_s,
                    sensor.yaw_drift_std_rad,
                    sensor.yaw_drift_time_s,
                )
            )
            yaw_std = math.hypot(yaw_std, sensor.yaw_drift_std_rad)
            lateral_walk = math.sqrt(
                lateral_walk**2
                + drift_walk(
                    speed_m_s,
                    sensor.lateral_drift_m_per_sqrt_s,
                    sensor.lateral_drift_std_m,
                    sensor.lateral_drift_time_s,
                )
            )
            lateral_std = math.hypot(lateral_std, sensor.lateral_drift_std_m)
        return cls(
            yaw_walk_rad_per_sqrt_m=yaw_walk,
            yaw_std_rad=yaw_std,
            lateral_walk_m_per_sqrt_m=lateral_walk,
            lateral_std_m=lateral_std,
            lateral_drifts=sensor.lateral_drift_m_per_sqrt_s > 0 or sensor.lateral_drift_std_m > 0,
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class KalmanParams:
    """The filter's model: vehicle (its conicity the initial guess), grid, noise, priors, lag.

    State order: [y, ψ, y', ψ', a, a'] then, when estimated, b_ψ, b_y and γ (see the indices).
    """

    vehicle: LinearWheelset
    speed_m_s: float
    spacing_m: float
    lateral_noise_std_m: float
    yaw_noise_std_rad: float
    spectrum_a: float = GERMAN_LOW_A
    model_noise_per_sqrt_m: float = 1e-5
    estimate_yaw_bias: bool = True
    yaw_bias_std_rad: float = YAW_BIAS_STD_FLOOR
    yaw_bias_walk_rad_per_sqrt_m: float = YAW_BIAS_WALK_FLOOR
    estimate_lateral_bias: bool = False
    lateral_bias_std_m: float = LATERAL_BIAS_STD_FLOOR
    lateral_bias_walk_m_per_sqrt_m: float = LATERAL_BIAS_WALK_FLOOR
    estimate_conicity: bool = True
    conicity_std: float = 0.05
    conicity_walk_per_sqrt_m: float = 1e-4
    conicity_min: float = 0.02
    conicity_max: float = 0.6
    conicity_step: float = 0.01
    lag_samples: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.vehicle, LinearWheelset):
            raise EstimatorError(f'vehicle must be a LinearWheelset, got {self.vehicle!r}')
        require_positive(
            self,
            'speed_m_s',
            'spacing_m',
            'lateral_noise_std_m',
            'yaw_noise_std_rad',
            'spectrum_a',
            'model_noise_per_sqrt_m',
            'yaw_bias_std_rad',
            'yaw_bias_walk_rad_per_sqrt_m',
            'lateral_bias_std_m',
            'lateral_bias_walk_m_per_sqrt_m',
            'conicity_std',
            'conicity_walk_per_sqrt_m',
            'conicity_min',
            'conicity_step',
        )
        if not self.conicity_min <= self.vehicle.conicity <= self.conicity_max:
            raise EstimatorError(
                f'vehicle.conicity must lie in [conicity_min, conicity_max] = '
                f'[{self.conicity_min}, {self.conicity_max}], got {self.vehicle.conicity!r}'
            )
        if isinstance(self.lag_samples, bool) or not isinstance(self.lag_samples, int):
            raise EstimatorError(f'lag_samples must be an integer, got {self.lag_samples!r}')
        if self.lag_samples < 0:
            raise EstimatorError(f'lag_samples must be >= 0, got {self.lag_samples!r}')

    @classmethod
    def from_parts(
        cls,
        *,
        vehicle: LinearWheelset,
        speed_m_s: float,
        spacing_m: float,
        sensor: AxleSensor,
        estimate_conicity: bool = True,
        estimate_yaw_bias: bool = True,
        estimate_lateral_bias: bool | None = None,
        sensor_drift: bool = True,
        lag_samples: int = 0,
        spectrum_a: float = GERMAN_LOW_A,
    ) -> 'KalmanParams':
        """Parameters from the scenario's pieces; noise below the floors is raised to them.

        With ``sensor_drift`` the bias walks and priors follow eq. (1) from the sensor's drift,
        and the lateral bias is estimated when ``estimate_lateral_bias`` is None and the sensor
        drifts laterally; without it the filter ignores drift (the model's floors only).
        """
        walks = SensorBiasWalks.from_sensor(sensor, speed_m_s, sensor_drift=sensor_drift)
        yaw_walk, yaw_std = walks.yaw_walk_rad_per_sqrt_m, walks.yaw_std_rad
        lateral_walk, lateral_std = walks.lateral_walk_m_per_sqrt_m, walks.lateral_std_m
        lateral_drifts = walks.lateral_drifts
        if estimate_lateral_bias is None:
            estimate_lateral_bias = sensor_drift and lateral_drifts
        lateral_noise_std_m, yaw_noise_std_rad = modelled_noise(sensor)
        return cls(
            vehicle=vehicle,
            speed_m_s=speed_m_s,
            spacing_m=spacing_m,
            lateral_noise_std_m=lateral_noise_std_m,
            yaw_noise_std_rad=yaw_noise_std_rad,
            estimate_conicity=estimate_conicity,
            estimate_yaw_bias=estimate_yaw_bias,
            yaw_bias_std_rad=yaw_std,
            yaw_bias_walk_rad_per_sqrt_m=yaw_walk,
            estimate_lateral_bias=estimate_lateral_bias,
            lateral_bias_std_m=lateral_std,
            lateral_bias_walk_m_per_sqrt_m=lateral_walk,
            lag_samples=lag_samples,
            spectrum_a=spectrum_a,
        )

    @property
    def dim(self) -> int:
        """Dimension of the state z: 6, plus one for each of b_ψ, b_y and γ when estimated."""
        return (
            6
            + int(self.estimate_yaw_bias)
            + int(self.estimate_lateral_bias)
            + int(self.estimate_conicity)
        )

    @property
    def yaw_bias_index(self) -> int | None:
        """Index of b_ψ in z (6), None when the yaw bias is not estimated."""
        return 6 if self.estimate_yaw_bias else None

    @property
    def lateral_bias_index(self) -> int | None:
        """Index of b_y in z (after b_ψ), None when the lateral bias is not estimated."""
        return 6 + int(self.estimate_yaw_bias) if self.estimate_lateral_bias else None

    @property
    def conicity_index(self) -> int | None:
        """Index of γ in z (the last), None when the conicity is fixed."""
        return self.dim - 1 if self.estimate_conicity else None

    @property
    def delay_m(self) -> float:
        """Distance by which the streaming estimate trails the measurement [m]."""
        return self.lag_samples * self.spacing_m
