"""The axle sensor applied chunk by chunk, with the same numbers as over the whole run.

:meth:`AxleSensor.measure` and :meth:`AxleSensor.odometry` draw every random number of a run at
once (each stream from its own seeded generator, one stream after the other). A
:class:`SensorStream` draws the same streams in consecutive chunks — one generator per stream,
advanced at the start to where the whole-run draw would begin it — and carries the state of the
random walks, the Gauss–Markov processes and the odometry's accumulated distance from one chunk
to the next, adding in the same order, so a run measured in chunks of any size is bit-identical
to the run measured at once.
"""

import math

import numpy as np
from numpy.typing import NDArray
from scipy.signal import lfilter

from sim_core.errors import ParameterError, SimulationError
from sim_core.sensor import _CLIP_STD, _NOISE_PER_SPACING, AxleSensor

__all__ = ['SensorStream']

_ADVANCE_CHUNK = 1 << 20


def _generator(seed: object, skip: int) -> np.random.Generator:
    """A generator of ``seed`` after ``skip`` standard normal draws."""
    rng = np.random.default_rng(seed)  # type: ignore[arg-type]
    while skip > 0:
        rng.standard_normal(min(skip, _ADVANCE_CHUNK))
        skip -= _ADVANCE_CHUNK
    return rng


class SensorStream:
    """``sensor`` over a run of ``samples`` samples every ``step_s`` seconds, chunk by chunk.

    Call :meth:`measure` and :meth:`odometry` once per chunk, chunks in order.
    """

    def __init__(self, sensor: AxleSensor, samples: int, step_s: float) -> None:
        self.sensor, self.samples, self.step_s = sensor, samples, step_s
        seed = sensor.seed
        self._lateral = _generator(seed, 0)
        self._vertical = _generator(seed, 4 * samples)
        # drift: rows of one (4, n) draw; odometry: rows of one (2, n) draw
        self._drift = [_generator([seed, 1], j * samples) for j in range(4)]
        self._odometry = [_generator([seed, 2], j * samples) for j in range(2)]
        self._extra = _generator([seed, 3], 0)  # one (n, 2) draw, row by row
        self._walk = [0.0, 0.0]
        self._markov: list[float | None] = [None, None]
        self._measured = 0
        self._s_last: float | None = None
        self._scale_last = 0.0  # clipped, as the distance accumulates it
        self._scale_raw = 0.0  # unclipped, as the Gauss-Markov recursion carries it
        self._slow_last = 0.0
        self._measured_last = -math.inf

    def measure(
        self, states: NDArray[np.float64], vertical_states: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Measured lateral (c, 4) and vertical (c, 2) of the next chunk of c samples."""
        s = self.sensor
        lateral = states + s.bias + self._lateral.standard_normal(states.shape) * s.noise_std
        vertical = vertical_states.copy()
        vertical[:, 0] += (
            self._vertical.standard_normal(vertical.shape[0]) * s.vertical_noise_std_m
        )
        if s.drifts:
            lateral[:, :2] += self._drift_chunk(states.shape[0])
        self._measured += states.shape[0]
        return np.asarray(lateral, dtype=np.float64), np.asarray(vertical, dtype=np.float64)

    def measure_extra(self, extra_states: NDArray[np.float64]) -> NDArray[np.float64]:
        """Measured extra sensors (c, 2) of the next chunk (:meth:`AxleSensor.measure_extra`)."""
        return self.sensor.measure_extra(extra_states, self._extra)

    def _drift_chunk(self, count: int) -> NDArray[np.float64]:
        s, h = self.sensor, self.step_s
        out = np.empty((count, 2))
        for j, (walk, std, time) in enumerate(s.drift_terms):
            increments = walk * math.sqrt(h) * self._drift[2 * j].standard_normal(count)
            if self._measured == 0:
                increments[0] = 0.0
            walked = np.cumsum(np.concatenate([[self._walk[j]], increments]))[1:]
            self._walk[j] = float(walked[-1])
            phi = math.exp(-h / time)
            normals = self._drift[2 * j + 1].standard_normal(count)
            u = std * math.sqrt(1.0 - phi * phi) * normals
            previous = self._markov[j]
            if previous is None:
                u[0] = std * normals[0]
                markov = np.asarray(lfilter([1.0], [1.0, -phi], u), dtype=np.float64)
            else:
                markov = np.asarray(
                    lfilter([1.0], [1.0, -phi], u, zi=[phi * previous])[0], dtype=np.float64
                )
            self._markov[j] = float(markov[-1])
            out[:, j] = walked + markov
        return out

    def odometry(
        self, s_m: NDArray[np.float64], speed_m_s: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Measured distance and speed of the next chunk's true distances ``s_m`` (c,)."""
        sensor = self.sensor
        s = np.asarray(s_m, dtype=np.float64)
        edge = s if self._s_last is None else np.concatenate([[self._s_last], s])
        ds_chunk = np.diff(edge)
        if ds_chunk.size and np.any(ds_chunk <= 0.0):
            raise ParameterError('s_m must be strictly increasing')
        if self._s_last is None and ds_chunk.size:
            spacing = float(ds_chunk.min())
            if sensor.odometry_noise_std_m > _NOISE_PER_SPACING * spacing:
                raise ParameterError(
                    f'odometry_noise_std_m must be <= {_NOISE_PER_SPACING} of the sample spacing '
                    f'({spacing:.6g} m) so that s stays increasing, got '
                    f'{sensor.odometry_noise_std_m!r}'
                )
        # ds_k = s_k - s_{k-1} for every sample of the chunk (0 for the run's first)
        ds = ds_chunk if self._s_last is not None else np.concatenate([[0.0], ds_chunk])
        scale_normals = self._odometry[0].standard_normal(s.size)
        noise = self._odometry[1].standard_normal(s.size)
        std = sensor.odometry_scale_drift_std
        scale = np.zeros(s.size)
        if std > 0.0:
            phi = np.exp(-ds / sensor.odometry_scale_drift_length_m)
            previous = self._scale_raw
            for k in range(s.size):
                if self._s_last is None and k == 0:
                    value = std * scale_normals[0]
                else:
                    value = phi[k] * previous + std * math.sqrt(1 - phi[k] ** 2) * scale_normals[k]
                previous = value
                scale[k] = value
            self._scale_raw = previous
            np.clip(scale, -_CLIP_STD * std, _CLIP_STD * std, out=scale)
        # slow_k = slow_{k-1} + scale_{k-1} ds_k, added in the order of the whole-run cumsum
        previous_scale = np.concatenate([[self._scale_last], scale[:-1]])
        steps = previous_scale * ds
        if self._s_last is None:
            slow = np.concatenate([[0.0], np.cumsum(steps[1:])])
        else:
            slow = np.cumsum(np.concatenate([[self._slow_last], steps]))[1:]
        measured = (1.0 + sensor.odometry_scale_error) * s + slow
        measured += sensor.odometry_noise_std_m * noise
        if np.any(np.diff(np.concatenate([[self._measured_last], measured])) <= 0.0):
            raise SimulationError('the measured distance is not strictly increasing')
        self._s_last, self._slow_last = float(s[-1]), float(slow[-1])
        self._scale_last, self._measured_last = float(scale[-1]), float(measured[-1])
        measured_speed = (1.0 + sensor.odometry_scale_error + scale) * speed_m_s
        return np.asarray(measured, dtype=np.float64), np.asarray(measured_speed, dtype=np.float64)
