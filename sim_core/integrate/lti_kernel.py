"""The compiled step loop of :meth:`sim_core.integrate.lti.FirstOrderHold.simulate`.

x_{k+1} = Φ x_k + Γ1 u_k + Γ2 (u_{k+1} - u_k), written out element by element in the order of
the Python loop (Φ x first, then the input terms), so it agrees with
:meth:`~sim_core.integrate.lti.FirstOrderHold.simulate_reference` to rounding.
"""

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ['hold_steps']


@njit(cache=True)
def hold_steps(
    phi: NDArray[np.float64],
    g1: NDArray[np.float64],
    g2: NDArray[np.float64],
    u: NDArray[np.float64],
    states: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """Fill ``states`` (len(u), n) from its row 0 (the initial state) for the inputs ``u``."""
    n = phi.shape[0]
    for k in range(u.size - 1):
        step = u[k + 1] - u[k]
        for i in range(n):
            total = 0.0
            for j in range(n):
                total += phi[i, j] * states[k, j]
            states[k + 1, i] = total + g1[i] * u[k] + g2[i] * step
