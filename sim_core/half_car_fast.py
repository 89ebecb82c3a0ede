"""Compiled half-car run: :mod:`sim_core.half_car` integrated by Rosenbrock–W or Dormand–Prince.

``simulate_fast`` runs the equations of :func:`sim_core.half_car.reference_rhs` (compiled in
:mod:`sim_core.half_car_kernel`) in one of two compiled loops (:mod:`sim_core.half_car_loops`):

* ``'rosenbrock_w'`` (default): ROS34PW2 (:mod:`sim_core.integrate_rosw`), linearly implicit in
  the wheelsets' own states. Every stiff mode of the half car lives in a wheelset's contact:
  at 30 m/s the spin creep (λ ≈ -1930 1/s), the undamped Hertz vertical mode (≈ ±1670i, 266 Hz),
  the Hertz roll mode (-80 ± 1510i) and the creep-damped lateral and yaw motion (≈ -720);
  every other eigenvalue is below 85 1/s. W is therefore block-diagonal, one 9 × 9 block per
  wheelset (y, z, φ, ψ, rates, β: contact by forward differences, own suspension terms exact),
  refreshed every :data:`JACOBIAN_EVERY` steps; the method keeps order 3 with such a W. The
  step is then set by accuracy instead of by explicit stability.
* ``'dormand_prince'``: the explicit DOPRI5 (:mod:`sim_core.integrate_dopri5`), whose step the
  stiff modes hold at ≈ 1 ms whatever the tolerance.

Measured (``bench/half_car.py``; seed-002 case, 2 mm alignment at 20 m, 30 m/s, DTU's RSGEO
table): the step of the W-method is bounded by accuracy at the contact-point jumps of the
table (the wheels cross them four times per period), not by stiffness: at the default
tolerances it takes ≈ 0.85 ms steps and agrees with a 1e-11 solution to 7e-8 m, at five times
them ≈ 2.5 ms and 5e-7 m; on a track that keeps the contact on the tread the same tolerances
give 3.5 ms steps. Both loops share the right-hand side, the event location and the output.
Not chosen, by measurement: a cubic-spline (smooth) table interpolation (fewer kinks, but the
steps hardly grew: the limit is the table's genuine contact jumps, and the model moved by
4e-8 m), and a quasi-static wheelset (the creep-damped lateral mode at 720 1/s carries the
motion; eliminating it errs by far more than 1e-6 m).

Output rows at a fixed distance spacing come from each method's own interpolant (cubic Hermite
for the W-method, the order-4 continuous extension for DOPRI5); events (flange climb, wheel
lift, Nadal derailment) are located inside the step (:mod:`sim_core.half_car_loops`). A run
that meets one, or whose step fails to give a finite state, stops cleanly with the reason, s
and t; rows after it are never returned, so no non-finite state leaves this module. The wheel
loads of the rows are evaluated with the same compiled right-hand side.
"""

import math
import time

import numpy as np
from numpy.typing import NDArray

from sim_core import half_car_kernel, half_car_loops
from sim_core.errors import ParameterError
from sim_core.half_car import (
    CREEP_LAWS,
    N_DOF,
    N_STATE,
    STOP_REASONS,
    HalfCarModel,
    HalfCarRun,
    RailTrack,
    state_atol,
    validate_run,
)
from sim_core.track import SinusoidalTrack
from sim_core.validate import positive

__all__ = ['DEFAULT_RTOL', 'JACOBIAN_EVERY', 'METHODS', 'simulate_fast', 'warm_up']

Array = NDArray[np.float64]

#: Default relative tolerance of :func:`simulate_fast`; atol defaults to 1e-3 of it on positions
#: [m, rad] and to it on rates (5e-9 m, 5e-6 m/s): 5e-7 m from a converged solution on the
#: benchmark case with the W-method (module docstring).
DEFAULT_RTOL = 5e-6
#: Integrators of :func:`simulate_fast`.
METHODS = ('rosenbrock_w', 'dormand_prince')
#: Steps between refreshes of the wheelsets' Jacobian blocks (and after every rejected step).
JACOBIAN_EVERY = 8
_WHEELSET_INDEX = half_car_kernel.wheelset_index()
_WHEELSET_INDEX.flags.writeable = False


