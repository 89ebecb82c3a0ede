"""Vertical dynamics of the wheelset: unsprung mass on the Hertz contact and the primary suspension.

The wheelset (unsprung mass m) sits on both rails through the linearised Hertz contact and carries
the frame, moving straight at constant height, through the primary vertical springs and dampers:

    m z̈ + c_p ż + k_p z = k_c (z_r - z),          z_r = longitudinal level (mean of both rails)

with k_c the tangent stiffness of both contacts. Hertz gives N ∝ δ^{3/2} (REFERENCE.md §5), so one
contact at static load N0 and penetration δ0 has dN/dδ = 3 N0/(2 δ0). The contact stays closed while
the dynamic force k_c (z_r - z) stays above -2 N0 (both wheels unloaded). The wheelset follows the
rail up to close to the contact resonance √(k_c/m)/2π ≈ 266 Hz — which is why track geometry is
measured well vertically from the axle and not laterally (seed 002, introduction).
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sim_core.integrate.lti import FirstOrderHold
from sim_core.validate import non_negative, positive

__all__ = ['VerticalWheelset']


@dataclass(frozen=True, slots=True, kw_only=True)
class VerticalWheelset:
    """Vertical parameters, SI units.

    Defaults: DYTSI wheelset mass 1022 kg and primary vertical springs 2 × 3.646e6 N/m
    (REFERENCE.md §4); static wheel load 66.6 kN and penetration 70.1 µm of the DTU RSGEO table at
    y = 0; primary vertical damping 2 × 1.0e4 N s/m (not in the reference set: an assumption).
    """

    mass_kg: float = 1022.0
    primary_stiffness_n_per_m: float = 2 * 3.646e6
    primary_damping_n_s_per_m: float = 2 * 1.0e4
    wheel_load_n: float = 66.6e3
    static_penetration_m: float = 7.01077e-5

    def __post_init__(self) -> None:
        positive('mass_kg', self.mass_kg)
        non_negative('primary_stiffness_n_per_m', self.primary_stiffness_n_per_m)
        non_negative('primary_damping_n_s_per_m', self.primary_damping_n_s_per_m)
        positive('wheel_load_n', self.wheel_load_n)
        positive('static_penetration_m', self.static_penetration_m)

    @property
    def contact_stiffness_n_per_m(self) -> float:
        """Tangent stiffness of both Hertz contacts, 2 · 3N0/(2δ0) [N/m]."""
        return 3.0 * self.wheel_load_n / self.static_penetration_m

    @property
    def contact_frequency_hz(self) -> float:
        """Natural frequency of the unsprung mass on contact and primary springs [Hz]."""
        k = self.contact_stiffness_n_per_m + self.primary_stiffness_n_per_m
        return math.sqrt(k / self.mass_kg) / (2.0 * math.pi)

    def state_matrices(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """A (2, 2) and B (2,) of ẋ = A x + B z_r for x = [z, ż]."""
        m, kc = self.mass_kg, self.contact_stiffness_n_per_m
        A = np.array(
            [
                [0.0, 1.0],
                [-(self.primary_stiffness_n_per_m + kc) / m, -self.primary_damping_n_s_per_m / m],
            ]
        )
        return A, np.array([0.0, kc / m])

    def substeps(self, step_s: float) -> int:
        """Integration steps per sample: at least 8 per period of the contact resonance.

        The first-order hold is exact for an input linear between its samples, but the kinks of
        that interpolation ring the lightly damped contact mode when a sample period is a
        sizeable fraction of its period; sampling the smooth track finer removes the artefact.
        """
        return max(1, math.ceil(8.0 * self.contact_frequency_hz * positive('step_s', step_s)))

    def simulate(self, step_s: float, level_m: NDArray[np.float64]) -> NDArray[np.float64]:
        """States [z, ż] of shape (n, 2) for the longitudinal level sampled every ``step_s``."""
        A, B = self.state_matrices()
        return FirstOrderHold.of(A, B, step_s).simulate(np.asarray(level_m, dtype=np.float64))

    def frequency_response(self, frequency_hz: float) -> complex:
        """z/z_r in steady state at one frequency: k_c/(k_c + k_p - m ω² + i c_p ω)."""
        omega = 2.0 * math.pi * frequency_hz
        kc = self.contact_stiffness_n_per_m
        return kc / complex(
            kc + self.primary_stiffness_n_per_m - self.mass_kg * omega**2,
            self.primary_damping_n_s_per_m * omega,
        )

    def contact_force_ratio(
        self, states: NDArray[np.float64], level_m: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Total wheel–rail force over its static value, (2N0 + k_c (z_r - z))/(2N0), shape (n,)."""
        dynamic = self.contact_stiffness_n_per_m * (level_m - states[:, 0])
        return np.asarray(1.0 + dynamic / (2.0 * self.wheel_load_n), dtype=np.float64)
