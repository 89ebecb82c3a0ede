"""Stability of the half car: linear (Hopf) and nonlinear (fold) critical speeds, bifurcation data.

*Linear critical speed.* The equations of :func:`~sim_core.half_car.reference_rhs` are linearised
numerically (central differences, step 1e-7 in every state) at the static equilibrium on straight
track, A = ∂f/∂x (30 × 30), for each speed V. The stationary motion is stable while every
eigenvalue λ of A with a frequency Im λ/2π in the lateral band (0.1 … 30 Hz; the ≈ 266 Hz Hertz
modes are excluded) has Re λ < 0. The lowest speed where the largest Re λ crosses zero (a scan,
then bisection) is the Hopf point v_L, with the frequency of the crossing pair.

*Nonlinear critical speed.* Below v_L a stable periodic (hunting) motion can coexist with the
stable equilibrium when the Hopf bifurcation is subcritical (True & Kaas-Petersen; seed 002:
at 60 m/s two attractors coexist). The hunting branch is followed by a slow ramp-down of the speed
from a settled hunting motion (started from a large lateral displacement at a speed at or above
the hunting onset): the amplitude of the leading wheelset's lateral motion, (max - min)/2 over
windows of ``window_m``, is recorded against speed, and the speed at which the branch collapses
onto the equilibrium (amplitude below ``collapse_amplitude_m``) is the fold, the nonlinear
critical speed v_N. The ramp is quasi-static when the deceleration is small against the decay
rate of the hunting near the fold; halve ``ramp_m_s2`` to check.

Both vehicles, the half car (:mod:`sim_core.half_car`) and the full car (:mod:`sim_core.full_car`,
whose lateral modes come from the antisymmetric block of A: :func:`lateral_states`), go through
the same functions; each is integrated by its own compiled run.

References: True & Kaas-Petersen (1983), *A bifurcation analysis of nonlinear oscillations in
railway vehicles*, VSD 12 suppl.; True & Christiansen (seed 002); REFERENCE.md §4.
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sim_core import full_car, full_car_fast, half_car, half_car_fast
from sim_core.errors import ParameterError
from sim_core.full_car import FullCarModel
from sim_core.half_car import HalfCarModel, HalfCarRun, RailTrack
from sim_core.track.sinusoidal import SinusoidalTrack
from sim_core.validate import positive

__all__ = [
    'BifurcationBranch',
    'StabilityResult',
    'analyse_stability',
    'hunting_branch',
    'lateral_states',
    'least_damped_mode',
    'linear_critical_speed',
    'linearise',
    'validate_ramp',
]

Array = NDArray[np.float64]
Vehicle = HalfCarModel | FullCarModel
_STRAIGHT = SinusoidalTrack(alignment_amplitude_m=0.0, gauge_amplitude_m=0.0)


def _equilibrium(model: Vehicle, speed_m_s: float) -> Array:
    if isinstance(model, FullCarModel):
        return full_car.static_equilibrium(model, speed_m_s)
    return half_car.static_equilibrium(model, speed_m_s)


def _rhs(model: Vehicle, x: Array, speed_m_s: float) -> Array:
    if isinstance(model, FullCarModel):
        return full_car.reference_rhs(model, x, 0.0, speed_m_s, 0.0, _STRAIGHT)
    return half_car.reference_rhs(model, x, 0.0, speed_m_s, 0.0, _STRAIGHT)


def _simulate(model: Vehicle, track: RailTrack, **kwargs: object) -> HalfCarRun:
    if isinstance(model, FullCarModel):
        return full_car_fast.simulate_fast(model, track, **kwargs)  # type: ignore[arg-type]
    return half_car_fast.simulate_fast(model, track, **kwargs)  # type: ignore[arg-type]


def lateral_states(model: Vehicle) -> Array | None:
    """Indices of the states antisymmetric under the left–right mirror (lateral, roll, yaw and
    their rates) for the full car, whose lateral modes are then taken from that block of A (on
    straight track they decouple exactly from the vertical, pitch and spin ones; the undamped
    frame-pitch mode at ≈ 7.9 Hz would otherwise sit at Re λ = 0 in the band); None for the half
    car (the whole A)."""
    if not isinstance(model, FullCarModel):
        return None
    names = full_car.STATE_NAMES
    keep = ('/lateral', '/roll', '/yaw')
    return np.array([k for k, n in enumerate(names) if n.removesuffix('_rate').endswith(keep)])


def linearise(model: Vehicle, speed_m_s: float) -> tuple[Array, Array]:
    """(A (n, n), x_eq (n,)): the Jacobian of the right-hand side at the static equilibrium."""
    x_eq = _equilibrium(model, speed_m_s)
    n_state = x_eq.size
    A = np.zeros((n_state, n_state))
    step = 1e-7
    for j in range(n_state):
        dx = np.zeros(n_state)
        dx[j] = step
        plus = _rhs(model, x_eq + dx, speed_m_s)
        minus = _rhs(model, x_eq - dx, speed_m_s)
        A[:, j] = (plus - minus) / (2.0 * step)
    return A, x_eq


def _lateral_mode(model: Vehicle, speed_m_s: float) -> tuple[float, float]:
    A = linearise(model, speed_m_s)[0]
    keep = lateral_states(model)
    return least_damped_mode(A if keep is None else A[np.ix_(keep, keep)])


def least_damped_mode(A: Array, band_hz: tuple[float, float] = (0.1, 30.0)) -> tuple[float, float]:
    """(largest Re λ [1/s], its frequency [Hz]) among the eigenvalues of A in ``band_hz``."""
    eigenvalues = np.linalg.eigvals(A)
    frequency = eigenvalues.imag / (2.0 * math.pi)
    inside = (frequency >= band_hz[0]) & (frequency <= band_hz[1])
    if not np.any(inside):
        raise ParameterError(f'no eigenvalue in the band {band_hz} Hz')
    candidates = eigenvalues[inside]
    k = int(np.argmax(candidates.real))
    return float(candidates[k].real), float(candidates[k].imag / (2.0 * math.pi))


def linear_critical_speed(
    model: Vehicle,
    speeds_m_s: Array,
    *,
    tol_m_s: float = 0.05,
) -> tuple[float | None, float | None, Array, Array]:
    """Hopf point from the scan ``speeds_m_s`` refined by bisection.

    Returns (v_L [m/s] or None if stable over the scan, frequency [Hz] or None, growth rates
    (n,) [1/s], frequencies (n,) [Hz]) with the scan's least damped mode at each speed.
    """
    speeds = np.asarray(speeds_m_s, dtype=np.float64)
    if speeds.ndim != 1 or speeds.size < 2 or np.any(np.diff(speeds) <= 0) or speeds[0] <= 0:
        raise ParameterError('speeds_m_s must be an increasing array of > 0 speeds, n >= 2')
    modes = [_lateral_mode(model, float(v)) for v in speeds]
    growth = np.array([g for g, _ in modes])
    frequency = np.array([f for _, f in modes])
    unstable = np.flatnonzero(growth > 0.0)
    if unstable.size == 0:
        return None, None, growth, frequency
    k = int(unstable[0])
    if k == 0:
        return float(speeds[0]), float(frequency[0]), growth, frequency
    low, high = float(speeds[k - 1]), float(speeds[k])
    f_high = float(frequency[k])
    while high - low > tol_m_s:
        mid = 0.5 * (low + high)
        g, f = _lateral_mode(model, mid)
        if g > 0.0:
            high, f_high = mid, f
        else:
            low = mid
    return 0.5 * (low + high), f_high, growth, frequency


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class BifurcationBranch:
    """Amplitude of the leading wheelset's lateral motion against speed along a ramp.

    ``speed_m_s`` (n,) decreasing, ``amplitude_m`` (n,); ``fold_speed_m_s`` the speed where the
    branch collapsed (None if it never hunted or never collapsed); ``start_speed_m_s`` where the
    ramp began and ``stop_reason`` how the ramp run ended; ``ramp_fold_speed_m_s`` is the
    collapse speed seen on the ramp itself, before the constant-speed refinement.
    """

    speed_m_s: Array
    amplitude_m: Array
    fold_speed_m_s: float | None
    start_speed_m_s: float
    stop_reason: str
    ramp_fold_speed_m_s: float | None = None


def _amplitudes(run_speed: Array, lateral: Array, rows: int) -> tuple[Array, Array]:
    n = lateral.size // rows
    if n == 0:
        return np.zeros(0), np.zeros(0)
    y = lateral[: n * rows].reshape(n, rows)
    v = run_speed[: n * rows].reshape(n, rows)
    return v.mean(axis=1), 0.5 * (y.max(axis=1) - y.min(axis=1))


def _kicked(model: Vehicle, x: Array, kick_m: float) -> Array:
    """x with wheelsets and frame moved ``kick_m`` to the left, the wheelsets set on their rails.

    Each wheelset's z and φ are chosen so that both wheels have their static approach q0 at the
    new displacement: z ± φ a_w = h_w + (p_w - q0_w)/cos δ_w (module half_car's contact law).
    """
    out = x.copy()
    wheelsets = 4 if isinstance(model, FullCarModel) else 2
    frames = [16, 21] if isinstance(model, FullCarModel) else [8]
    out[[*range(0, 4 * wheelsets, 4), *frames]] += kick_m
    c = model.contact
    for i in range(wheelsets):
        y = out[4 * i]
        left, right = c.row('left', y), c.row('right', y)
        # columns: 2 arm, 3 height, 4 offset, 6 q0, 12 cos δ (CONTACT_COLUMNS)
        h_left = left[3] + (left[4] - left[6]) / left[12]
        h_right = right[3] + (right[4] - right[6]) / right[12]
        arms = left[2] + right[2]
        out[4 * i + 1] = (right[2] * h_left + left[2] * h_right) / arms
        out[4 * i + 2] = (h_left - h_right) / arms
    return out


def validate_ramp(start_speed_m_s: float, ramp_m_s2: float, end_speed_m_s: float) -> float:
    """Check a ramp-down from ``start_speed_m_s`` at ``ramp_m_s2`` < 0 to ``end_speed_m_s``."""
    v0 = positive('start_speed_m_s', start_speed_m_s)
    if not (math.isfinite(ramp_m_s2) and ramp_m_s2 < 0.0):
        raise ParameterError(f'ramp_m_s2 must be < 0, got {ramp_m_s2!r}')
    if not 0.0 < end_speed_m_s < v0:
        raise ParameterError(
            f'end_speed_m_s must be in (0, start_speed_m_s), got {end_speed_m_s!r}'
        )
    return v0


def hunting_branch(
    model: Vehicle,
    start_speed_m_s: float,
    *,
    end_speed_m_s: float = 10.0,
    ramp_m_s2: float = -0.5,
    kick_m: float | None = None,
    settle_s: float = 5.0,
    window_m: float = 20.0,
    collapse_amplitude_m: float = 2e-4,
    spacing_m: float = 0.1,
    rtol: float = 1e-6,
    atol: float | Array | None = None,
    refine_hold_s: float = 20.0,
) -> BifurcationBranch:
    """Follow the hunting branch down from ``start_speed_m_s`` by a slow ramp (module docstring).

    The wheelsets and frame start ``kick_m`` (default: 3/4 of the flange clearance of the contact
    table) to the left of the equilibrium; the motion settles for
    ``settle_s`` at constant speed, then the speed falls at ``ramp_m_s2`` (< 0) to
    ``end_speed_m_s`` or until the amplitude has stayed below ``collapse_amplitude_m`` for
    three windows. The collapse speed of the ramp is then refined by constant-speed holds of
    ``refine_hold_s`` (0: no refinement), see :func:`_refine_fold`.
    """
    v0 = validate_ramp(start_speed_m_s, ramp_m_s2, end_speed_m_s)
    clearance = min(model.contact.climb_left_m, -model.contact.climb_right_m)
    x = _kicked(model, _equilibrium(model, v0), 0.75 * clearance if kick_m is None else kick_m)
    settle = _simulate(
        model,
        _STRAIGHT,
        speed_m_s=v0,
        distance_m=v0 * settle_s,
        x0=x,
        spacing_m=spacing_m,
        rtol=rtol,
        atol=atol,
    )
    if not settle.completed:
        return BifurcationBranch(
            speed_m_s=np.zeros(0), amplitude_m=np.zeros(0), fold_speed_m_s=None,
            start_speed_m_s=v0, stop_reason=settle.stop_reason,
        )  # fmt: skip
    distance = (end_speed_m_s**2 - v0**2) / (2.0 * ramp_m_s2)
    ramp = _simulate(
        model,
        _STRAIGHT,
        speed_m_s=v0,
        distance_m=distance,
        x0=settle.states[-1],
        accel_m_s2=ramp_m_s2,
        spacing_m=spacing_m,
        rtol=rtol,
        atol=atol,
    )
    rows = max(round(window_m / spacing_m), 2)
    speed, amplitude = _amplitudes(ramp.speed_m_s, ramp.states[:, 0], rows)
    fold = None
    hunting = amplitude >= collapse_amplitude_m
    if hunting.size and hunting[0]:
        below = np.flatnonzero(~hunting)
        for k in below:
            if k + 3 <= hunting.size and not np.any(hunting[k : k + 3]):
                fold = float(speed[k - 1] + speed[k]) / 2.0
                break
    ramp_fold = fold
    if fold is not None and refine_hold_s > 0.0:
        fold = _refine_fold(
            model, ramp.speed_m_s, ramp.states, fold, refine_hold_s, rows, collapse_amplitude_m,
            spacing_m, rtol, atol,
        )  # fmt: skip
    return BifurcationBranch(
        speed_m_s=speed, amplitude_m=amplitude, fold_speed_m_s=fold, start_speed_m_s=v0,
        stop_reason=ramp.stop_reason, ramp_fold_speed_m_s=ramp_fold,
    )  # fmt: skip


def _refine_fold(
    model: Vehicle,
    speeds: Array,
    states: Array,
    estimate: float,
    hold_s: float,
    rows: int,
    threshold: float,
    spacing_m: float,
    rtol: float,
    atol: float | Array | None,
) -> float:
    """Bisect the fold with constant-speed holds started from the ramp's hunting state.

    The ramp lags behind the branch (the fold it reports falls with the ramp rate), so the speed
    is held for ``hold_s`` at trial speeds between ``estimate`` - 3 and + 6 m/s, each trial started
    from the ramp's state at ``estimate`` + 7 m/s; the cycle persists when the amplitude of the
    last window stays above ``threshold``.
    """  # fmt: skip
    start = int(np.argmin(np.abs(speeds - (estimate + 7.0))))
    x_hunt = states[start]

    def persists(speed: float) -> bool:
        run = _simulate(
            model, _STRAIGHT, speed_m_s=speed, distance_m=speed * hold_s, x0=x_hunt,
            spacing_m=spacing_m, rtol=rtol, atol=atol,
        )  # fmt: skip
        if not run.completed:
            return True  # it hunted into the flange
        tail = run.states[-rows:, 0]
        return bool(0.5 * (tail.max() - tail.min()) >= threshold)

    low, high = max(estimate - 3.0, 1.0), estimate + 6.0
    if persists(low) or not persists(high):
        return estimate
    while high - low > 0.1:
        mid = 0.5 * (low + high)
        if persists(mid):
            high = mid
        else:
            low = mid
    return 0.5 * (low + high)


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class StabilityResult:
    """Linear and nonlinear critical speeds with the data of the bifurcation diagram.

    ``scan_speed_m_s`` (n,) with ``growth_rate_per_s`` and ``frequency_hz`` of the least damped
    lateral mode (the stationary branch: amplitude 0, stable where the growth rate is < 0);
    ``branch`` the hunting branch of the ramp-down.
    """

    linear_critical_speed_m_s: float | None
    hopf_frequency_hz: float | None
    nonlinear_critical_speed_m_s: float | None
    scan_speed_m_s: Array
    growth_rate_per_s: Array
    frequency_hz: Array
    branch: BifurcationBranch


def analyse_stability(
    model: Vehicle,
    *,
    speeds_m_s: Array | None = None,
    ramp_m_s2: float = -0.5,
    start_speeds_m_s: tuple[float, ...] | None = None,
) -> StabilityResult:
    """Hopf point from the eigenvalue scan, then the fold from a ramp-down of the hunting branch.

    The ramp starts at the first of ``start_speeds_m_s`` (default: the Hopf speed, then 10 %, 20 %,
    … lower; or the top of the scan if stable) at which the kicked motion settles on a hunting
    cycle without climbing a flange.
    """
    speeds = np.linspace(10.0, 250.0, 25) if speeds_m_s is None else np.asarray(speeds_m_s)
    v_lin, f_lin, growth, frequency = linear_critical_speed(model, speeds)
    top = v_lin if v_lin is not None else float(speeds[-1])
    starts = start_speeds_m_s or tuple(top * (1.0 - 0.1 * k) for k in range(8))
    branch = BifurcationBranch(
        speed_m_s=np.zeros(0), amplitude_m=np.zeros(0), fold_speed_m_s=None,
        start_speed_m_s=starts[0], stop_reason='not run',
    )  # fmt: skip
    for start in starts:
        if start <= 12.0:
            break
        branch = hunting_branch(model, start, ramp_m_s2=ramp_m_s2)
        if branch.stop_reason == 'completed' and branch.fold_speed_m_s is not None:
            break
    return StabilityResult(
        linear_critical_speed_m_s=v_lin, hopf_frequency_hz=f_lin,
        nonlinear_critical_speed_m_s=branch.fold_speed_m_s, scan_speed_m_s=speeds,
        growth_rate_per_s=growth, frequency_hz=frequency, branch=branch,
    )  # fmt: skip
