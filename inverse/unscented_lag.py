"""Streaming fixed-lag form of the unscented smoother (``unscented``): the estimator node's
nonlinear estimator.

The filter is :class:`inverse.unscented.UnscentedFilter`, the one ``unscented_rts`` runs forward.
The fixed-lag smoother augments it with the alignments ℓ of the last L samples, as
:class:`inverse.kalman.KalmanEstimator` does for the linear filter (Anderson & Moore, Optimal
Filtering, 1979, §7.3): their means (L,), their variances (L,) and their cross-covariance with
the state, B = cov(z_k, ℓ) (n, L). The unscented step is the statistical linear regression
z_{k+1} ≈ F z_k + b + w with F = Cᵀ P_k⁻¹ (C the sigma points' cross-covariance of z_k and
z_{k+1}), the linearisation behind the unscented RTS gain G_k = C P⁻_{k+1}⁻¹ (Särkkä 2008).
P_k itself is singular (the prior puts the track's delay register on the alignment), so B is
carried as B = P M: a new lag slot enters with M's column e_a, a step maps M ← G_kᵀ M (then
P⁻_{k+1} M = C^T M = F B), an update leaves M alone (B ← (I − K H) B = P_k M), and ℓ moves by
K_ℓ = (H P⁻ M)ᵀ S⁻¹ times the innovation, its variances by diag(K_ℓ H P⁻ M). This is the RTS
smoother of the data received so far with ``unscented_rts``'s own gains: with a lag as long as
the record the two agree to rounding (``tests/inverse/test_unscented_lag.py``), and with a lag
of a few decay lengths of the posterior it matches ``unscented_rts`` over the whole record.

Why this form (measured on one core, n = 30 states, L = 80 samples = the 20 m default at
0.25 m): one push costs 554 µs on the S1002 half car (``bench/estimators.py``: ``unscented_push_us``,
15× real time at 120 samples per second), almost all of it the filter's 61 sigma points through
the reduced half car. Of the lag's 48 µs, 32 µs are the RTS gain's solve with P⁻, which any
smoother needs once per sample; the O(n² L) products are the other 17 µs (timeit on random
matrices of these sizes, load 4). The alternative, filter forward and every k samples an RTS
pass over the last L + k samples (so that each sample gets at least L of lag), costs (L + k)/k
backward steps of 8.9 µs each per sample (P^s = D + G P^s Gᵀ is O(n³)): 18 µs at k = L, less
than the lag only for k > 1.1 L, where its estimates come L to more than 2L samples late; it
also keeps L + k gains and D matrices (2 n² doubles each). Both cost a few per cent of the
filter; the augmented lag is chosen for its one constant delay (the node's ``delay_m``), no
stored history and estimates that are ``unscented_rts``'s arithmetic.

Accuracy against the batch smoother (``vmv run --offline`` with ``estimator.method:
unscented``): at 20 m the D1 NRMSE, 3–8 m band and ±2σ coverage equal ``unscented_rts``'s to the
third digit on both half-car cases (README); on 600 m of the S1002 case the RMS difference to
the batch estimate is 10 % of the alignment's RMS for the filter alone (L = 0), 1.8 % at 5 m,
0.5 % at 10 m, 0.2 % at 20 m and 0.08 % at 40 m.

A gap of m spacings is bridged by m predictions without a measurement (their gains composed;
the lag counts received samples). Bad input: what :func:`inverse.unscented_estimator.
unscented_params` refuses is refused when the estimator is built; a divergence (a non-finite
state, the posterior mean leaving the contact table) raises :class:`EstimatorError` with the
reason and the distance from :meth:`push`, nothing of that sample or later is returned, and
:meth:`flush` then returns nothing: the published estimate ends, never with NaN.
"""

import math
from collections import deque
from dataclasses import dataclass
from typing import NoReturn

import numpy as np
from numpy.typing import NDArray

from inverse.errors import EstimatorError
from inverse.kalman import grid_steps
from inverse.unscented import UnscentedFilter, UnscentedParams

__all__ = ['UnscentedEstimate', 'UnscentedLagEstimator']

Array = NDArray[np.float64]


@dataclass(frozen=True, slots=True, kw_only=True)
class UnscentedEstimate:
    """Estimate at the sample ``stamp_ns`` (as :class:`inverse.kalman.KalmanEstimate`):
    alignment and its posterior std [m], the measured vertical displacement as the level, the
    NIS of that sample's innovation; gauge not observable (NaN)."""

    stamp_ns: int
    s_m: float
    alignment_m: float
    level_m: float
    alignment_std_m: float
    nis: float
    gauge_m: float = math.nan
    gauge_std_m: float = math.nan


