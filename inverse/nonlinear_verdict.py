"""Statistics of the nonlinear inversion: uncertainty at a solution and the non-uniqueness verdict.

Residuals are normalised by the known noise, r_i = (simulated_i - measured_i)/σ_i, so with the
true track and Gaussian white noise χ² = Σ r_i² = 2C follows the χ² distribution with N degrees of
freedom (N residuals), and 2C_min at the least-squares solution χ²(N - P) for P parameters.

Uncertainty (Gauss–Newton, Press et al., Numerical Recipes, 3rd ed., §15.5 and §15.6):

    Σ = (JᵀJ)⁻¹ = V S⁻² Vᵀ,    J = U S Vᵀ,    σ_k = sqrt(Σ_kk)

with J = ∂r/∂p at the solution. A singular value below ``RCOND`` s_max is a direction the data do
not constrain: every parameter with a component along it gets σ_k = ∞. An amplitude with
σ_k > ``max_std_m`` (λ: σ_λ > ``max_wavelength_std`` λ) is *not determined* by the measurement.
The σ are local (linearised): on a flat valley of C they only say that the data do not fix the
parameter, not how far the valley reaches; the multi-start alternatives show that.

Acceptable solutions: the joint confidence region of all P parameters at level 1 - α is
{p : 2(C(p) - C*) ≤ Δ}, Δ = F⁻¹_{χ²(P)}(1 - α) (Numerical Recipes eq. 15.6.5, Wilks' theorem),
so a solution j is *as good as the best within the noise* if

    2 (C_j - C*) ≤ Δ.                                                        (1)

The wavelength is one of the P parameters, so fits started from different candidate
wavelengths are points of one model and (1) compares them all. The best fit itself is
*consistent with the noise* if 2C* ≤ F⁻¹_{χ²(N-P)}(1 - α); if not, no track of the family
explains the measurement (another wavelength content, another attractor) and the σ are optimistic.

Distinct solutions: j and l are the same solution unless some parameter differs by more than
both a physical tolerance and three standard deviations,

    |p_jk - p_lk| > max(tol_k, 3 max(σ_jk, σ_lk))    for some k,              (2)

where for a parameter not determined at j or l only the tolerance counts: its σ says nothing
about how far apart the two tracks are, only that the data cannot tell them apart. Two straight
tracks (every amplitude within its tolerance of zero) are one solution whatever their λ.

The inversion is *unique* when exactly one distinct solution satisfies (1) and every parameter of
the best one is determined; otherwise ``unique = False`` and the distinct acceptable solutions are
the alternatives.
"""

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from inverse.errors import EstimatorError

__all__ = [
    'RCOND',
    'InversionError',
    'InversionResult',
    'Solution',
    'Verdict',
    'chi2_thresholds',
    'covariance_std',
    'distinct',
    'judge',
]

Array = NDArray[np.float64]


class InversionError(EstimatorError):
    """The nonlinear inversion was configured or fed wrongly."""


#: Relative singular-value floor below which a direction of JᵀJ counts as unconstrained.
RCOND = 1e-6


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class Solution:
    """One fit: parameters (P,) [m] (the last is λ), their std (P,) [m], cost and statistics.

        ``cost`` is C = ½ Σ r²; ``rms_residual`` sqrt(2C/N) (1 for a fit at the noise level);
        ``rms_lateral_m`` and ``rms_yaw_rad`` the rms of simulated − measured per channel;
        ``determined`` (P,) whether σ_k is below its limit; ``candidate_m`` the wavelength the fit
    started from; ``start`` the index of its starting point (-1: the straight track, not fitted).
    """

    candidate_m: float
    params_m: Array
    std_m: Array
    determined: NDArray[np.bool_]
    cost: float
    rms_residual: float
    rms_lateral_m: float
    rms_yaw_rad: float
    start: int
    evaluations: int
    converged: bool
    completed: bool

    @property
    def chi2(self) -> float:
        """χ² = 2C."""
        return 2.0 * self.cost


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class Verdict:
    """Non-uniqueness verdict over all solutions (module docstring, criteria (1) and (2))."""

    unique: bool
    alternatives: tuple[Solution, ...]
    not_determined: tuple[str, ...]
    delta_chi2: float
    consistency_limit: float
    consistent: bool


def chi2_thresholds(n_residuals: int, n_params: int, confidence: float) -> tuple[float, float]:
    """(Δ of criterion (1), χ²(N - P) quantile of the goodness-of-fit check)."""
    from scipy import stats  # scipy.stats is slow to import; only a fit needs it

    delta = float(stats.chi2.ppf(confidence, n_params))
    limit = float(stats.chi2.ppf(confidence, max(n_residuals - n_params, 1)))
    return delta, limit


