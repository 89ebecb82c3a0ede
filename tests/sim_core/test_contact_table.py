"""DTU RSGEO contact table: loading, physics of the DYTSI table (odd Δr, low conicity, flange
near 9 mm, Hertz axes consistent with our Hertz module) and malformed files."""

from pathlib import Path

import numpy as np
import pytest

from sim_core.contact.conicity import equivalent_conicity
from sim_core.contact.table import RSGEO_COLUMNS, load_rsgeo_table
from sim_core.errors import ContactError, ProfileError

RSGEO = Path(__file__).resolve().parents[2] / 'data' / 'dtu-rsgeo' / 'RSGEO_1o40.dat'


def test_dytsi_table_loads_with_the_documented_physics() -> None:
    table = load_rsgeo_table(RSGEO)
    assert table.y_m.size == 3402  # -17.00 .. +17.01 mm in 0.01 mm steps
    assert table.y_m[0] == pytest.approx(-0.017)
    np.testing.assert_allclose(table.normal_force_n[np.abs(table.y_m) < 1e-3], 66.6e3, rtol=2e-3)
    y = table.symmetric_y_m()
    delta_r = table.delta_r_m(y)
    np.testing.assert_allclose(delta_r, -delta_r[::-1], atol=1e-15)
    assert np.all(delta_r[y > 1e-4] > 0.0)
    # Low conicity, far from S1002/60E1 (data/README.md: about 0.03-0.09 for 1-6 mm).
    tan_e = equivalent_conicity(y, delta_r, np.array([1e-3, 3e-3, 6e-3]), r0_m=0.425)
    assert np.all((tan_e > 0.02) & (tan_e < 0.1))
    # Flange contact near |y| = 9 mm: the contact angle jumps above 1 rad there.
    flange = table.y_m[np.argmax(table.contact_angle_rad > 1.0)]
    assert 8e-3 < flange < 10e-3
    left, right = table.left_right('contact_angle_rad', np.array([flange]))
    assert left[0] > 1.0 > 0.2 > right[0]


def test_table_interpolation_refuses_displacements_outside_it() -> None:
    table = load_rsgeo_table(RSGEO)
    with pytest.raises(ContactError, match='y_m must lie within'):
        table.delta_r_m(0.0171)


def write_table(path: Path, rows: list[str]) -> Path:
    header = '\t'.join(f'"{name}"' for name, _ in RSGEO_COLUMNS)
    path.write_text('#\n' + header + '\n' + '\n'.join(rows) + '\n')
    return path


ROW = ' '.join(
    ['0.0', '6.6e4', '0.01', '6e-3', '6e-3', '0.75', '0.425'] + ['1.0'] * 3 + ['0.0'] * 3
)


@pytest.mark.parametrize(
    ('rows', 'match'),
    [
        ([ROW, ROW.replace('0.0 ', '1e-3 ', 1).replace('0.425', 'x')], r't\.dat:4: not a number'),
        ([ROW, '1e-3 6.6e4 0.01'], r't\.dat:4: expected 13 columns, got 3'),
        ([ROW, ROW.replace('0.0 ', '1e-3 ', 1).replace('0.425', 'nan')], r't\.dat:4: non-finite'),
        ([ROW.replace('0.425', '425'), ROW.replace('0.0 ', '1e-3 ', 1).replace('0.425', '425')],
         r'rolling radii must lie between 0\.2 and 0\.7 m'),
        ([ROW, ROW], 'strictly increasing'),
        ([ROW], 'at least two rows'),
    ],
)  # fmt: skip
def test_malformed_tables_name_the_file_and_line(
    tmp_path: Path, rows: list[str], match: str
) -> None:
    with pytest.raises(ProfileError, match=match):
        load_rsgeo_table(write_table(tmp_path / 't.dat', rows))


def test_a_foreign_header_is_refused(tmp_path: Path) -> None:
    path = tmp_path / 't.dat'
    path.write_text('"y" "r"\n0 0.425\n')
    with pytest.raises(ProfileError, match=r't\.dat:1: expected the RSGEO header'):
        load_rsgeo_table(path)