def _kernel_arguments(
    model: HalfCarModel, track: RailTrack, distance_m: float, track_spacing_m: float
) -> tuple[Array, Array, Array, float]:
    """(par, trk, rails, rail_s0) of the compiled loops; rails sampled unless sinusoidal."""
    p, c = model.params, model.contact
    par = np.array(
        [
            c.nominal_radius_m,
            p.wheelset_spin_inertia_kg_m2,
            p.shear_modulus_pa,
            p.friction_coefficient,
            float(CREEP_LAWS[p.creep_law]),
            2.0 * p.half_wheelbase_m,
            c.climb_left_m,
            c.climb_right_m,
            c.nadal_limit(p.friction_coefficient) if p.nadal_limit is None else p.nadal_limit,
            p.nadal_window_m,
            p.wheel_lift_window_m,
        ]
    )
    if isinstance(track, SinusoidalTrack):
        trk = np.array(
            [
                track.alignment_amplitude_m,
                track.alignment_wavelength_m,
                track.alignment_phase_rad,
                track.gauge_amplitude_m,
                track.gauge_wavelength_m,
                track.gauge_phase_rad,
                track.run_in_m,
                0.0,
            ]
        )
        return par, trk, np.zeros((2, 2)), 0.0
    # any other track: its rails on a uniform grid covering both wheelsets over the whole run
    s0 = -2.0 * p.half_wheelbase_m - 1.0
    n = math.ceil((distance_m + 1.0 - s0) / track_spacing_m) + 1
    s = np.asarray(s0 + track_spacing_m * np.arange(n), dtype=np.float64)
    geometry = track.sample(s)
    rails = np.column_stack([geometry.left_m, geometry.right_m]).astype(np.float64)
    if not np.all(np.isfinite(rails)):
        raise ParameterError('track: the rail geometry must be finite over the run')
    trk = np.array([0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0])
    return par, trk, rails, s0


