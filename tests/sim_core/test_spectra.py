"""Track irregularity spectra of REFERENCE.md §7: formulas, integrals, ordering, limits."""

import itertools
import math

import numpy as np
import pytest

from sim_core.errors import ParameterError
from sim_core.track.spectra import (
    COMPONENTS,
    FRA_OMEGA_MIN_RAD_M,
    SPECTRA,
    TrackSpectrum,
    spectrum,
)


def test_german_low_alignment_values_from_the_formula() -> None:
    s = spectrum('german', 'low', 'alignment')
    a, wr, wc = 2.119e-7, 0.0206, 0.8246
    omega = np.array([0.0, 0.1, 1.0, 5.0])
    expected = a * wc**2 / ((omega**2 + wr**2) * (omega**2 + wc**2))
    np.testing.assert_allclose(s.psd(omega), expected, rtol=1e-14)
    assert s.psd(0.0) == pytest.approx(a / wr**2, rel=1e-14)


def test_german_variance_integral_has_its_closed_form() -> None:
    for level in ('low', 'high'):
        for component in ('alignment', 'level'):
            s = spectrum('german', level, component)
            a, wr, wc, _ = s.german_parameters
            closed = math.pi * a * wc / (2.0 * wr * (wr + wc))  # ∫_0^∞ S dΩ
            assert s.variance_m2(0.0, 1e4) == pytest.approx(closed, rel=1e-8)


def test_german_gauge_vanishes_at_zero_wavenumber_and_high_exceeds_low() -> None:
    omega = np.geomspace(1e-3, 10.0, 50)
    assert spectrum('german', 'low', 'gauge').psd(0.0) == 0.0
    for component in COMPONENTS:
        low = spectrum('german', 'low', component).psd(omega)
        high = spectrum('german', 'high', component).psd(omega)
        assert np.all(high > low)
        assert np.all(low > 0.0)


def test_fra_truncated_below_300_m_and_integral_closed_form() -> None:
    s = spectrum('fra', '4', 'level')
    k, a, wc = 0.25, 0.5376e-4, 0.8245
    assert s.psd(0.5 * FRA_OMEGA_MIN_RAD_M) == 0.0
    w = 0.3
    assert s.psd(w) == pytest.approx(k * a * wc**2 / (w**2 * (w**2 + wc**2)), rel=1e-14)
    low, high = 2 * math.pi / 200.0, 2 * math.pi / 1.0
    closed = k * a * ((1 / low - 1 / high) - (math.atan(high / wc) - math.atan(low / wc)) / wc)
    assert s.variance_m2(low, high) == pytest.approx(closed, rel=1e-8)
    # the truncation bounds the variance from below 300 m
    assert s.variance_m2(0.0, high) == pytest.approx(s.variance_m2(FRA_OMEGA_MIN_RAD_M, high))


def test_fra_classes_get_better_with_the_class_number() -> None:
    omega = np.geomspace(0.05, 5.0, 20)
    for component in ('alignment', 'level'):
        values = [spectrum('fra', c, component).psd(omega) for c in SPECTRA['fra']]
        for worse, better in itertools.pairwise(values):
            assert np.all(better <= worse)
    assert np.all(spectrum('fra', '1', 'gauge').psd(omega) == 0.0)  # no FRA gauge spectrum


def test_bad_spectra_are_refused() -> None:
    with pytest.raises(ParameterError, match="spectrum must be 'german' or 'fra'"):
        spectrum('ore', 'low', 'alignment')
    with pytest.raises(ParameterError, match='level of the german spectrum must be one of'):
        spectrum('german', '3', 'alignment')
    with pytest.raises(ParameterError, match='level of the fra spectrum must be one of'):
        spectrum('fra', 'low', 'alignment')
    with pytest.raises(ParameterError, match='component must be one of'):
        TrackSpectrum(family='german', level='low', component='cant')  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match='omega_rad_m must be finite and >= 0'):
        spectrum('german', 'low', 'level').psd([-1.0])
    with pytest.raises(ParameterError, match='need 0 <= omega_min_rad_m < omega_max_rad_m'):
        spectrum('german', 'low', 'level').variance_m2(1.0, 0.5)
    with pytest.raises(ParameterError, match='is not a German spectrum'):
        _ = spectrum('fra', '1', 'level').german_parameters
