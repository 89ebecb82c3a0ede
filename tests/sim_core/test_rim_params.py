"""Rim parameters: seed defaults, derived scales and validation."""

import dataclasses
import math
import os
import subprocess
import sys

import pytest

from sim_core.rim.errors import RimParameterError, RimStabilityError
from sim_core.rim.params import RimParameters


def test_seed_defaults_and_derived_scales() -> None:
    p = RimParameters()
    ei = 2.1e11 * 3.93e-6
    rho_a = 7800.0 * 9.26e-3
    c = 2.26e8
    assert p.bending_stiffness_n_m2 == pytest.approx(ei)
    assert p.mass_per_length_kg_m == pytest.approx(rho_a)
    assert p.foundation_wavenumber_1_m == pytest.approx((c / ei) ** 0.25)
    assert p.hetenyi_wavenumber_1_m == pytest.approx((c / (4 * ei)) ** 0.25)
    assert p.reference_speed_m_s == pytest.approx((4 * c * ei / rho_a**2) ** 0.25)
    assert p.buckling_force_n == pytest.approx(2 * math.sqrt(c * ei))
    assert p.curvature_force_n == pytest.approx(ei / 0.4325**2)
    assert p.straight().curvature_force_n == 0.0
    assert p.straight().is_straight
    assert 'EI=' in repr(p)


@pytest.mark.parametrize(
    ('field', 'value', 'match'),
    [
        ('youngs_modulus_pa', 0.0, 'youngs_modulus_pa must be > 0, got 0.0'),
        ('area_m2', -1.0, 'area_m2 must be > 0'),
        ('radius_m', math.nan, 'radius_m must be finite'),
        ('foundation_n_per_m2', math.inf, 'foundation_n_per_m2 must be finite'),
        ('normal_force_n', math.inf, 'normal_force_n must be finite'),
        ('damping_n_s_per_m2', -1.0, 'damping_n_s_per_m2 must be >= 0'),
        ('density_kg_m3', '7800', 'density_kg_m3 must be a real number'),
    ],
)
def test_validation(field: str, value: object, match: str) -> None:
    with pytest.raises(RimParameterError, match=match):
        RimParameters(**{field: value})  # type: ignore[arg-type]


def test_require_stable() -> None:
    p = RimParameters()
    dataclasses.replace(p, normal_force_n=-0.99 * p.buckling_force_n).straight().require_stable()
    with pytest.raises(RimStabilityError, match='buckling'):
        dataclasses.replace(p, normal_force_n=-p.buckling_force_n).require_stable()


def test_rim_modules_import_no_plotting_and_no_ros() -> None:
    code = (
        'import sys, sim_core.rim.params, sim_core.rim.statics, sim_core.rim.waves, '
        'sim_core.rim.moving_load, sim_core.rim.corrugation, vmv.cli.rim; '
        "bad = [m for m in sys.modules if m.startswith(('matplotlib', 'rclpy')) "
        "or m.endswith('_msgs')]; print(bad)"
    )
    env = {**os.environ, 'PYTHONPATH': os.pathsep.join(p for p in sys.path if p)}
    out = subprocess.run(
        [sys.executable, '-c', code], capture_output=True, text=True, check=True, env=env
    )
    assert out.stdout.strip() == '[]'