def simulate_fast(
    model: HalfCarModel,
    track: RailTrack,
    *,
    speed_m_s: float,
    distance_m: float,
    x0: Array,
    spacing_m: float = 0.25,
    accel_m_s2: float = 0.0,
    rtol: float = DEFAULT_RTOL,
    atol: float | Array | None = None,
    max_step_s: float = 5e-3,
    max_steps: int = 50_000_000,
    track_spacing_m: float = 0.05,
    method: str = 'rosenbrock_w',
) -> HalfCarRun:
    """Compiled run of the half car; same arguments and result as
    :func:`~sim_core.half_car.simulate_reference`, plus the Nadal derailment event.

    The speed is V(t) = ``speed_m_s`` + ``accel_m_s2`` t (a ramp for the stability analysis); the
    leading wheelset starts at s = 0; rows every ``spacing_m`` up to ``distance_m`` or the event.
    A :class:`~sim_core.track.SinusoidalTrack` is evaluated exactly in the kernel; any other
    track (random, measured, isolated defects: anything with ``sample(s)``) is sampled every
    ``track_spacing_m`` and interpolated linearly. ``method`` is one of :data:`METHODS` (see the
    module docstring); ``evaluations`` counts a Jacobian refresh as 10 right-hand sides.
    """
    if method not in METHODS:
        raise ParameterError(f'method must be one of {METHODS}, got {method!r}')
    x, duration = validate_run(model, x0, speed_m_s, distance_m, spacing_m, accel_m_s2)
    positive('rtol', rtol)
    tolerance = state_atol(1e-3 * DEFAULT_RTOL, DEFAULT_RTOL) if atol is None else atol
    atol_vector = np.broadcast_to(np.asarray(tolerance, dtype=np.float64), (N_STATE,)).copy()
    if not np.all(np.isfinite(atol_vector) & (atol_vector > 0.0)):
        raise ParameterError(f'atol must be > 0 (a float or one value per state), got {atol!r}')
    positive('max_step_s', max_step_s)
    positive('track_spacing_m', track_spacing_m)
    par, trk, rails, rail_s0 = _kernel_arguments(model, track, distance_m, track_spacing_m)
    c = model.contact
    stacked = np.hstack([model.stiffness, model.damping])
    nz_row, nz_col = np.nonzero(stacked)  # row-major: the non-zeros of row r are contiguous
    nz_ptr = np.searchsorted(nz_row, np.arange(N_DOF + 1)).astype(np.int64)
    bundle = (
        model.mass, nz_ptr, nz_col.astype(np.int64),
        stacked[nz_row, nz_col].copy(), model.static_load, model.stiffness, model.damping,
        np.stack([c.left, c.right]), c.u0_m, 1.0 / c.step_m, par, trk, float(speed_m_s),
        float(accel_m_s2), rails, rail_s0, 1.0 / track_spacing_m,
    )  # fmt: skip
    out = np.zeros((math.floor(distance_m / spacing_m + 1e-9) + 1, N_STATE))
    common = (x, bundle, duration, float(spacing_m), out, float(rtol), atol_vector)
    limits = (float(max_step_s), int(max_steps))
    if method == 'rosenbrock_w':
        result = half_car_loops.integrate_rosw_run(
            *common, *limits, _WHEELSET_INDEX, JACOBIAN_EVERY
        )
    else:
        result = half_car_loops.integrate_dopri5_run(*common, *limits)
    written, reason, t_stop, s_stop, steps, nfev = result
    states = out[:written]
    s_m = np.arange(states.shape[0], dtype=np.float64) * spacing_m
    if accel_m_s2 == 0.0:
        t_s = np.asarray(s_m / speed_m_s, dtype=np.float64)
    else:
        root = np.sqrt(speed_m_s**2 + 2 * accel_m_s2 * s_m)
        t_s = np.asarray((root - speed_m_s) / accel_m_s2, dtype=np.float64)
    loads = np.zeros((states.shape[0], 2, 2, 3))
    if states.shape[0]:
        half_car_loops.row_loads(states, t_s, bundle, loads)
    name = STOP_REASONS[reason]
    messages = {
        'completed': 'reached the end of the run',
        'flange_climb': 'a wheel passed the flange-climb limit of its contact table',
        'wheel_lift': f'a wheel lifted off its rail (zero normal force over {par[10]:g} m)',
        'derailment': f'Nadal quotient Y/Q above {par[8]:.3g} over {par[9]:g} m',
        'non_finite': 'the state became non-finite',
        'step_size': 'the step size collapsed or the step budget ran out',
    }
    message = f'{messages[name]} at s = {s_stop:.3f} m, t = {t_stop:.4f} s'
    return HalfCarRun(
        s_m=s_m, t_s=t_s, states=states,
        speed_m_s=np.asarray(speed_m_s + accel_m_s2 * t_s, dtype=np.float64),
        stop_reason=name, stop_s_m=float(s_stop), stop_t_s=float(t_stop), message=message,
        steps=int(steps), evaluations=int(nfev), loads=loads,
    )  # fmt: skip


def warm_up(model: HalfCarModel, x0: Array, method: str = 'rosenbrock_w') -> float:
    """Compile (or load from numba's cache) a method's loop with a tiny run; returns seconds."""
    start = time.perf_counter()
    simulate_fast(
        model, SinusoidalTrack(alignment_amplitude_m=0.0), speed_m_s=30.0, distance_m=0.05,
        x0=x0, spacing_m=0.05, method=method,
    )  # fmt: skip
    return time.perf_counter() - start
