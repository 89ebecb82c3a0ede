"""Stability of the nonlinear wheelset: linear (Hopf) and nonlinear (fold) critical speeds.

*Linear critical speed.* :func:`linearise` differentiates
:func:`~sim_core.nonlinear_wheelset.reference_rhs` numerically (central differences, step 1e-7)
at the equilibrium on straight track, A = ∂f/∂x (4 × 4); the lowest speed where the largest
Re λ of A crosses zero is the Hopf point (a scan every 5 m/s, then bisection).

*Nonlinear critical speed* (:func:`hunting_branch`): as for the half car
(:mod:`sim_core.stability`), the wheelset is started displaced at a speed where it hunts, settles,
and the speed is then ramped down slowly with the compiled run; the amplitude (max - min)/2 of y
over windows of ``window_m`` is recorded against speed and the branch's collapse onto the
equilibrium is the fold. The ramp lags behind the branch (a faster ramp reports a lower fold).

References: True & Kaas-Petersen (1983), VSD 12 suppl.; True & Christiansen (seed 002);
Meijaard (seed 000) eqs. 28-30.
"""

import math

import numpy as np
from numpy.typing import NDArray

from sim_core.errors import SimulationError
from sim_core.nonlinear_wheelset import NonlinearWheelset, reference_rhs
from sim_core.nonlinear_wheelset_fast import simulate_fast
from sim_core.stability import BifurcationBranch, validate_ramp
from sim_core.track.sinusoidal import SinusoidalTrack
from sim_core.validate import positive

__all__ = ['equilibrium', 'hunting_branch', 'linear_critical_speed', 'linearise']

Array = NDArray[np.float64]


def equilibrium(model: NonlinearWheelset, speed_m_s: float) -> Array:
    """Stationary state (4,) on straight track: ÿ = ψ̈ = 0 at rest relative to the track."""
    from scipy.optimize import root

    speed = positive('speed_m_s', speed_m_s)

    def residual(v: Array) -> Array:
        f = reference_rhs(
            model, np.array([v[0] * 1e-4, v[1] * 1e-4, 0.0, 0.0]), 0.0, speed, (0, 0)
        )
        return np.asarray(f[2:] * 1e-3, dtype=np.float64)

    solution = root(residual, np.zeros(2), method='hybr', options={'xtol': 1e-13})
    if np.max(np.abs(residual(solution.x))) > 1e-9:
        raise SimulationError(f'wheelset equilibrium not found: {solution.message}')
    return np.array([solution.x[0] * 1e-4, solution.x[1] * 1e-4, 0.0, 0.0])


def linearise(model: NonlinearWheelset, speed_m_s: float) -> tuple[Array, Array]:
    """(A (4, 4), x_eq (4,)): central-difference Jacobian (step 1e-7) at :func:`equilibrium`."""
    x_eq = equilibrium(model, speed_m_s)
    A = np.zeros((4, 4))
    for j in range(4):
        dx = np.zeros(4)
        dx[j] = 1e-7
        plus = reference_rhs(model, x_eq + dx, 0.0, speed_m_s, (0.0, 0.0))
        minus = reference_rhs(model, x_eq - dx, 0.0, speed_m_s, (0.0, 0.0))
        A[:, j] = (plus - minus) / 2e-7
    return A, x_eq


def linear_critical_speed(
    model: NonlinearWheelset, upper_m_s: float = 400.0, tol_m_s: float = 1e-3
) -> float:
    """Lowest speed where an eigenvalue of :func:`linearise` crosses Re λ = 0 [m/s] (inf: none).

    A scan every 5 m/s from 5 m/s to ``upper_m_s``, then bisection.
    """

    def growth(v: float) -> float:
        return float(np.max(np.linalg.eigvals(linearise(model, v)[0]).real))

    speeds = np.arange(5.0, positive('upper_m_s', upper_m_s) + 1e-9, 5.0)
    unstable = [v for v in speeds if growth(float(v)) > 0.0]
    if not unstable:
        return math.inf
    high = float(unstable[0])
    low = high - 5.0
    if low <= 0.0:
        return high
    while high - low > tol_m_s:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if growth(mid) > 0.0 else (mid, high)
    return 0.5 * (low + high)


def hunting_branch(
    model: NonlinearWheelset,
    start_speed_m_s: float,
    *,
    end_speed_m_s: float = 20.0,
    ramp_m_s2: float = -0.5,
    kick_m: float = 0.005,
    settle_s: float = 4.0,
    window_m: float = 20.0,
    collapse_amplitude_m: float = 2e-4,
    spacing_m: float = 0.1,
) -> BifurcationBranch:
    """Amplitude of y against speed down a ramp from a settled hunting motion (module docstring).

    Starts at rest ``kick_m`` to the left at ``start_speed_m_s``, settles for ``settle_s``, then
    ramps at ``ramp_m_s2`` (< 0) to ``end_speed_m_s``. The fold is the mean speed of the last
    hunting window and the first of three windows in a row below ``collapse_amplitude_m``.
    """
    v0 = validate_ramp(start_speed_m_s, ramp_m_s2, end_speed_m_s)
    straight = SinusoidalTrack(alignment_amplitude_m=0.0, gauge_amplitude_m=0.0)
    kwargs = {'spacing_m': spacing_m, 'rtol': 1e-6, 'atol': 1e-9}
    settle = simulate_fast(
        model, straight, speed_m_s=v0, distance_m=v0 * settle_s,
        x0=np.array([kick_m, 0.0, 0.0, 0.0]), **kwargs,  # type: ignore[arg-type]
    )  # fmt: skip
    empty = np.zeros(0)
    if not settle.completed:
        return BifurcationBranch(
            speed_m_s=empty, amplitude_m=empty, fold_speed_m_s=None, start_speed_m_s=v0,
            stop_reason=settle.stop_reason,
        )  # fmt: skip
    ramp = simulate_fast(
        model, straight, speed_m_s=v0, distance_m=(end_speed_m_s**2 - v0**2) / (2 * ramp_m_s2),
        x0=settle.states[-1], accel_m_s2=ramp_m_s2, **kwargs,  # type: ignore[arg-type]
    )  # fmt: skip
    rows = max(round(window_m / spacing_m), 2)
    n = ramp.s_m.size // rows
    lateral = ramp.states[: n * rows, 0].reshape(n, rows)
    speed = ramp.speed_m_s[: n * rows].reshape(n, rows).mean(axis=1)
    amplitude = 0.5 * (lateral.max(axis=1) - lateral.min(axis=1))
    hunting = amplitude >= collapse_amplitude_m
    fold = None
    if n and hunting[0]:
        for j in range(1, n - 2):
            if not np.any(hunting[j : j + 3]):
                fold = 0.5 * float(speed[j - 1] + speed[j])
                break
    return BifurcationBranch(
        speed_m_s=speed, amplitude_m=amplitude, fold_speed_m_s=fold, start_speed_m_s=v0,
        stop_reason=ramp.stop_reason, ramp_fold_speed_m_s=fold,
    )  # fmt: skip
