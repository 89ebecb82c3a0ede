"""The Cooperrider bogie's parameters that the half car and the full car share (one definition).

:class:`BogieParams` holds the wheelsets, the bogie frame, the primary and secondary suspension
and the contact (friction, elastic constants, creep law), with DYTSI's Cooperrider values
(REFERENCE.md §4) as defaults, and the checks every field gets: a real number, positive unless
zero is meaningful (``_ZERO_ALLOWED``), the secondary springs' height within [-1, 3] m, lengths
in metres, ν in [0, 0.5), μ <= 1 and a known creep law. :class:`~sim_core.bogie.half_car.HalfCarParams`
and :class:`~sim_core.bogie.full_car.FullCarParams` add their car body and their own fields.
"""

from dataclasses import dataclass, fields
from typing import Any, ClassVar

from sim_core.errors import ParameterError
from sim_core.validate import non_negative, positive

__all__ = ['CREEP_LAWS', 'BogieParams']

#: Creep laws by name (the integer is the code the compiled kernels use).
CREEP_LAWS = {'shen_hedrick_elkins': 0, 'polach': 1}


def _field_value(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f'{name} must be a real number, got {value!r}')
    return float(value)


@dataclass(frozen=True, slots=True, kw_only=True)
class BogieParams:
    """Wheelsets, bogie frame, suspension and contact of a Cooperrider bogie, SI units."""

    wheelset_mass_kg: float = 1022.0
    wheelset_roll_inertia_kg_m2: float = 678.0
    wheelset_spin_inertia_kg_m2: float = 80.0
    wheelset_yaw_inertia_kg_m2: float = 678.0
    frame_mass_kg: float = 2918.9
    frame_roll_inertia_kg_m2: float = 6780.0
    frame_yaw_inertia_kg_m2: float = 6780.0
    half_wheelbase_m: float = 1.074
    frame_cog_height_m: float = 0.0762
    car_cog_height_m: float = 1.5584
    secondary_height_m: float = 0.6584
    primary_lateral_stiffness_n_per_m: float = 1.823e6
    primary_longitudinal_stiffness_n_per_m: float = 3.646e6
    primary_vertical_stiffness_n_per_m: float = 3.646e6
    primary_vertical_damping_n_s_per_m: float = 0.0
    primary_semi_spacing_m: float = 0.62
    secondary_lateral_stiffness_n_per_m: float = 1.823e5
    secondary_vertical_stiffness_n_per_m: float = 3.333e5
    secondary_semi_spacing_m: float = 0.68
    secondary_longitudinal_stiffness_n_per_m: float = 9.0335e5
    secondary_yaw_semi_spacing_m: float = 1.5
    secondary_vertical_damping_n_s_per_m: float = 2.0e4
    secondary_lateral_damping_n_s_per_m: float = 2.92e4
    secondary_yaw_damping_n_s_per_m: float = 1.66669e5
    friction_coefficient: float = 0.15
    shear_modulus_pa: float = 8.1e10
    poisson_ratio: float = 0.28
    gravity_m_s2: float = 9.81
    creep_law: str = 'shen_hedrick_elkins'

    #: Fields that may be zero (the rest must be > 0).
    _ZERO_ALLOWED: ClassVar[frozenset[str]] = frozenset(
        {
            'primary_vertical_damping_n_s_per_m',
            'secondary_vertical_damping_n_s_per_m',
            'secondary_lateral_damping_n_s_per_m',
            'secondary_yaw_damping_n_s_per_m',
            'frame_cog_height_m',
        }
    )
    #: Fields that are not real numbers (checked by their class).
    _NOT_NUMBERS: ClassVar[frozenset[str]] = frozenset({'creep_law'})

    def __post_init__(self) -> None:
        for spec in fields(self):
            value = getattr(self, spec.name)
            if spec.name in self._NOT_NUMBERS or value is None:
                continue
            number = _field_value(spec.name, value)
            if spec.name == 'secondary_height_m' and not -1.0 <= number <= 3.0:
                raise ParameterError(
                    f'secondary_height_m must be between -1 and 3 m, got {number!r}'
                )
            if spec.name in self._ZERO_ALLOWED:
                non_negative(spec.name, number)
            elif spec.name != 'secondary_height_m':
                positive(spec.name, number)
        if not 0.0 <= self.poisson_ratio < 0.5:
            raise ParameterError(f'poisson_ratio must be in [0, 0.5), got {self.poisson_ratio!r}')
        if self.friction_coefficient > 1.0:
            raise ParameterError(
                f'friction_coefficient must be <= 1, got {self.friction_coefficient!r}'
            )
        if self.creep_law not in CREEP_LAWS:
            raise ParameterError(
                f'creep_law must be one of {sorted(CREEP_LAWS)}, got {self.creep_law!r}'
            )
        for name in ('half_wheelbase_m', 'primary_semi_spacing_m', 'secondary_semi_spacing_m'):
            if getattr(self, name) > 5.0:
                raise ParameterError(
                    f'{name} must be in metres (<= 5), got {getattr(self, name)!r}'
                )