class UnscentedLagEstimator:
    """The unscented filter with fixed-lag smoothing over ``lag_samples`` samples.

    :meth:`push` returns the estimate of the sample L received samples back, stamped with that
    sample's stamp and distance (none while the lag fills); L = 0 is the causal filter.
    ``method`` names the estimator in its messages.
    """

    def __init__(self, params: UnscentedParams, lag_samples: int, method: str) -> None:
        if lag_samples < 0:
            raise EstimatorError(f'lag_samples must be >= 0, got {lag_samples!r}')
        self.params, self.lag, self.method = params, lag_samples, method
        self.filter: UnscentedFilter | None = None
        self._m = np.zeros(lag_samples)  # alignments of the last L samples, newest first
        self._var = np.zeros(lag_samples)  # their variances
        self._M: Array = np.zeros((0, lag_samples))  # their cross-covariance with z is P M
        self._meta: deque[tuple[int, float, float, float]] = deque()
        self._last: tuple[int, float] | None = None
        self.stopped = ''  # why the estimate ended, with the distance ('' while it runs)

    @property
    def delay_m(self) -> float:
        """Distance by which the estimate trails the measurement when there are no gaps [m]."""
        return self.lag * self.params.spacing_m

    def push(
        self, stamp_ns: int, s_m: float, lateral_m: float, yaw_rad: float, vertical_m: float
    ) -> list[UnscentedEstimate]:
        """Add one measured sample; returns the estimate it completes (none while filling the lag)."""
        if self.stopped:
            raise EstimatorError(self.stopped)
        if not all(math.isfinite(v) for v in (s_m, lateral_m, yaw_rad)):
            raise EstimatorError(f'non-finite sample at stamp {stamp_ns}')
        steps = grid_steps(self._last, stamp_ns, s_m, self.params.spacing_m)
        f = self.filter
        if f is None:
            f = self.filter = UnscentedFilter(self.params, lateral_m, yaw_rad)
            self._M = np.zeros((f.layout.n, self.lag))
        else:
            self._shift(f)
            for _ in range(steps):
                self._predict(f, s_m)
        HB = (f.H @ f.P) @ self._M  # H B before the update, (2, L)
        nis = f.update(lateral_m, yaw_rad)
        self._last = (stamp_ns, s_m)
        self._meta.append((stamp_ns, s_m, vertical_m, nis))
        a = f.layout.a
        if self.lag:
            K_l = HB.T @ f.S_inv  # gain of the lagged alignments, (L, 2)
            self._m += K_l @ f.innovation
            self._var -= np.einsum('ij,ji->i', K_l, HB)
        reason = f.failure()
        if not reason and not (np.all(np.isfinite(self._m)) and np.all(np.isfinite(self._var))):
            reason = 'the state became non-finite'
        if reason:
            self._stop(s_m, reason)
        if self.lag == 0:
            return [self._estimate(self._meta.popleft(), float(f.mean[a]), float(f.P[a, a]))]
        if len(self._meta) <= self.lag:
            return []
        return [self._estimate(self._meta.popleft(), float(self._m[-1]), float(self._var[-1]))]

    def flush(self) -> list[UnscentedEstimate]:
        """Estimates of the samples still inside the lag, smoothed with the data received
        (none after a divergence)."""
        f, pending = self.filter, list(self._meta)
        self._meta.clear()
        if f is None or self.stopped:
            return []
        a, out = f.layout.a, []
        for i, meta in enumerate(pending):
            newer = len(pending) - 1 - i  # samples received after this one
            if newer == 0:
                out.append(self._estimate(meta, float(f.mean[a]), float(f.P[a, a])))
            else:
                out.append(self._estimate(meta, float(self._m[newer - 1]), self._var[newer - 1]))
        return out

    def _shift(self, f: UnscentedFilter) -> None:
        """The newest filtered alignment joins the lag, the oldest (already emitted) leaves."""
        if not self.lag:
            return
        a, m, var, M = f.layout.a, self._m, self._var, self._M
        m[1:], var[1:], M[:, 1:] = m[:-1], var[:-1], M[:, :-1]
        m[0], var[0], M[:, 0] = f.mean[a], f.P[a, a], 0.0
        M[a, 0] = 1.0

    def _predict(self, f: UnscentedFilter, s_m: float) -> None:
        """One unscented step; the lag's M by the step's RTS gain, M ← Gᵀ M."""
        f.predict()
        if not self.lag:
            return
        try:
            G_t = np.linalg.solve(f.P, f.cross.T)  # Gᵀ = P⁻⁻¹ Cᵀ
        except np.linalg.LinAlgError:
            self._stop(s_m, 'the predicted covariance became singular')
        self._M = G_t @ self._M

    def _stop(self, s_m: float, reason: str) -> NoReturn:
        self._meta.clear()
        self.stopped = f'{self.method} stopped at s = {s_m:.1f} m: {reason}'
        raise EstimatorError(self.stopped)

    def _estimate(
        self, meta: tuple[int, float, float, float], alignment_m: float, variance: float
    ) -> UnscentedEstimate:
        stamp_ns, s_m, vertical_m, nis = meta
        return UnscentedEstimate(
            stamp_ns=stamp_ns,
            s_m=s_m,
            alignment_m=alignment_m,
            level_m=vertical_m,
            alignment_std_m=math.sqrt(max(variance, 0.0)),
            nis=nis,
        )
