"""Isolated defects (cosine bump, sine wave, one rail) and the superposition of tracks."""

import numpy as np
import pytest
from scipy.integrate import trapezoid

from sim_core.errors import ParameterError
from sim_core.track.isolated_defect import IsolatedDefect, SuperposedTrack
from sim_core.track.random_track import RandomTrack
from sim_core.track.sinusoidal import SinusoidalTrack


def test_cosine_bump_shape_peak_and_area() -> None:
    defect = IsolatedDefect(component='level', position_m=50.0, length_m=8.0, amplitude_m=-0.004)
    s = np.linspace(40.0, 60.0, 20001)
    level = defect.level_m(s)
    assert float(defect.level_m(50.0)) == pytest.approx(-0.004)
    assert np.all(level[(s <= 46.0) | (s >= 54.0)] == 0.0)
    assert trapezoid(level, s) == pytest.approx(-0.004 * 8.0 / 2.0, rel=1e-6)
    assert np.all(defect.alignment_m(s) == 0.0)
    assert np.all(defect.gauge_m(s) == 0.0)


def test_sine_wave_has_zero_mean_and_one_rail_defects_split() -> None:
    s = np.linspace(0.0, 30.0, 3001)
    sine = IsolatedDefect(position_m=15.0, length_m=10.0, amplitude_m=0.003, shape='sine')
    assert abs(trapezoid(sine.alignment_m(s), s)) < 1e-12
    left = IsolatedDefect(component='left', position_m=15.0, length_m=10.0, amplitude_m=0.002)
    geometry = left.sample(s)
    np.testing.assert_allclose(geometry.left_m, left.defect_m(s), atol=1e-18)
    np.testing.assert_allclose(geometry.right_m, 0.0, atol=1e-18)
    right = IsolatedDefect(component='right', position_m=15.0, length_m=10.0, amplitude_m=0.002)
    np.testing.assert_allclose(right.sample(s).right_m, right.defect_m(s), atol=1e-18)
    np.testing.assert_allclose(right.sample(s).left_m, 0.0, atol=1e-18)


def test_superposed_track_adds_the_parts() -> None:
    s = np.linspace(0.0, 300.0, 1201)
    random = RandomTrack(seed=2)
    defect = IsolatedDefect(position_m=150.0, length_m=12.0, amplitude_m=0.01)
    sine = SinusoidalTrack(gauge_amplitude_m=0.001)
    both = SuperposedTrack(parts=(random, defect, sine))
    np.testing.assert_allclose(
        both.alignment_m(s), random.alignment_m(s) + defect.alignment_m(s) + sine.alignment_m(s)
    )
    np.testing.assert_allclose(both.gauge_m(s), random.gauge_m(s) + sine.gauge_m(s))
    np.testing.assert_allclose(both.sample(s).level_m, random.level_m(s))
    np.testing.assert_array_equal(both.window(s), 1.0)  # the defect has no run-in


@pytest.mark.parametrize(
    ('kwargs', 'match'),
    [
        ({'component': 'cant'}, 'component must be one of'),
        ({'shape': 'square'}, "shape must be 'cosine' or 'sine'"),
        ({'length_m': 0.0}, 'length_m must be > 0'),
        ({'amplitude_m': 0.2}, r'\|amplitude_m\| must be <= 0.05 m'),
        ({'position_m': float('inf')}, 'position_m must be finite'),
    ],
)
def test_bad_defects_are_refused(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        IsolatedDefect(**kwargs)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match='non-empty tuple of tracks'):
        SuperposedTrack(parts=())
