"""Nonlinear model-based inversion: fit the track of a window by least squares against the half car.

Measurement (:class:`~inverse.nonlinear_window.AxleMeasurement`): the leading wheelset's absolute
lateral displacement y_k and yaw ψ_k at s_k on a uniform grid over a window [s_a, s_a + L] of a
few kinematic wavelengths, with white noise of known std σ_y, σ_ψ (never displacement relative to
the rails, DESIGN.md). Track family (:mod:`inverse.nonlinear_window`): alignment and/or gauge as
sinusoids p₀ sin κ(s - s_c) + p₁ cos κ(s - s_c), ... about the window centre s_c, with the
wavelength λ = 2π/κ as the last parameter, so P = 2 (components) + 1.

Candidate wavelengths start the fits: λ* of the measurement's strongest line, λ*/2 and 2λ*
(:func:`~inverse.nonlinear_window.candidate_wavelengths`), because the half car answers gauge
forcing 2:1 (seed 002, Figs. 6-7: the response has twice the forcing wavelength) and a symmetric
vehicle's answer to an offset gauge has a strong second harmonic; λ is then fitted, since a
0.1 % error in λ already shifts a 2 mm response by 0.05 mm at the window's ends. Without a
significant line (the wheelset does not respond) λ must be given or ``fallback_wavelengths_m``
are tried.

Simulation of p: the window's sinusoids extended periodically *before* the window, ramped in
over ``ramp_m`` (SinusoidalTrack's run-in window) and run ``settle_m`` before the window starts,
from the straight-track static equilibrium with the leading wheelset displaced by
``initial_offset_m``. Below the critical speed the transient decays (seed 002's vehicle at
30 m/s: to 4e-6 m of a 7 mm response after 140 m with a 20 m ramp), so the unknown initial
vehicle state need not be fitted; the small offset makes the run settle on an attractor, not on
a symmetric solution that is unstable (parametric resonance) and only exact symmetry preserves.
Where attractors coexist this picks one (a limitation the χ² consistency check exposes).

Objective (normalised residuals, N = 2n):

    r(p) = [(y_sim(s_k; p) - y_k)/σ_y, (ψ_sim(s_k; p) - ψ_k)/σ_ψ]_k,   C(p) = ½ Σ r_i²,

minimised by scipy's trust-region reflective ``least_squares`` (|amplitudes| ≤ max_amplitude_m,
λ within ±10 % of its candidate; forward differences with 1 µm and 1e-4 λ steps) from several
starts per candidate: zero, the measured sinusoid as alignment (a wheelset follows long
wavelengths), that with a random gauge, and random points of ``np.random.default_rng(seed)``;
the straight track p = 0 (seed 002's "the track is perfect") is evaluated as one more solution
(start -1, not fitted). A run that derails or lifts a wheel gives ``FAILED_RESIDUAL`` for each
sample it did not reach. Uncertainty and verdict: :mod:`inverse.nonlinear_verdict`. Every
simulator call is counted.
"""

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares

from inverse.nonlinear_verdict import (
    InversionError,
    InversionResult,
    Solution,
    covariance_std,
    judge,
)
from inverse.nonlinear_window import (
    COMPONENTS,
    AxleMeasurement,
    candidate_wavelengths,
    parameter_names,
    positive_number,
    sinusoid_fit,
)
from sim_core.half_car import STATE_NAMES, HalfCarModel, static_equilibrium
from sim_core.track.sinusoidal import SinusoidalTrack

__all__ = ['FAILED_RESIDUAL', 'InversionOptions', 'WindowProblem', 'invert_window']

Array = NDArray[np.float64]

#: Normalised residual of a sample a derailed or stopped run did not reach.
FAILED_RESIDUAL = 1e3
_LATERAL, _YAW = STATE_NAMES.index('wheelset_1/lateral'), STATE_NAMES.index('wheelset_1/yaw')
_STEP_M = 1e-6  # finite-difference step of the amplitudes: 1 µm
_STEP_WAVELENGTH = 1e-4  # and of λ, relative
_LAMBDA_RANGE = 0.1  # λ stays within ±10 % of its candidate


