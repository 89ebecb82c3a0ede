"""The Klingel inversion is exact for a kinematic wheelset; the raw baseline is not."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from inverse import EstimatorError, EstimatorParams, KinematicEstimator, estimate_batch
from inverse.kinematic import ConicityCurve

B, R0, GAMMA, SPACING = 0.75, 0.425, 0.15, 0.25
WAVELENGTHS = (5.0, 9.0, 14.0, 40.0)


def _centreline(s: np.ndarray) -> np.ndarray:
    ramp = np.minimum(s / 50.0, 1.0) ** 2
    return ramp * sum(0.001 * np.sin(2 * math.pi * s / w + w) for w in WAVELENGTHS)


def _kinematic_motion(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """y, ψ of a wheelset rolling without slip: y' = ψ, ψ' = -γ (y - y_c)/(b r0) (seed 000)."""
    solution = solve_ivp(
        lambda x, q: [q[1], -GAMMA * (q[0] - _centreline(np.array([x]))[0]) / (B * R0)],
        (s[0], s[-1]),
        [0.0, 0.0],
        t_eval=s,
        rtol=1e-11,
        atol=1e-14,
        method='DOP853',
    )
    # measured yaw ψ is dy/ds for rolling without lateral slip; return y and ψ
    return solution.y[0], solution.y[1]


@pytest.fixture(scope='module')
def motion() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    s = SPACING * np.arange(3200)
    y, psi = _kinematic_motion(s)
    return s, y, psi


def _params(method: str) -> EstimatorParams:
    return EstimatorParams(
        method=method,
        spacing_m=SPACING,
        contact_semi_distance_m=B,
        rolling_radius_m=R0,
        conicity=GAMMA,
    )


def test_kinematic_inversion_recovers_the_centreline(motion: tuple[np.ndarray, ...]) -> None:
    s, y, psi = motion
    estimate, _ = estimate_batch(_params('kinematic'), y, psi, 0 * y)
    inner = (s > 60) & (s < s[-1] - 20)
    truth = _centreline(s)
    assert np.abs(estimate - truth)[inner].max() < 0.005 * np.abs(truth[inner]).max()


def test_raw_baseline_misses_wavelengths_near_the_kinematic_one(
    motion: tuple[np.ndarray, ...],
) -> None:
    s, y, psi = motion
    raw, _ = estimate_batch(_params('raw'), y, psi, 0 * y)
    inner = (s > 60) & (s < s[-1] - 20)
    truth = _centreline(s)
    assert np.abs(raw - truth)[inner].max() > 0.3 * np.abs(truth[inner]).max()
    np.testing.assert_allclose(estimate_batch(_params('raw'), y, 0 * psi, 0 * y)[0], raw)


def test_streaming_estimator_equals_batch_and_keeps_stamps(motion: tuple[np.ndarray, ...]) -> None:
    s, y, psi = motion
    estimator = KinematicEstimator(_params('kinematic'))
    period = 8_333_333
    out = []
    for k in range(s.size):
        out += estimator.push(k * period, float(s[k]), float(y[k]), float(psi[k]), float(y[k] / 3))
    out += estimator.flush()
    assert [e.stamp_ns for e in out] == [k * period for k in range(s.size)]
    np.testing.assert_allclose([e.s_m for e in out], s)
    alignment, level = estimate_batch(_params('kinematic'), y, psi, y / 3)
    np.testing.assert_allclose([e.alignment_m for e in out], alignment, atol=1e-15)
    np.testing.assert_allclose([e.level_m for e in out], level, atol=1e-15)
    assert all(math.isnan(e.gauge_m) for e in out)
    assert estimator.delay_m == pytest.approx(
        estimator.params.design().half_length * SPACING + 1.0
    )


def test_samples_out_of_order_or_non_finite_are_refused() -> None:
    estimator = KinematicEstimator(_params('kinematic'))
    estimator.push(10, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(EstimatorError, match='increasing stamp order'):
        estimator.push(10, 0.25, 0.0, 0.0, 0.0)
    with pytest.raises(EstimatorError, match='non-finite sample'):
        estimator.push(20, 0.25, math.nan, 0.0, 0.0)


def test_bad_configuration_is_rejected() -> None:
    with pytest.raises(EstimatorError, match="method must be one of \\['kinematic', 'raw'\\]"):
        EstimatorParams(method='wiener')
    with pytest.raises(EstimatorError, match='conicity must be a finite number > 0'):
        EstimatorParams(conicity=0.0)


# --- conicity that depends on the amplitude -------------------------------------------------

GAMMA0, Y_REF = 0.05, 2e-3  # γe(ŷ) = γ0 (1 + ŷ/ŷ_ref): a profile that stiffens toward the flange


def _curve(window_m: float = 50.0) -> ConicityCurve:
    amplitude = np.linspace(1e-4, 8e-3, 80)
    return ConicityCurve(
        amplitude_m=amplitude, conicity=GAMMA0 * (1 + amplitude / Y_REF), window_m=window_m
    )


def _forced_kinematic(relative_m: float, wavelength_m: float, n: int) -> tuple[np.ndarray, ...]:
    """Steady kinematic motion whose relative amplitude is ``relative_m``, at γ = γe(that).

    y'' = -k² (y - y_c), k² = γ/(b r0): y = y_c k²/(k² - Ω²), y - y_c = y_c Ω²/(k² - Ω²).
    """
    s = SPACING * np.arange(n)
    omega = 2 * math.pi / wavelength_m
    k2 = GAMMA0 * (1 + relative_m / Y_REF) / (B * R0)
    amplitude = relative_m * abs(k2 - omega**2) / omega**2
    y_c = amplitude * np.sin(omega * s)
    gain = k2 / (k2 - omega**2)
    return s, y_c, gain * y_c, gain * amplitude * omega * np.cos(omega * s)


def test_conicity_at_the_estimated_amplitude_recovers_the_centreline() -> None:
    s, truth, y, psi = _forced_kinematic(3e-3, 15.0, 2400)
    inner = (s > 60) & (s < s[-1] - 20)
    adaptive, _ = estimate_batch(_params('kinematic'), y, psi, 0 * y, _curve())
    fixed, _ = estimate_batch(
        EstimatorParams(
            spacing_m=SPACING, contact_semi_distance_m=B, rolling_radius_m=R0, conicity=GAMMA0
        ),
        y,
        psi,
        0 * y,
    )
    peak = np.abs(truth[inner]).max()
    assert np.abs(adaptive - truth)[inner].max() < 0.02 * peak
    assert np.abs(fixed - truth)[inner].max() > 0.5 * peak  # γ of small amplitudes: wrong


def test_adaptive_streaming_equals_batch_and_a_flat_curve_is_the_fixed_conicity() -> None:
    s, _, y, psi = _forced_kinematic(2e-3, 12.0, 1200)
    curve = _curve(window_m=20.0)
    estimator = KinematicEstimator(_params('kinematic'), curve)
    out = []
    for k in range(s.size):
        out += estimator.push(k, float(s[k]), float(y[k]), float(psi[k]), 0.0)
    out += estimator.flush()
    batch, _ = estimate_batch(_params('kinematic'), y, psi, 0 * y, curve)
    np.testing.assert_allclose([e.alignment_m for e in out], batch, rtol=0, atol=1e-15)
    flat = ConicityCurve(amplitude_m=np.array([1e-4, 1e-2]), conicity=np.full(2, GAMMA))
    np.testing.assert_allclose(
        estimate_batch(_params('kinematic'), y, psi, 0 * y, flat)[0],
        estimate_batch(_params('kinematic'), y, psi, 0 * y)[0],
        rtol=0,
        atol=1e-15,
    )
    raw = estimate_batch(_params('raw'), y, psi, 0 * y, curve)[0]
    np.testing.assert_array_equal(raw, estimate_batch(_params('raw'), y, psi, 0 * y)[0])


def test_bad_conicity_curves_are_rejected() -> None:
    a = np.array([1e-3, 2e-3, 3e-3])
    with pytest.raises(EstimatorError, match='strictly increasing'):
        ConicityCurve(amplitude_m=a[::-1], conicity=np.full(3, 0.1))
    with pytest.raises(EstimatorError, match='conicity must be in'):
        ConicityCurve(amplitude_m=a, conicity=np.array([0.1, 0.0, 0.1]))
    with pytest.raises(EstimatorError, match='must increase with the amplitude'):
        ConicityCurve(amplitude_m=a, conicity=np.array([0.3, 0.1, 0.05]))
    with pytest.raises(EstimatorError, match='equal length'):
        ConicityCurve(amplitude_m=a, conicity=np.full(2, 0.1))
    with pytest.raises(EstimatorError, match='window_m'):
        ConicityCurve(amplitude_m=a, conicity=np.full(3, 0.1), window_m=0.0)
