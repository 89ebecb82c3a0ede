"""ROS34PW2 pieces (sim_core.integrate.rosw) on problems with closed-form solutions."""

import numpy as np
import pytest
from numba import njit

from sim_core.integrate import rosw as rw


def test_tableau_satisfies_the_order_conditions_of_order_three() -> None:
    # Rosenbrock order conditions (Hairer & Wanner IV.7, table 7.1) with β = α + Γ
    t = rw.tableau()
    b, alpha, gamma = t['b'], t['alpha'], t['gamma']
    beta = alpha + gamma
    a_i = alpha.sum(axis=1)
    beta_i = (beta - np.diag(np.diag(gamma))).sum(axis=1)  # Σ_{j<i} β_ij
    g = rw.GAMMA
    assert b.sum() == pytest.approx(1.0, abs=1e-14)
    assert b @ beta_i == pytest.approx(0.5 - g, abs=1e-14)
    assert b @ a_i**2 == pytest.approx(1.0 / 3.0, abs=1e-14)
    lower = beta - np.diag(np.diag(beta))
    assert b @ lower @ beta_i == pytest.approx(1.0 / 6.0 - g + g * g, abs=1e-14)
    # the embedded solution has order 2, and is not the solution itself
    assert t['b_hat'].sum() == pytest.approx(1.0, abs=1e-14)
    assert t['b_hat'] @ beta_i == pytest.approx(0.5 - g, abs=1e-14)
    assert np.max(np.abs(t['e'])) > 0.01


@njit
def _run(
    lam: float, omega: float, w_scale: float, n_steps: int, t_end: float
) -> tuple[float, float]:
    """Prothero–Robinson-like system with a closed form, fixed steps, W = w_scale J.

    x1' = λ (x1 - sin ωt) + ω cos ωt (stiff for λ << 0; x1 = sin ωt exactly),
    x2' = x3, x3' = -x2 (a non-stiff oscillator; x2 = cos t, x3 = -sin t) coupled into x1 by
    nothing: the block is x1 alone (a 1 × 1 'block' with n_q = 0), x2 and x3 are explicit.
    Returns the errors of x1 and of (x2, x3) at t_end.
    """
    n = 3
    x = np.array([0.0, 1.0, 0.0])
    index = np.zeros((1, 1), dtype=np.int64)
    jac = np.full((1, 1, 1), w_scale * lam)
    lu = np.zeros((1, 1, 1))
    piv = np.zeros((1, 1), dtype=np.int64)
    u = np.zeros((rw.N_STAGES, n))
    xs, f, f_t, right = np.empty(n), np.empty(n), np.zeros(n), np.empty(n)
    x_new, err = np.empty(n), np.empty(n)
    h = t_end / n_steps
    t = 0.0
    for _ in range(n_steps):
        f_t[0] = w_scale * (-lam * omega * np.cos(omega * t) - omega * omega * np.sin(omega * t))
        rw.factor_blocks(jac, 0, h, lu, piv)
        for stage in range(rw.N_STAGES):
            dt = rw.stage_state(x, u, stage, h, xs)
            ts = t + dt
            f[0] = lam * (xs[0] - np.sin(omega * ts)) + omega * np.cos(omega * ts)
            f[1] = xs[2]
            f[2] = -xs[1]
            rw.stage_rhs(f, f_t, u, stage, h, right)
            rw.solve_blocks(jac, 0, lu, piv, index, h, right, u[stage])
        rw.combine(x, u, x_new, err)
        x[:] = x_new
        t += h
    return abs(x[0] - np.sin(omega * t)), np.hypot(x[1] - np.cos(t), x[2] + np.sin(t))


def test_non_stiff_errors_fall_with_the_third_power_of_the_step() -> None:
    coarse = _run(-1.0, 2.0, 1.0, 40, 4.0)
    fine = _run(-1.0, 2.0, 1.0, 80, 4.0)
    for e_coarse, e_fine in zip(coarse, fine, strict=True):
        assert 2.0**2.8 < e_coarse / e_fine < 2.0**3.3


def test_order_three_holds_with_a_wrong_w_matrix() -> None:
    # the W-method property: W = 0.5 J (a stale or partial Jacobian) keeps the order
    coarse = _run(-1.0, 2.0, 0.5, 40, 4.0)[0]
    fine = _run(-1.0, 2.0, 0.5, 80, 4.0)[0]
    assert 2.0**2.8 < coarse / fine < 2.0**3.3


def test_stiff_component_is_stable_and_accurate_far_beyond_explicit_limits() -> None:
    # λ h = -1e4 · 0.05 = -500: an explicit method would blow up; L-stability damps the
    # transient and the smooth solution is followed
    e_stiff, e_oscillator = _run(-1e4, 2.0, 1.0, 80, 4.0)
    assert e_stiff < 1e-4
    assert e_oscillator < 1e-4


def test_factorisation_matches_a_dense_solve_of_a_second_order_block() -> None:
    rng = np.random.default_rng(3)
    n_q, size = 2, 5  # q (2), v (2), r (1)
    jac = np.zeros((1, size, size))
    jac[0, :n_q, n_q : 2 * n_q] = np.eye(n_q)
    jac[0, n_q:] = rng.normal(size=(size - n_q, size)) * 50.0
    h = 3e-3
    lu = np.zeros((1, size - n_q, size - n_q))
    piv = np.zeros((1, size - n_q), dtype=np.int64)
    assert rw.factor_blocks(jac, n_q, h, lu, piv)
    index = np.array([[0, 1, 2, 3, 4]], dtype=np.int64)
    rhs = np.append(rng.normal(size=size), 7.0)  # a sixth state outside the block
    out = np.empty(size + 1)
    rw.solve_blocks(jac, n_q, lu, piv, index, h, rhs, out)
    matrix = np.eye(size) / (h * rw.GAMMA) - jac[0]
    np.testing.assert_allclose(out[:size], np.linalg.solve(matrix, rhs[:size]), rtol=1e-10)
    assert out[size] == pytest.approx(h * rw.GAMMA * 7.0)


def test_hermite_is_exact_for_cubics() -> None:
    t0, h = 0.3, 0.7
    p = np.polynomial.Polynomial([0.2, -1.0, 0.5, 2.0])
    dp = p.deriv()
    x0, x1 = np.array([p(t0)]), np.array([p(t0 + h)])
    f0, f1 = np.array([dp(t0)]), np.array([dp(t0 + h)])
    out = np.empty(1)
    for theta in (0.0, 0.25, 0.6, 1.0):
        rw.hermite(x0, f0, x1, f1, h, theta, out, 0)
        assert out[0] == pytest.approx(p(t0 + theta * h), abs=1e-13)