@dataclass(frozen=True, slots=True, kw_only=True)
class InversionOptions:
    """Window, run-in, multi-start and verdict settings (module docstrings).

    ``tolerance_m`` and ``wavelength_tolerance`` (relative) are the physical resolution of
    criterion (2); ``max_std_m`` and ``max_wavelength_std`` (relative) the largest std of a
    determined amplitude and λ; ``confidence`` 1 - α of criterion (1).
    """

    window_m: float = 40.0
    settle_m: float = 140.0
    ramp_m: float = 20.0
    initial_offset_m: float = 1e-4
    components: tuple[str, ...] = COMPONENTS
    starts: int = 4
    max_amplitude_m: float = 0.01
    tolerance_m: float = 5e-4
    wavelength_tolerance: float = 0.01
    max_std_m: float = 1e-3
    max_wavelength_std: float = 0.02
    confidence: float = 0.95
    line_false_alarm: float = 0.01
    fallback_wavelengths_m: tuple[float, ...] = (5.0, 10.0, 20.0)
    max_nfev: int = 20
    rtol: float = 1e-7
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ('window_m', 'settle_m', 'ramp_m', 'max_amplitude_m', 'tolerance_m'):
            positive_number(name, getattr(self, name))
        for name in ('max_std_m', 'rtol', 'wavelength_tolerance', 'max_wavelength_std'):
            positive_number(name, getattr(self, name))
        if not (math.isfinite(self.initial_offset_m) and 0 <= self.initial_offset_m < 1e-3):
            raise InversionError(
                f'initial_offset_m must be in [0, 1e-3) m, got {self.initial_offset_m!r}'
            )
        if self.ramp_m > self.settle_m:
            raise InversionError(f'ramp_m must be <= settle_m, got {self.ramp_m!r}')
        if not self.components or set(self.components) - set(COMPONENTS):
            raise InversionError(
                f'components must be a non-empty subset of {COMPONENTS}, got {self.components!r}'
            )
        if len(set(self.components)) != len(self.components):
            raise InversionError(f'components must not repeat, got {self.components!r}')
        if self.max_amplitude_m > 0.02:
            raise InversionError(f'max_amplitude_m must be <= 0.02 m, got {self.max_amplitude_m}')
        for name in ('confidence', 'line_false_alarm'):
            if not 0.0 < getattr(self, name) < 1.0:
                raise InversionError(f'{name} must be in (0, 1), got {getattr(self, name)!r}')
        for name in ('starts', 'max_nfev', 'seed'):
            value, least = getattr(self, name), int(name != 'seed')
            if isinstance(value, bool) or not isinstance(value, int) or value < least:
                raise InversionError(f'{name} must be an integer >= {least}, got {value!r}')
        for value in self.fallback_wavelengths_m:
            positive_number('fallback_wavelengths_m', value)

    @property
    def names(self) -> tuple[str, ...]:
        """Parameter names in vector order (the last is wavelength_m)."""
        return parameter_names(self.components)


