"""Measured track geometry from CSV: reading, interpolation, and bad files naming file and line."""

from pathlib import Path

import numpy as np
import pytest

from sim_core.errors import ParameterError
from sim_core.track.file import MeasuredTrack

GOOD = """# measured lateral geometry, metres
s, y_left, y_right, z_level
0.0, 0.000, 0.000, 0.000
1.0, 0.002, 0.001, -0.001
2.0, 0.004, 0.000, 0.000
4.0, 0.000, -0.002, 0.003
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / 'track.csv'
    path.write_text(text)
    return path


def test_reads_and_interpolates_alignment_gauge_and_level(tmp_path: Path) -> None:
    track = MeasuredTrack.from_csv(write(tmp_path, GOOD))
    s = np.array([0.0, 0.5, 1.0, 3.0, 4.0])
    geometry = track.sample(s)
    np.testing.assert_allclose(geometry.left_m, [0.0, 0.001, 0.002, 0.002, 0.0], atol=1e-15)
    np.testing.assert_allclose(geometry.right_m, [0.0, 0.0005, 0.001, -0.001, -0.002], atol=1e-15)
    np.testing.assert_allclose(geometry.alignment_m, [0.0, 0.00075, 0.0015, 0.0005, -0.001])
    np.testing.assert_allclose(geometry.level_m, [0.0, -0.0005, -0.001, 0.0015, 0.003])
    np.testing.assert_array_equal(track.window(s), 1.0)
    assert float(track.gauge_m(1.0)) == pytest.approx(0.001)


def test_level_is_optional_and_columns_may_carry_the_unit(tmp_path: Path) -> None:
    text = 'y_right_m,s_m,y_left_m\n0.001,0,0.003\n0.002,10,0.001\n'
    track = MeasuredTrack.from_csv(write(tmp_path, text), run_in_m=5.0)
    assert float(track.level_m(5.0)) == 0.0
    assert float(track.alignment_m(10.0)) == pytest.approx(0.0015)
    assert float(track.alignment_m(0.0)) == 0.0  # run-in window
    assert str(tmp_path) in track.name


@pytest.mark.parametrize(
    ('text', 'match'),
    [
        ('s,y_left\n0,0\n1,0\n', r'track\.csv:1: missing column\(s\) y_right'),
        ('0,0,0\n1,0,0\n', r"track\.csv:1: unknown column '0'"),
        ('s,y_left,y_right\n0,0,0\n1,0,0\n1,0,0\n', r'track\.csv:4: s must increase strictly'),
        ('s,y_left,y_right\n0,0,0\n2,0,0\n1,0,0\n', r'track\.csv:4: s must increase'),
        ('s,y_left,y_right\n0,0,0\n1,nan,0\n', r'track\.csv:3: y_left is not finite'),
        ('s,y_left,y_right\n0,0,0\n1,abc,0\n', r"track\.csv:3: y_left is not a number: 'abc'"),
        ('s,y_left,y_right\n0,0,0\n1,2.5,1.0\n', r'track\.csv:3: \|y_left\| = 2\.5 .*millimetres'),
        ('s,y_left,y_right,z_level\n0,0,0,0\n1,0,0,-4\n', r'track\.csv:3: \|z_level\|'),
        ('s,y_left,y_right\n0,0,0\n1,0\n', r'track\.csv:3: expected 3 comma-separated fields'),
        ('s,y_left,y_right\n0,0,0\n', r'track\.csv: need at least 2 data rows'),
        ('# only a comment\n', r'track\.csv: no header line'),
        ('s,s,y_left,y_right\n', r'track\.csv:1: a column is named twice'),
    ],
)
def test_bad_files_name_file_and_line(tmp_path: Path, text: str, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        MeasuredTrack.from_csv(write(tmp_path, text))


def test_missing_file_and_sampling_outside_the_data(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match='cannot read track file'):
        MeasuredTrack.from_csv(tmp_path / 'absent.csv')
    track = MeasuredTrack.from_csv(write(tmp_path, GOOD))
    with pytest.raises(ParameterError, match=r's = 4\.5 m is outside the measured range'):
        track.alignment_m([1.0, 4.5])


def test_constructor_checks_arrays() -> None:
    two, zeros = np.array([0.0, 0.0]), np.zeros(2)
    with pytest.raises(ParameterError, match='s_points_m must increase strictly'):
        MeasuredTrack(s_points_m=two, left_points_m=zeros, right_points_m=zeros)
    s = np.array([0.0, 1.0])
    with pytest.raises(ParameterError, match='right_points_m must have the shape'):
        MeasuredTrack(s_points_m=s, left_points_m=zeros, right_points_m=np.zeros(1))
    with pytest.raises(ParameterError, match='left_points_m must be finite'):
        MeasuredTrack(s_points_m=s, left_points_m=np.array([0.0, np.nan]), right_points_m=zeros)
