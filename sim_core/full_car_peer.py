"""DYTSI's run protocols on the project's full car, for the side-by-side comparison with DYTSI.

* :func:`shipped_state`: DYTSI's ``StartingValues`` of its Cooperrider inputs — the equilibrium
  with given wheelsets moved laterally (the shipped transient: wheelset 1 by 0.1 mm and wheelset
  3, the leading one of the trailing bogie, by 8 mm), nothing else changed;
* :func:`transient`: a constant-speed run on straight track, with the decay rate and frequency of a
  wheelset's lateral motion (:func:`sim_core.analysis.oscillation.decay_rate_frequency`);
* :func:`stepped_branch`: DYTSI's ``Bifurcation`` run with ``StartingValues type="first"``: the
  speed steps down, each speed held for ``hold_s`` from the last state of the previous one; the
  amplitude and frequency of every wheelset's lateral motion over the last ``window_s`` of each
  hold (:func:`sim_core.analysis.oscillation.cycle_amplitude_frequency`). A hold still hunts when some
  wheelset moves by more than ``collapse_amplitude_m`` over its last second and by at least 90 %
  of what it moved over the second before (not decaying); the lowest speed that still hunts
  bounds the fold from above (within the step).
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sim_core.analysis.oscillation import cycle_amplitude_frequency, decay_rate_frequency
from sim_core.full_car import N_WHEELSETS, FullCarModel, static_equilibrium
from sim_core.full_car_fast import simulate_fast
from sim_core.track.sinusoidal import SinusoidalTrack

__all__ = ['SteppedBranch', 'shipped_state', 'stepped_branch', 'transient']

Array = NDArray[np.float64]
_STRAIGHT = SinusoidalTrack(alignment_amplitude_m=0.0, gauge_amplitude_m=0.0)


def shipped_state(
    model: FullCarModel, speed_m_s: float, offsets_m: tuple[float, ...] = (1e-4, 0.0, 8e-3, 0.0)
) -> Array:
    """Equilibrium at ``speed_m_s`` with wheelset i moved laterally by ``offsets_m[i]``."""
    x = static_equilibrium(model, speed_m_s)
    for i, offset in enumerate(offsets_m):
        x[4 * i] += offset
    return x


def transient(
    model: FullCarModel,
    speed_m_s: float,
    *,
    duration_s: float = 10.0,
    wheelset: int = 3,
    fit_from_s: float = 2.0,
    x0: Array | None = None,
) -> tuple[float, float, Array, Array]:
    """(σ [1/s], frequency [Hz], t (n,), lateral (n, 4)) of the shipped transient (module doc);
    σ and the frequency from ``wheelset``'s (1-based) lateral motion after ``fit_from_s``."""
    x = shipped_state(model, speed_m_s) if x0 is None else x0
    spacing = speed_m_s * 0.005
    run = simulate_fast(
        model, _STRAIGHT, speed_m_s=speed_m_s, distance_m=speed_m_s * duration_s, x0=x,
        spacing_m=spacing,
    )  # fmt: skip
    lateral = run.states[:, 0 : 4 * N_WHEELSETS : 4]
    late = run.t_s >= fit_from_s
    sigma, frequency = decay_rate_frequency(run.t_s[late], lateral[late, wheelset - 1], 1e-9)
    return sigma, frequency, run.t_s, lateral


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class SteppedBranch:
    """Per held speed (n,): amplitude (n, 4) [m] and frequency (n, 4) [Hz] of each wheelset."""

    speed_m_s: Array
    amplitude_m: Array
    frequency_hz: Array
    lowest_hunting_speed_m_s: float | None


def stepped_branch(
    model: FullCarModel,
    speeds_m_s: Array,
    *,
    hold_s: float = 6.0,
    window_s: float = 2.0,
    x0: Array | None = None,
    collapse_amplitude_m: float = 2e-4,
) -> SteppedBranch:
    """DYTSI's stepped ramp (module docstring) from ``x0`` (default :func:`shipped_state` with
    the 8 mm on wheelset 4, as the comparison's DYTSI input)."""
    speeds = np.asarray(speeds_m_s, dtype=np.float64)
    x = shipped_state(model, float(speeds[0]), (1e-4, 0.0, 0.0, 8e-3)) if x0 is None else x0
    amplitude = np.zeros((speeds.size, N_WHEELSETS))
    frequency = np.full((speeds.size, N_WHEELSETS), np.nan)
    lowest = None
    for k, v in enumerate(speeds):
        run = simulate_fast(
            model, _STRAIGHT, speed_m_s=float(v), distance_m=float(v) * hold_s, x0=x,
            spacing_m=float(v) * 0.005,
        )  # fmt: skip
        if not run.completed:
            amplitude, frequency, speeds = amplitude[:k], frequency[:k], speeds[:k]
            break
        x = run.states[-1]
        tail = run.t_s >= run.t_s[-1] - window_s
        for i in range(N_WHEELSETS):
            amplitude[k, i], frequency[k, i] = cycle_amplitude_frequency(
                run.t_s[tail], run.states[tail, 4 * i]
            )
        last = run.t_s >= run.t_s[-1] - 1.0
        before = (run.t_s >= run.t_s[-1] - 2.0) & ~last
        lateral = run.states[:, 0 : 4 * N_WHEELSETS : 4]
        now = 0.5 * np.ptp(lateral[last], axis=0)
        if np.any(
            (now > collapse_amplitude_m) & (now >= 0.9 * 0.5 * np.ptp(lateral[before], axis=0))
        ):
            lowest = float(v)
    return SteppedBranch(
        speed_m_s=speeds, amplitude_m=amplitude, frequency_hz=frequency,
        lowest_hunting_speed_m_s=lowest,
    )  # fmt: skip