@dataclass(eq=False)
class WindowProblem:
    """Residual of one window against the half car; ``calls`` counts simulator runs."""

    model: HalfCarModel
    measurement: AxleMeasurement
    options: InversionOptions
    s_start_m: float
    calls: int = 0
    _x0: Array = field(init=False, repr=False)
    _rows: slice = field(init=False, repr=False)
    _n: int = field(init=False, repr=False)
    _pre: int = field(init=False, repr=False)

    def __post_init__(self) -> None:
        m, opt = self.measurement, self.options
        n_window = round(opt.window_m / m.spacing_m)
        if n_window < 20:
            raise InversionError(
                f'window_m must cover at least 20 samples of {m.spacing_m:g} m, got '
                f'{opt.window_m!r}'
            )
        first = int(np.searchsorted(m.s_m, self.s_start_m - 1e-6 * m.spacing_m))
        if first + n_window > m.s_m.size:
            raise InversionError(
                f'the window [{self.s_start_m:g}, {self.s_start_m + opt.window_m:g}] m is not '
                f'inside the measurement [{m.s_m[0]:g}, {m.s_m[-1]:g}] m'
            )
        self._rows, self._n = slice(first, first + n_window), int(n_window)
        self.s_start_m = float(m.s_m[first])
        self._pre = round(opt.settle_m / m.spacing_m)
        x0 = static_equilibrium(self.model, m.speed_m_s)
        x0[_LATERAL] += opt.initial_offset_m
        self._x0 = x0

    @property
    def n_residuals(self) -> int:
        """N = 2n: both channels over the window."""
        return 2 * (self._n)

    @property
    def s_centre_m(self) -> float:
        """The reference point s_c of the sinusoids: the window centre [m]."""
        return self.s_start_m + 0.5 * (self._n) * self.measurement.spacing_m

    def window(self) -> AxleMeasurement:
        """The measurement over the window."""
        return self.measurement.part(self._rows)

    def track(self, params_m: ArrayLike) -> SinusoidalTrack:
        """The simulated track: p over the window, extended periodically back to s' = 0."""
        p = np.asarray(params_m, dtype=np.float64)
        wavelength = float(p[-1])
        kappa = 2.0 * math.pi / wavelength
        # simulated distance s' = s - s_a + settle; the window centre is at s'_c
        centre = self._pre * self.measurement.spacing_m + (self.s_centre_m - self.s_start_m)
        values: dict[str, float] = {'alignment_amplitude_m': 0.0}
        for index, component in enumerate(self.options.components):
            sin_part, cos_part = p[2 * index], p[2 * index + 1]
            values[f'{component}_amplitude_m'] = math.hypot(sin_part, cos_part)
            values[f'{component}_phase_rad'] = math.atan2(cos_part, sin_part) - kappa * centre
            values[f'{component}_wavelength_m'] = wavelength
        return SinusoidalTrack(run_in_m=self.options.ramp_m, **values)

    def simulate(self, params_m: ArrayLike) -> tuple[Array, Array, bool]:
        """Simulated (y, ψ) over the window, NaN where the run did not reach; completed flag."""
        from sim_core.half_car_fast import simulate_fast  # numba only when it is needed

        m = self.measurement
        n = self._n
        self.calls += 1
        run = simulate_fast(
            self.model, self.track(params_m), speed_m_s=m.speed_m_s,
            distance_m=(self._pre + n - 1) * m.spacing_m, x0=self._x0, spacing_m=m.spacing_m,
            rtol=self.options.rtol,
        )  # fmt: skip
        rows = np.full((n, 2), math.nan)
        got = run.states[self._pre : self._pre + n][:, [_LATERAL, _YAW]]
        rows[: got.shape[0]] = got
        return rows[:, 0], rows[:, 1], run.completed

    def evaluate(self, params_m: ArrayLike) -> tuple[Array, bool]:
        """(r(p) (N,), completed): normalised misfit of y then ψ; FAILED_RESIDUAL where stopped."""
        m = self.measurement
        y, psi, completed = self.simulate(params_m)
        r = np.concatenate(
            [
                (y - m.lateral_m[self._rows]) / m.lateral_std_m,
                (psi - m.yaw_rad[self._rows]) / m.yaw_std_rad,
            ]
        )
        return np.asarray(np.where(np.isfinite(r), r, FAILED_RESIDUAL)), completed

    def residual(self, params_m: ArrayLike) -> Array:
        """r(p) (N,) of :meth:`evaluate`."""
        return self.evaluate(params_m)[0]

    def cost(self, params_m: ArrayLike) -> float:
        """C(p) = ½ Σ r²."""
        r = self.residual(params_m)
        return 0.5 * float(r @ r)

    def steps(self, params_m: Array) -> Array:
        """Forward-difference steps (P,): 1 µm for amplitudes, 1e-4 λ for λ."""
        steps = np.full(params_m.size, _STEP_M)
        steps[-1] = _STEP_WAVELENGTH * params_m[-1]
        return steps

    def jacobian(self, params_m: Array, r: Array) -> Array:
        """∂r/∂p (N, P) by forward differences from r = r(p) (P simulator calls)."""
        steps = self.steps(params_m)
        jac = np.empty((r.size, params_m.size))
        for k, h in enumerate(steps):
            shifted = params_m.copy()
            shifted[k] += h
            jac[:, k] = (self.residual(shifted) - r) / h
        return jac

    def solution(
        self, params_m: Array, candidate_m: float, start: int, evaluations: int, converged: bool
    ) -> Solution:
        """Fit statistics and the Jacobian uncertainty at ``params_m`` (P + 1 simulator calls)."""
        opt, m = self.options, self.measurement
        n = self._n
        r, completed = self.evaluate(params_m)
        std = covariance_std(self.jacobian(params_m, r))
        limit = np.full(params_m.size, opt.max_std_m)
        limit[-1] = opt.max_wavelength_std * params_m[-1]
        cost = 0.5 * float(r @ r)
        return Solution(
            candidate_m=candidate_m, params_m=params_m, std_m=std,
            determined=np.asarray(std <= limit), cost=cost,
            rms_residual=math.sqrt(2.0 * cost / r.size),
            rms_lateral_m=float(np.sqrt(np.mean(r[:n] ** 2))) * m.lateral_std_m,
            rms_yaw_rad=float(np.sqrt(np.mean(r[n:] ** 2))) * m.yaw_std_rad,
            start=start, evaluations=evaluations, converged=converged, completed=completed,
        )  # fmt: skip

    def fit(self, p0: Array) -> tuple[Array, int, bool]:
        """least_squares from p0 (λ last): (p, residual evaluations, converged)."""
        opt = self.options
        scale = np.full(p0.size, 1e-3)  # the optimiser works in mm and in ‰ of the candidate λ
        scale[-1] = 1e-3 * p0[-1]
        bound = np.full(p0.size, opt.max_amplitude_m) / scale
        lower, upper = -bound, bound.copy()
        lower[-1], upper[-1] = 1e3 * (1 - _LAMBDA_RANGE), 1e3 * (1 + _LAMBDA_RANGE)
        last: dict[str, Array] = {}

        def fun(x: Array) -> Array:
            last['x'], last['r'] = x.copy(), self.residual(x * scale)
            return last['r']

        def jac(x: Array) -> Array:
            cached = 'x' in last and np.array_equal(last['x'], x)
            r = last['r'] if cached else self.residual(x * scale)
            return np.asarray(self.jacobian(x * scale, r) * scale, dtype=np.float64)

        x0 = np.clip(p0 / scale, lower + 1e-9, upper - 1e-9)
        fit = least_squares(
            fun, x0, jac=jac, bounds=(lower, upper), method='trf', max_nfev=opt.max_nfev,
            xtol=1e-6, ftol=1e-8,
        )  # fmt: skip
        return np.asarray(fit.x * scale), int(fit.nfev), bool(fit.status > 0)


