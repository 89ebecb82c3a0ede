"""Exact discretisation of linear time-invariant models driven by a sampled input.

For ẋ = A x + B u with u linear between samples (first-order hold), one step of length h is
x_{k+1} = Φ x_k + Γ1 u_k + Γ2 (u_{k+1} - u_k), where Φ, Γ1, Γ2 are blocks of one matrix exponential
of [[A h, B h, 0], [0, 0, 1], [0, 0, 0]] (Franklin, Powell & Workman, Digital Control of Dynamic
Systems, 3rd ed., §6.3.2). The result is exact for any stiffness — the 266 Hz Hertz contact mode of
a wheelset costs nothing at a 0.25 m sample spacing — and the only approximation is the linear
interpolation of the input between samples.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import expm

from sim_core.errors import SimulationError
from sim_core.validate import positive

__all__ = ['FirstOrderHold']


@dataclass(frozen=True, slots=True)
class FirstOrderHold:
    """Φ (n, n), Γ1 (n,), Γ2 (n,) of one step; see the module docstring."""

    Phi: NDArray[np.float64]
    G1: NDArray[np.float64]
    G2: NDArray[np.float64]

    @classmethod
    def of(cls, A: NDArray[np.float64], B: NDArray[np.float64], step_s: float) -> 'FirstOrderHold':
        """Discretise ẋ = A x + B u over a step of ``step_s`` seconds."""
        h = positive('step_s', step_s)
        n = A.shape[0]
        M = np.zeros((n + 2, n + 2))
        M[:n, :n] = A * h
        M[:n, n] = B * h
        M[n, n + 1] = 1.0
        E = expm(M)
        return cls(E[:n, :n], E[:n, n], E[:n, n + 1])

    def simulate(
        self, u: NDArray[np.float64], initial: NDArray[np.float64] | None = None
    ) -> NDArray[np.float64]:
        """States (len(u), n) for the input samples ``u``, from ``initial`` at sample 0 (rest
        if None): a run continues from its last sample with that sample's state and input
        first. Compiled (:mod:`sim_core.integrate.lti_kernel`); :meth:`simulate_reference` is the loop."""
        from sim_core.integrate.lti_kernel import hold_steps  # numba only when it is needed

        states = np.zeros((u.size, self.Phi.shape[0]))
        if initial is not None:
            states[0] = initial
        hold_steps(self.Phi, self.G1, self.G2, np.ascontiguousarray(u, dtype=np.float64), states)
        return _finite(states)

    def simulate_reference(
        self, u: NDArray[np.float64], initial: NDArray[np.float64] | None = None
    ) -> NDArray[np.float64]:
        """:meth:`simulate` as a Python loop over the steps (the reference)."""
        states = np.zeros((u.size, self.Phi.shape[0]))
        x = np.zeros(self.Phi.shape[0]) if initial is None else np.array(initial, dtype=np.float64)
        states[0] = x
        for k in range(u.size - 1):
            x = self.Phi @ x + self.G1 * u[k] + self.G2 * (u[k + 1] - u[k])
            states[k + 1] = x
        return _finite(states)


def _finite(states: NDArray[np.float64]) -> NDArray[np.float64]:
    if not np.all(np.isfinite(states)):
        raise SimulationError('the linear model diverged (non-finite state)')
    return states
