"""Wheel rim (tyre) as a beam on the Winkler foundation of the wheel plate: parameters.

Seed 001 (sections 2 and 3) models the rim of a railway wheel as a Bernoulli–Euler beam of
bending stiffness EI, mass per length ρA and radius R, bonded to the wheel plate which acts as a
Winkler foundation of stiffness c [N/m²], and carrying a constant normal (circumferential) force
N0 — the residual stress resultant, tension positive. The radial displacement w(s, t) along the
arc s = Rφ obeys (the undifferentiated form of eq. 2.7 with the inertia and damping of eq. 3.5)::

    EI w'''' + (EI/R² − N0) w'' + ρA ẅ + η ẇ + c w = q(s, t)

so the curvature 1/R acts like a compressive force EI/R². Dropping it (R → ∞) gives the straight
beam under axial force N0. This module holds the parameters and the derived scales every rim model
uses; the models live in :mod:`sim_core.rim.statics`, :mod:`sim_core.rim.waves` and
:mod:`sim_core.rim.moving_load`.

Seed values (section 2): E = 2.1e11 N/m², I = 3.93e-6 m⁴, A = 9.26e-3 m², R = 0.4325 m,
F = 1.2e5 N, ρ = 7800 kg/m³ (section 3) and c1 = 2.26e8 N/m², c2 = c1/10, c3 = c1/100. The text of
section 2 prints c1 = 2.26e6, but the captions of Figs. 2–4 give c = 2.26e8, 2.26e7, 2.26e6 for
c1, c2 = 0.1 c1, c3 = 0.01 c1, so 2.26e6 in the text is a misprint for 2.26e8.
"""

import dataclasses
import math
from dataclasses import dataclass

from sim_core.rim.errors import RimStabilityError, check_finite, check_non_negative, check_positive

__all__ = [
    'SEED_CONTACT_FORCE_N',
    'SEED_FOUNDATION_N_PER_M2',
    'RimParameters',
]

#: Contact force F of seed 001, section 2 [N].
SEED_CONTACT_FORCE_N = 1.2e5
#: Winkler stiffnesses c1, c2, c3 of seed 001, captions of Figs. 2–4 [N/m²].
SEED_FOUNDATION_N_PER_M2 = (2.26e8, 2.26e7, 2.26e6)


