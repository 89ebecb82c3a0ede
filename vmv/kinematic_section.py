"""The ``kinematic`` section of a scenario: the wheelset of seed 000's exact kinematic motion.

Toroidal wheels on circular rails (seed 000 §2.3, analytic) or tabulated wheel and rail profiles,
on a tangent track or a roller rig; `vmv kinematic` computes its linear and finite-amplitude
wavelengths.
"""

import math
from dataclasses import dataclass

from sim_core.contact.geometry import TrackDimensions, WheelsetDimensions
from sim_core.contact.profile_files import load_profile
from sim_core.errors import ContactError, ParameterError, ProfileError
from sim_core.kinematic_wheelset import KinematicWheelset, ProfileSide, SideGeometry, ToroidalSide
from vmv.errors import ScenarioError

__all__ = ['KinematicSection']


@dataclass(frozen=True, slots=True, kw_only=True)
class KinematicSection:
    """The ``kinematic`` section of a scenario (`vmv kinematic`, seed 000): support, profiles and
    the amplitudes of the finite-amplitude wavelengths."""

    support: str = 'tangent'
    roller_radius_m: float = 1.0
    profiles: str = 'toroidal'
    contact_half_distance_m: float = 0.75
    rolling_radius_m: float = 0.45
    cone_angle_rad: float = math.radians(5.0)
    wheel_profile_radius_m: float = 0.7
    rail_profile_radius_m: float = 0.3
    wheel: str = 's1002'
    rail: str = '60e1'
    rail_cant_rad: float = math.atan(1.0 / 40.0)
    gauge_m: float = 1.435
    flange_back_distance_m: float = 1.360
    nominal_radius_m: float = 0.46
    amplitudes_m: tuple[float, ...] = (0.02, 0.04, 0.06, 0.08, 0.1)

    def __post_init__(self) -> None:
        if self.support not in ('tangent', 'roller_rig'):
            raise ScenarioError(f"support must be 'tangent' or 'roller_rig', got {self.support!r}")
        if self.profiles not in ('toroidal', 'tabulated'):
            raise ScenarioError(
                f"profiles must be 'toroidal' or 'tabulated', got {self.profiles!r}"
            )
        if not (math.isfinite(self.roller_radius_m) and self.roller_radius_m > 0.0):
            raise ScenarioError(f'roller_radius_m must be > 0, got {self.roller_radius_m!r}')
        if not self.amplitudes_m:
            raise ScenarioError('amplitudes_m must hold at least one amplitude')
        for amplitude in self.amplitudes_m:
            if not (math.isfinite(amplitude) and amplitude > 0.0):
                raise ScenarioError(f'amplitudes_m must be finite and > 0, got {amplitude!r}')
        self.wheelset()  # the geometry's own checks, before anything runs

    def wheelset(self) -> KinematicWheelset:
        """The :class:`KinematicWheelset` of this case (ScenarioError naming the bad key)."""
        try:
            side: SideGeometry
            if self.profiles == 'toroidal':
                side = ToroidalSide(
                    contact_half_distance_m=self.contact_half_distance_m,
                    rolling_radius_m=self.rolling_radius_m,
                    cone_angle_rad=self.cone_angle_rad,
                    wheel_profile_radius_m=self.wheel_profile_radius_m,
                    rail_profile_radius_m=self.rail_profile_radius_m,
                )
            else:
                side = ProfileSide.from_profiles(
                    load_profile(self.wheel, kind='wheel'),
                    load_profile(self.rail, kind='rail', cant_rad=self.rail_cant_rad),
                    track=TrackDimensions(gauge_m=self.gauge_m),
                    wheelset=WheelsetDimensions(
                        flange_back_distance_m=self.flange_back_distance_m,
                        nominal_radius_m=self.nominal_radius_m,
                    ),
                )
            radius = self.roller_radius_m if self.support == 'roller_rig' else math.inf
            return KinematicWheelset(left=side, roller_radius_m=radius)
        except (ParameterError, ProfileError, ContactError) as error:
            raise ScenarioError(str(error)) from error