def _starts(problem: WindowProblem, wavelength_m: float, rng: np.random.Generator) -> list[Array]:
    """Deterministic starts (zero, measured sinusoid as alignment, that + gauge), then random."""
    opt = problem.options
    window = problem.window()
    _, measured = sinusoid_fit(
        window.s_m - problem.s_centre_m, [(window.lateral_m, window.lateral_std_m)], wavelength_m
    )
    size = 2 * len(opt.components)
    bound = 0.9 * opt.max_amplitude_m

    def random_pair() -> Array:
        amplitude = rng.uniform(0.2, 1.0) * bound / math.sqrt(2.0)
        phase = rng.uniform(0.0, 2.0 * math.pi)
        return np.array([amplitude * math.cos(phase), amplitude * math.sin(phase)])

    starts = [np.zeros(size)]
    if opt.components[0] == 'alignment':
        follow = np.zeros(size)
        follow[:2] = np.clip(measured, -bound, bound)
        starts.append(follow)
        if 'gauge' in opt.components:
            starts.append(np.concatenate([follow[:2], random_pair()]))
    while len(starts) < opt.starts:
        starts.append(np.concatenate([random_pair() for _ in opt.components]))
    return [np.append(p, wavelength_m) for p in starts[: opt.starts]]


def invert_window(
    model: HalfCarModel,
    measurement: AxleMeasurement,
    options: InversionOptions | None = None,
    *,
    s_start_m: float | None = None,
    wavelengths_m: tuple[float, ...] | None = None,
) -> InversionResult:
    """Fit the window's track from several starts per candidate wavelength; judge uniqueness.

    ``s_start_m`` defaults to the last ``window_m`` of the measurement; ``wavelengths_m`` to
    :func:`~inverse.nonlinear_window.candidate_wavelengths` of the window (the fallback grid if
    it has no significant line).
    """
    opt = options or InversionOptions()
    start = measurement.s_m[-1] - opt.window_m + 1e-9 if s_start_m is None else s_start_m
    problem = WindowProblem(model=model, measurement=measurement, options=opt, s_start_m=start)
    if wavelengths_m is not None:
        candidates = tuple(positive_number('wavelengths_m', w) for w in wavelengths_m)
        source = 'given'
    else:
        candidates = candidate_wavelengths(problem.window(), opt.line_false_alarm)
        source = 'spectrum'
        if not candidates:
            candidates, source = opt.fallback_wavelengths_m, 'fallback'
    if not candidates:
        raise InversionError('wavelengths_m must name at least one candidate wavelength')
    for w in candidates:
        if 2.0 * w > opt.window_m + 1e-9:
            raise InversionError(
                f'window_m = {opt.window_m!r} m is too short for wavelength {w:g} m (the window '
                'must hold two cycles)'
            )
    rng = np.random.default_rng(opt.seed)
    solutions = []
    for wavelength in candidates:
        for index, p0 in enumerate(_starts(problem, wavelength, rng)):
            p, nfev, converged = problem.fit(p0)
            solutions.append(problem.solution(p, wavelength, index, nfev, converged))
    straight = np.append(np.zeros(2 * len(opt.components)), candidates[0])
    solutions.append(problem.solution(straight, candidates[0], -1, 0, False))
    tolerance = np.full(straight.size, opt.tolerance_m)
    tolerance[-1] = opt.wavelength_tolerance * candidates[0]
    verdict = judge(
        solutions, opt.names, n_residuals=problem.n_residuals, confidence=opt.confidence,
        tolerance=tolerance,
    )  # fmt: skip
    return InversionResult(
        names=opt.names, s_start_m=problem.s_start_m, s_centre_m=problem.s_centre_m,
        window_m=opt.window_m, n_residuals=problem.n_residuals, wavelengths_m=candidates,
        wavelength_source=source, solutions=tuple(sorted(solutions, key=lambda s: s.cost)),
        verdict=verdict, simulator_calls=problem.calls,
    )  # fmt: skip