@dataclass(frozen=True, slots=True, kw_only=True)
class RimParameters:
    """Rim of a railway wheel as a curved Bernoulli–Euler beam on a Winkler foundation.

    Defaults are the values of seed 001 (section 2 and 3) with c = c1 = 2.26e8 N/m² and no
    residual stress. Use ``dataclasses.replace`` for variants and :meth:`straight` for the
    straight-beam limit.

    Parameters
    ----------
    youngs_modulus_pa : float
        Young's modulus E [Pa], > 0.
    second_moment_m4 : float
        Second moment of area I of the rim cross-section for radial bending [m⁴], > 0.
    area_m2 : float
        Cross-section area A [m²], > 0.
    density_kg_m3 : float
        Mass density ρ [kg/m³], > 0 (the seed writes its unit as N s²/m⁴, the same thing).
    radius_m : float
        Rim radius R [m], > 0; ``math.inf`` is the straight beam.
    foundation_n_per_m2 : float
        Winkler stiffness c of the wheel plate per unit rim length [N/m²], > 0.
    normal_force_n : float
        Constant normal force N0 (residual stress resultant) [N], tension positive.
    damping_n_s_per_m2 : float
        Viscous foundation damping η of eq. 3.5 [N s/m²], >= 0.
    """

    youngs_modulus_pa: float = 2.1e11
    second_moment_m4: float = 3.93e-6
    area_m2: float = 9.26e-3
    density_kg_m3: float = 7800.0
    radius_m: float = 0.4325
    foundation_n_per_m2: float = SEED_FOUNDATION_N_PER_M2[0]
    normal_force_n: float = 0.0
    damping_n_s_per_m2: float = 0.0

    def __post_init__(self) -> None:
        for name in ('youngs_modulus_pa', 'second_moment_m4', 'area_m2', 'density_kg_m3'):
            check_positive(name, getattr(self, name))
        check_positive('radius_m', self.radius_m, allow_inf=True)
        check_positive('foundation_n_per_m2', self.foundation_n_per_m2)
        check_finite('normal_force_n', self.normal_force_n)
        check_non_negative('damping_n_s_per_m2', self.damping_n_s_per_m2)

    def __repr__(self) -> str:
        return (
            f'RimParameters(EI={self.bending_stiffness_n_m2:.4g} N m², '
            f'ρA={self.mass_per_length_kg_m:.4g} kg/m, R={self.radius_m:.4g} m, '
            f'c={self.foundation_n_per_m2:.4g} N/m², N0={self.normal_force_n:.4g} N)'
        )

    def straight(self) -> 'RimParameters':
        """The same rim with the curvature term dropped (R = ∞), the seed's straight beam."""
        return dataclasses.replace(self, radius_m=math.inf)

    @property
    def is_straight(self) -> bool:
        """True for the straight beam (R = ∞)."""
        return math.isinf(self.radius_m)

    @property
    def bending_stiffness_n_m2(self) -> float:
        """EI [N m²]."""
        return self.youngs_modulus_pa * self.second_moment_m4

    @property
    def mass_per_length_kg_m(self) -> float:
        """ρA [kg/m]."""
        return self.density_kg_m3 * self.area_m2

    @property
    def curvature_1_m(self) -> float:
        """k_s = 1/R of eq. 3.1 [1/m]; 0 for the straight beam."""
        return 0.0 if self.is_straight else 1.0 / self.radius_m

    @property
    def curvature_force_n(self) -> float:
        """EI/R² [N]: the curvature acts like this compressive force (eqs. 2.7, 3.5)."""
        return self.bending_stiffness_n_m2 * self.curvature_1_m**2

    @property
    def effective_tension_n(self) -> float:
        """N0 − EI/R² [N]: the coefficient of −w'' in the rim equation."""
        return self.normal_force_n - self.curvature_force_n

    @property
    def foundation_wavenumber_1_m(self) -> float:
        """λ = (c/EI)^{1/4} of eq. 2.1 [1/m]; also the wavenumber of the minimum phase velocity."""
        return math.sqrt(math.sqrt(self.foundation_n_per_m2 / self.bending_stiffness_n_m2))

    @property
    def hetenyi_wavenumber_1_m(self) -> float:
        """β = a0 = (c/4EI)^{1/4} [1/m], the decay rate of the straight beam (Hetényi)."""
        return math.sqrt(math.sqrt(self.foundation_n_per_m2 / (4.0 * self.bending_stiffness_n_m2)))

    @property
    def buckling_force_n(self) -> float:
        """2√(cEI) [N]: compressive force buckling the infinite straight beam on the foundation."""
        return 2.0 * math.sqrt(self.foundation_n_per_m2 * self.bending_stiffness_n_m2)

    @property
    def cutoff_frequency_rad_s(self) -> float:
        """ω0 = √(c/ρA) [rad/s]: no free waves below it in the straight beam without tension."""
        return math.sqrt(self.foundation_n_per_m2 / self.mass_per_length_kg_m)

    @property
    def reference_speed_m_s(self) -> float:
        """c_min = (4cEI/(ρA)²)^{1/4} [m/s]: minimum phase velocity of the plain straight beam."""
        quartic = 4.0 * self.foundation_n_per_m2 * self.bending_stiffness_n_m2
        return math.sqrt(math.sqrt(quartic)) / math.sqrt(self.mass_per_length_kg_m)

    def require_stable(self) -> None:
        """Raise RimStabilityError unless N0 − EI/R² > −2√(cEI) (no buckling of the long beam)."""
        if self.effective_tension_n <= -self.buckling_force_n:
            raise RimStabilityError(
                'normal_force_n - EI/R² must be > -2*sqrt(c*EI) '
                f'= {-self.buckling_force_n:.6g} N (buckling), '
                f'got {self.effective_tension_n:.6g} N'
            )