def covariance_std(jacobian: Array) -> Array:
    """σ_k = sqrt(diag (JᵀJ)⁻¹) from the SVD of J (N, P); ∞ along unconstrained directions."""
    j = np.asarray(jacobian, dtype=np.float64)
    if j.ndim != 2 or not np.all(np.isfinite(j)):
        return np.full(j.shape[-1], math.inf)
    _, s, vt = np.linalg.svd(j, full_matrices=False)
    if s.size == 0 or s[0] == 0.0:
        return np.full(j.shape[1], math.inf)
    var = np.zeros(j.shape[1])
    for value, v in zip(s, vt, strict=True):
        weight = v * v
        if value <= RCOND * s[0]:
            var[weight > 1e-12] = math.inf  # a component along an unconstrained direction
        else:
            var += weight / (value * value)
    return np.asarray(np.sqrt(var), dtype=np.float64)


def _straight(sol: Solution, tolerance: Array) -> bool:
    """All amplitudes (every parameter but the last, λ) within their tolerance of zero."""
    return bool(np.all(np.abs(sol.params_m[:-1]) <= tolerance[:-1]))


def distinct(a: Solution, b: Solution, tolerance: Array) -> bool:
    """Criterion (2) with per-parameter tolerances (P,); two straight tracks are one solution."""
    if _straight(a, tolerance) and _straight(b, tolerance):
        return False  # λ of a zero-amplitude sinusoid means nothing
    both = a.determined & b.determined
    sigma = np.where(both, 3.0 * np.maximum(a.std_m, b.std_m), 0.0)
    return bool(np.any(np.abs(a.params_m - b.params_m) > np.maximum(tolerance, sigma)))


def judge(
    solutions: list[Solution],
    names: tuple[str, ...],
    *,
    n_residuals: int,
    confidence: float,
    tolerance: Array,
) -> Verdict:
    """Acceptable (1), distinct (2) solutions and the unique flag; ``solutions`` non-empty.

    The parameter vectors end with the wavelength; it is not reported as undetermined when the
    best solution is the straight track.
    """
    ordered = sorted(solutions, key=lambda sol: sol.cost)
    best = ordered[0]
    delta, limit = chi2_thresholds(n_residuals, best.params_m.size, confidence)
    acceptable = [sol for sol in ordered if sol.chi2 - best.chi2 <= delta]
    alternatives: list[Solution] = []
    for sol in acceptable:
        if all(distinct(sol, kept, tolerance) for kept in alternatives):
            alternatives.append(sol)
    flags = best.determined.copy()
    if _straight(best, tolerance):
        flags[-1] = True
    not_determined = tuple(n for n, ok in zip(names, flags, strict=True) if not ok)
    return Verdict(
        unique=len(alternatives) == 1 and not not_determined,
        alternatives=tuple(alternatives),
        not_determined=not_determined,
        delta_chi2=delta,
        consistency_limit=limit,
        consistent=best.chi2 <= limit,
    )


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class InversionResult:
    """All solutions, the verdict and the cost of the run (simulator calls)."""

    names: tuple[str, ...]
    s_start_m: float
    s_centre_m: float
    window_m: float
    n_residuals: int
    wavelengths_m: tuple[float, ...]
    wavelength_source: str
    solutions: tuple[Solution, ...]
    verdict: Verdict
    simulator_calls: int

    @property
    def unique(self) -> bool:
        """True if one distinct solution explains the data and all its parameters are determined."""
        return self.verdict.unique

    @property
    def best(self) -> Solution:
        """The solution of least cost."""
        return self.verdict.alternatives[0]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary (∞ std as null)."""

        def number(value: float) -> float | None:
            return float(value) if math.isfinite(value) else None

        def entry(sol: Solution) -> dict[str, Any]:
            return {
                'candidate_m': sol.candidate_m,
                'params_m': dict(zip(self.names, map(float, sol.params_m), strict=True)),
                'std_m': dict(zip(self.names, map(number, sol.std_m), strict=True)),
                'determined': dict(zip(self.names, map(bool, sol.determined), strict=True)),
                'cost': sol.cost,
                'chi2': sol.chi2,
                'rms_residual': sol.rms_residual,
                'rms_lateral_m': sol.rms_lateral_m,
                'rms_yaw_rad': sol.rms_yaw_rad,
                'start': sol.start,
                'converged': sol.converged,
                'completed': sol.completed,
            }

        v = self.verdict
        return {
            'unique': v.unique,
            'not_determined': list(v.not_determined),
            'consistent': v.consistent,
            'delta_chi2': v.delta_chi2,
            'consistency_limit': v.consistency_limit,
            'n_residuals': self.n_residuals,
            's_start_m': self.s_start_m,
            's_centre_m': self.s_centre_m,
            'window_m': self.window_m,
            'wavelengths_m': list(self.wavelengths_m),
            'wavelength_source': self.wavelength_source,
            'simulator_calls': self.simulator_calls,
            'alternatives': [entry(sol) for sol in v.alternatives],
            'solutions': [entry(sol) for sol in self.solutions],
        }
