"""Sensor model of the instrumented axle: white noise, bias and drift, and the odometry error.

Displacement and yaw. The absolute lateral displacement y and yaw ψ of an instrumented axle
come from inertial sensors: double-integrated lateral acceleration and an integrated gyro,
fused with a high-pass or complementary filter that keeps the error bounded. What is left at
long wavelengths is modelled by the two standard terms of an inertial error budget (IEEE Std
952-1997, annex C; Groves, Principles of GNSS, Inertial and Multisensor Integrated Navigation
Systems, 2nd ed., 2013, §4.4.3 and §14.2.6): with t_k = k T the sample times,

    ỹ_k = y_k + b_y + r_y(t_k) + g_y(t_k) + σ_y n_k,      (the same for ψ with its own terms)

- b_y the constant bias (``lateral_bias_m``), n_k unit white noise (``lateral_noise_std_m``);
- r_y a random walk (``lateral_drift_m_per_sqrt_s`` = q): dr/dt = q w(t), r(0) = 0, so that
  Var r(t) = q² t; exactly sampled as r_k = r_{k-1} + q √T n'_k;
- g_y a first-order Gauss–Markov process, the bias instability (``lateral_drift_std_m`` = σ,
  ``lateral_drift_time_s`` = τ): dg/dt = -g/τ + √(2σ²/τ) w(t), stationary from t = 0, so that
  E g(t) g(t + Δ) = σ² exp(-|Δ|/τ); exactly sampled as g_k = φ g_{k-1} + σ √(1 - φ²) n''_k with
  φ = exp(-T/τ) and g_0 ~ N(0, σ²).

At speed v these are processes in distance too: a random walk of intensity q in time has
intensity q/√v per √m, and the Gauss–Markov correlation length is v τ. Both have one-sided
wavenumber PSDs falling as Ω⁻² above 1/(v τ) — most of their power lies at wavelengths far
longer than the 3–70 m of the alignment bands, which is what a well-modelled estimator
exploits. Rates (ẏ, ψ̇) carry their own white noise only.

Odometry. The distance the vehicle reports integrates the wheel's rotation with a nominal
radius; a worn wheel, slip and slide scale it. With s_k the true distance,

    s̃_k = (1 + ε) s_k + Σ_{j=1..k} δε_{j-1} (s_j - s_{j-1}) + σ_s m_k,      ṽ_k = (1 + ε + δε_k) v_k,

ε the constant scale error (``odometry_scale_error``), δε a Gauss–Markov process in distance
(``odometry_scale_drift_std``, ``odometry_scale_drift_length_m``, sampled like g above with
φ = exp(-Δs/L)) whose integral is the slowly varying error, and m_k unit white noise of the
reading (``odometry_noise_std_m``: encoder quantisation). s̃ must stay strictly increasing, so
|ε| <= 0.05 and δε's std <= 0.01 are enforced (worn wheels give |ε| < 1 %, slip a few %),
δε is clipped at ±6 std (the scale factor 1 + ε + δε stays >= 0.89), and the reading noise must
not exceed 1/100 of the sample spacing (:meth:`AxleSensor.odometry` refuses it otherwise).

Extra sensors (opt-in, as in-service systems carry them): a gyro on the bogie frame of the
instrumented axle (``frame_yaw_rate``: the frame's yaw rate ψ̇_f [rad/s]) and an accelerometer on
its axle box (``axlebox_lateral_acceleration``: the wheelset's lateral acceleration ÿ [m/s²]),
each true value plus white noise of its own standard deviation. Their noise is the stream
``[seed, 3]``, so enabling them leaves every other error unchanged.

Each error term has its own random stream derived from ``seed`` (white noise: ``seed``; drift:
``[seed, 1]``; odometry: ``[seed, 2]``; extra sensors: ``[seed, 3]``), so adding drift leaves the
white noise unchanged.
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import lfilter

from sim_core.errors import ParameterError, SimulationError
from sim_core.validate import finite, non_negative, positive

__all__ = ['EXTRA_SENSORS', 'AxleSensor', 'gauss_markov', 'random_walk']

#: Largest accepted |odometry_scale_error| and odometry_scale_drift_std (see the module docstring).
MAX_SCALE_ERROR = 0.05
MAX_SCALE_DRIFT_STD = 0.01
#: δε is clipped at this many standard deviations so that s̃ stays increasing.
_CLIP_STD = 6.0
#: The odometry reading noise may be at most this fraction of the sample spacing.
_NOISE_PER_SPACING = 0.01
#: The extra sensors, in the order of a record's extra columns: the bogie frame's yaw rate
#: [rad/s] and the measuring wheelset's lateral acceleration [m/s²].
EXTRA_SENSORS = ('frame_yaw_rate', 'axlebox_lateral_acceleration')


def random_walk(
    normals: NDArray[np.float64], step: float, intensity: float
) -> NDArray[np.float64]:
    """Samples r_k of dr = q dW from r_0 = 0 at spacing h: r_k = r_{k-1} + q √h n_k.

    ``normals`` (..., n) unit normal draws along the last axis (the first is unused);
    Var r_k = q² k h exactly. Returns the shape of ``normals``.
    """
    increments = intensity * math.sqrt(step) * np.asarray(normals, dtype=np.float64)
    increments[..., 0] = 0.0
    return np.asarray(np.cumsum(increments, axis=-1), dtype=np.float64)


def gauss_markov(
    normals: NDArray[np.float64], step: float, std: float, correlation: float
) -> NDArray[np.float64]:
    """Stationary first-order Gauss–Markov samples g_k at spacing h, exact discretisation.

    g_0 = σ n_0, g_k = φ g_{k-1} + σ √(1 - φ²) n_k with φ = exp(-h/τ), along the last axis of
    ``normals`` (..., n): Var g_k = σ² and E g_k g_{k+m} = σ² φ^m (τ the correlation time or
    length, in the unit of h). Returns the shape of ``normals``.
    """
    phi = math.exp(-step / correlation)
    n = np.asarray(normals, dtype=np.float64)
    u = std * math.sqrt(1.0 - phi * phi) * n
    u[..., 0] = std * n[..., 0]
    return np.asarray(lfilter([1.0], [1.0, -phi], u, axis=-1), dtype=np.float64)


@dataclass(frozen=True, slots=True, kw_only=True)
class AxleSensor:
    """Absolute (inertial) wheelset lateral displacement and yaw sensor, and the odometry.

    Zero everywhere is a perfect sensor; the error model and its equations are in the module
    docstring. Drift intensities are per √s (time), odometry drift lengths in metres.
    """

    lateral_noise_std_m: float = 0.0
    yaw_noise_std_rad: float = 0.0
    lateral_rate_noise_std_m_s: float = 0.0
    yaw_rate_noise_std_rad_s: float = 0.0
    lateral_bias_m: float = 0.0
    yaw_bias_rad: float = 0.0
    vertical_noise_std_m: float = 0.0
    lateral_drift_m_per_sqrt_s: float = 0.0
    lateral_drift_std_m: float = 0.0
    lateral_drift_time_s: float = 10.0
    yaw_drift_rad_per_sqrt_s: float = 0.0
    yaw_drift_std_rad: float = 0.0
    yaw_drift_time_s: float = 10.0
    odometry_scale_error: float = 0.0
    odometry_scale_drift_std: float = 0.0
    odometry_scale_drift_length_m: float = 200.0
    odometry_noise_std_m: float = 0.0
    frame_yaw_rate: bool = False
    frame_yaw_rate_noise_std_rad_s: float = 0.0
    axlebox_lateral_acceleration: bool = False
    axlebox_lateral_acceleration_noise_std_m_s2: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in (
            'lateral_noise_std_m',
            'yaw_noise_std_rad',
            'lateral_rate_noise_std_m_s',
            'yaw_rate_noise_std_rad_s',
            'vertical_noise_std_m',
            'lateral_drift_m_per_sqrt_s',
            'lateral_drift_std_m',
            'yaw_drift_rad_per_sqrt_s',
            'yaw_drift_std_rad',
            'odometry_scale_drift_std',
            'odometry_noise_std_m',
            'frame_yaw_rate_noise_std_rad_s',
            'axlebox_lateral_acceleration_noise_std_m_s2',
        ):
            non_negative(name, getattr(self, name))
        finite('lateral_bias_m', self.lateral_bias_m)
        finite('yaw_bias_rad', self.yaw_bias_rad)
        positive('lateral_drift_time_s', self.lateral_drift_time_s)
        positive('yaw_drift_time_s', self.yaw_drift_time_s)
        positive('odometry_scale_drift_length_m', self.odometry_scale_drift_length_m)
        if abs(finite('odometry_scale_error', self.odometry_scale_error)) > MAX_SCALE_ERROR:
            raise ParameterError(
                f'odometry_scale_error must lie in [-{MAX_SCALE_ERROR}, {MAX_SCALE_ERROR}] '
                f'(a small fraction; s must stay increasing), got {self.odometry_scale_error!r}'
            )
        if self.odometry_scale_drift_std > MAX_SCALE_DRIFT_STD:
            raise ParameterError(
                f'odometry_scale_drift_std must be <= {MAX_SCALE_DRIFT_STD}, '
                f'got {self.odometry_scale_drift_std!r}'
            )
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ParameterError(f'seed must be an integer >= 0, got {self.seed!r}')

    @property
    def drifts(self) -> bool:
        """Whether displacement or yaw carries a random walk or Gauss–Markov drift."""
        return any(
            v > 0.0
            for v in (
                self.lateral_drift_m_per_sqrt_s,
                self.lateral_drift_std_m,
                self.yaw_drift_rad_per_sqrt_s,
                self.yaw_drift_std_rad,
            )
        )

    @property
    def extra_sensors(self) -> tuple[str, ...]:
        """The extra sensors enabled, in the order of :data:`EXTRA_SENSORS`."""
        return tuple(name for name in EXTRA_SENSORS if getattr(self, name))

    @property
    def extra_noise_std(self) -> NDArray[np.float64]:
        """White-noise standard deviations of the extra sensors [rad/s, m/s²], shape (2,)."""
        return np.array(
            [self.frame_yaw_rate_noise_std_rad_s, self.axlebox_lateral_acceleration_noise_std_m_s2]
        )

    def measure_extra(
        self, extra_states: NDArray[np.float64], rng: np.random.Generator | None = None
    ) -> NDArray[np.float64]:
        """Measured extra sensors (n, 2) from their true values (n, 2) (columns of
        :data:`EXTRA_SENSORS`): white noise added, NaN in the column of a sensor not enabled.
        ``rng`` continues the stream ``[seed, 3]`` (a chunked run); None starts it."""
        generator = np.random.default_rng([self.seed, 3]) if rng is None else rng
        values = np.asarray(extra_states, dtype=np.float64)
        measured = values + generator.standard_normal(values.shape) * self.extra_noise_std
        enabled = np.array([bool(getattr(self, name)) for name in EXTRA_SENSORS])
        return np.asarray(np.where(enabled, measured, np.nan), dtype=np.float64)

    @property
    def noise_std(self) -> NDArray[np.float64]:
        """White-noise standard deviations of [y, ψ, ẏ, ψ̇], shape (4,)."""
        return np.array(
            [
                self.lateral_noise_std_m,
                self.yaw_noise_std_rad,
                self.lateral_rate_noise_std_m_s,
                self.yaw_rate_noise_std_rad_s,
            ]
        )

    @property
    def bias(self) -> NDArray[np.float64]:
        """Constant biases of [y, ψ, ẏ, ψ̇], shape (4,)."""
        return np.array([self.lateral_bias_m, self.yaw_bias_rad, 0.0, 0.0])

    @property
    def drift_terms(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """(random-walk intensity, Gauss-Markov std, correlation time) of y and of ψ."""
        return (
            (self.lateral_drift_m_per_sqrt_s, self.lateral_drift_std_m, self.lateral_drift_time_s),
            (self.yaw_drift_rad_per_sqrt_s, self.yaw_drift_std_rad, self.yaw_drift_time_s),
        )

    def drift(self, samples: int, step_s: float) -> NDArray[np.float64]:
        """Drift r + g of [y, ψ] at t_k = k T, k < ``samples``, shape (samples, 2) [m, rad]."""
        positive('step_s', step_s)
        normals = np.random.default_rng([self.seed, 1]).standard_normal((4, samples))
        out = np.empty((samples, 2))
        for j, (walk, std, time) in enumerate(self.drift_terms):
            out[:, j] = random_walk(normals[2 * j], step_s, walk)
            out[:, j] += gauss_markov(normals[2 * j + 1], step_s, std, time)
        return out

    def measure(
        self,
        states: NDArray[np.float64],
        vertical_states: NDArray[np.float64],
        step_s: float | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Measured lateral [y, ψ, ẏ, ψ̇] (n, 4) and vertical [z, ż] (n, 2) from true states.

        ``step_s`` is the sample period T [s]; it is needed when the sensor drifts. The vertical
        displacement is what an axle-box sensor integrates; its rate is noise-free.
        """
        rng = np.random.default_rng(self.seed)
        lateral = states + self.bias + rng.standard_normal(states.shape) * self.noise_std
        vertical = vertical_states.copy()
        vertical[:, 0] += rng.standard_normal(vertical.shape[0]) * self.vertical_noise_std_m
        if self.drifts:
            if step_s is None:
                raise ParameterError('step_s (the sample period) is needed when the sensor drifts')
            lateral[:, :2] += self.drift(states.shape[0], step_s)
        return np.asarray(lateral, dtype=np.float64), np.asarray(vertical, dtype=np.float64)

    def odometry(
        self, s_m: ArrayLike, speed_m_s: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Measured distance s̃ (n,) [m] and speed ṽ (n,) [m/s] from the true s (n,) and v.

        Raises ParameterError if s is not strictly increasing or the reading noise exceeds
        1/100 of the smallest spacing, SimulationError if s̃ is not strictly increasing.
        """
        s = np.asarray(s_m, dtype=np.float64)
        speed = np.broadcast_to(np.asarray(speed_m_s, dtype=np.float64), s.shape)
        if s.ndim != 1 or s.size < 2 or not np.all(np.isfinite(s)):
            raise ParameterError(f's_m must be 1-D, finite, of length >= 2, got shape {s.shape}')
        ds = np.diff(s)
        if np.any(ds <= 0.0):
            raise ParameterError('s_m must be strictly increasing')
        spacing = float(ds.min())
        if self.odometry_noise_std_m > _NOISE_PER_SPACING * spacing:
            raise ParameterError(
                f'odometry_noise_std_m must be <= {_NOISE_PER_SPACING} of the sample spacing '
                f'({spacing:.6g} m) so that s stays increasing, got {self.odometry_noise_std_m!r}'
            )
        normals = np.random.default_rng([self.seed, 2]).standard_normal((2, s.size))
        std = self.odometry_scale_drift_std
        scale = np.zeros(s.size)
        if std > 0.0:
            # stationary Gauss–Markov in distance on the (possibly uneven) grid
            phi = np.exp(-np.concatenate([[0.0], ds]) / self.odometry_scale_drift_length_m)
            scale[0] = std * normals[0, 0]
            for k in range(1, s.size):
                scale[k] = phi[k] * scale[k - 1] + std * math.sqrt(1 - phi[k] ** 2) * normals[0, k]
            np.clip(scale, -_CLIP_STD * std, _CLIP_STD * std, out=scale)
        slow = np.concatenate([[0.0], np.cumsum(scale[:-1] * ds)])
        measured = (1.0 + self.odometry_scale_error) * s + slow
        measured += self.odometry_noise_std_m * normals[1]
        if np.any(np.diff(measured) <= 0.0):
            raise SimulationError('the measured distance is not strictly increasing')
        measured_speed = (1.0 + self.odometry_scale_error + scale) * speed
        return np.asarray(measured, dtype=np.float64), np.asarray(measured_speed, dtype=np.float64)
