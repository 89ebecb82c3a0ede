"""Linear dynamic wheelset: lateral displacement and yaw with Kalker linear creep.

The wheelset (mass m, yaw inertia J) rolls at constant speed v on conical wheels of equivalent
conicity γ, nominal rolling radius r0 and contact semi-distance b. The primary suspension (lateral
stiffness c_y, yaw stiffness c_ψ) ties it to a frame moving straight along the design centreline.
The track's alignment y_t(s) enters through the rolling-radius difference Δr = 2γ(y - y_t); the
creepages are ξx = ±(bψ̇/v + γ(y - y_t)/r0) and ξy = ẏ/v - ψ (the rail is at rest, so slip
velocities are absolute). With C1 = 2 f11 and C2 = 2 f22 the sums over both wheels of Kalker's
coefficients f11 = G a b C11, f22 = G a b C22 (REFERENCE.md §5), the equations of motion are
(Meijaard 2016, seed 000, eq. 27, linear part)

    m ÿ + c_y y + C2 (ẏ/v - ψ) = 0
    J ψ̈ + c_ψ ψ + C1 b (b ψ̇/v + γ (y - y_t)/r0) = 0

with characteristic polynomial c0 μ⁴ + c1 μ³ + c2 μ² + c3 μ + c4 (eqs. 28-29) and, for low
suspension stiffness, the critical speed of eq. 30. A symmetric gauge change does not enter these
equations at all: that is why gauge is unobservable from a linear wheelset. Gravitational
stiffness, spin creep and gyroscopic terms are not modelled (as in seed 000's eq. 27).
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sim_core.errors import ParameterError
from sim_core.integrate.lti import FirstOrderHold
from sim_core.validate import non_negative, positive

__all__ = ['STATE_NAMES', 'LinearWheelset']

#: Order of the state vector x = [y, ψ, ẏ, ψ̇].
STATE_NAMES = ('lateral', 'yaw', 'lateral_rate', 'yaw_rate')


@dataclass(frozen=True, slots=True, kw_only=True)
class LinearWheelset:
    """Parameters of the linear wheelset, SI units.

    Defaults: DYTSI wheelset (1022 kg, 678 kg m², REFERENCE.md §4), primary lateral springs
    2 × 1.823e6 N/m, yaw stiffness from two longitudinal springs 3.646e6 N/m at ±0.62 m; Hertz
    semi-axes and Kalker coefficients of the DTU RSGEO table at y = 0 (a = 5.95 mm, b = 6.65 mm,
    C11 = 4.12, C22 = 3.56); shear modulus of steel 81 GPa; equivalent conicity 0.15 (new S1002 on
    60E1 at 1:40 gives about 0.18 at 3 mm).
    """

    mass_kg: float = 1022.0
    yaw_inertia_kg_m2: float = 678.0
    contact_semi_distance_m: float = 0.75
    rolling_radius_m: float = 0.425
    conicity: float = 0.15
    lateral_stiffness_n_per_m: float = 2 * 1.823e6
    yaw_stiffness_n_m_per_rad: float = 2 * 3.646e6 * 0.62**2
    shear_modulus_pa: float = 8.1e10
    contact_semi_axis_a_m: float = 5.95185e-3
    contact_semi_axis_b_m: float = 6.65256e-3
    kalker_c11: float = 4.1245652728
    kalker_c22: float = 3.5631048463
    wheel_load_n: float = 66.6e3
    friction_coefficient: float = 0.15

    def __post_init__(self) -> None:
        positive('mass_kg', self.mass_kg)
        positive('yaw_inertia_kg_m2', self.yaw_inertia_kg_m2)
        positive('contact_semi_distance_m', self.contact_semi_distance_m)
        positive('rolling_radius_m', self.rolling_radius_m)
        positive('conicity', self.conicity)
        non_negative('lateral_stiffness_n_per_m', self.lateral_stiffness_n_per_m)
        non_negative('yaw_stiffness_n_m_per_rad', self.yaw_stiffness_n_m_per_rad)
        positive('shear_modulus_pa', self.shear_modulus_pa)
        positive('contact_semi_axis_a_m', self.contact_semi_axis_a_m)
        positive('contact_semi_axis_b_m', self.contact_semi_axis_b_m)
        positive('kalker_c11', self.kalker_c11)
        positive('kalker_c22', self.kalker_c22)
        positive('wheel_load_n', self.wheel_load_n)
        positive('friction_coefficient', self.friction_coefficient)
        if self.rolling_radius_m > 2.0:
            raise ParameterError(
                f'rolling_radius_m must be in metres (<= 2), got {self.rolling_radius_m!r}'
            )
        if self.conicity > 1.0:
            raise ParameterError(
                f'conicity must be <= 1 (a tangent of an angle), got {self.conicity!r}'
            )

    @property
    def f11_n(self) -> float:
        """Longitudinal Kalker coefficient of one wheel, f11 = G a b C11 [N]."""
        return self.shear_modulus_pa * self._ab_m2 * self.kalker_c11

    @property
    def f22_n(self) -> float:
        """Lateral Kalker coefficient of one wheel, f22 = G a b C22 [N]."""
        return self.shear_modulus_pa * self._ab_m2 * self.kalker_c22

    @property
    def _ab_m2(self) -> float:
        return self.contact_semi_axis_a_m * self.contact_semi_axis_b_m

    @property
    def kinematic_wavelength_m(self) -> float:
        """Klingel wavelength 2π √(b r0/γ) of the kinematic motion [m]."""
        b, r0 = self.contact_semi_distance_m, self.rolling_radius_m
        return 2.0 * math.pi * math.sqrt(b * r0 / self.conicity)

    def state_matrices(self, speed_m_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """State-space matrices of ẋ = A x + B y_t for x = [y, ψ, ẏ, ψ̇].

        Returns
        -------
        A : (4, 4) array [1/s, 1/s²]
        B : (4,) array, input matrix for the track alignment y_t [1/s²]
        """
        v = positive('speed_m_s', speed_m_s)
        m, J = self.mass_kg, self.yaw_inertia_kg_m2
        b, r0, gamma = self.contact_semi_distance_m, self.rolling_radius_m, self.conicity
        C1, C2 = 2.0 * self.f11_n, 2.0 * self.f22_n
        cy, cpsi = self.lateral_stiffness_n_per_m, self.yaw_stiffness_n_m_per_rad
        A = np.array(
            [
                [0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
                [-cy / m, C2 / m, -C2 / (m * v), 0.0],
                [-C1 * b * gamma / (r0 * J), -cpsi / J, 0.0, -C1 * b * b / (J * v)],
            ]
        )
        B = np.array([0.0, 0.0, 0.0, C1 * b * gamma / (r0 * J)])
        return A, B

    def characteristic_coefficients(self, speed_m_s: float) -> NDArray[np.float64]:
        """Coefficients c0…c4 of the characteristic polynomial, seed 000 eq. 29."""
        v = positive('speed_m_s', speed_m_s)
        m, J = self.mass_kg, self.yaw_inertia_kg_m2
        b, r0, gamma = self.contact_semi_distance_m, self.rolling_radius_m, self.conicity
        C1, C2 = 2.0 * self.f11_n, 2.0 * self.f22_n
        cy, cpsi = self.lateral_stiffness_n_per_m, self.yaw_stiffness_n_m_per_rad
        omega0_sq = v * v * gamma / (b * r0)
        return np.array(
            [
                m * J,
                (m * b * b * C1 + J * C2) / v,
                m * cpsi + J * cy + C1 * C2 * b * b / (v * v),
                (C2 * cpsi + C1 * cy * b * b) / v,
                cy * cpsi + omega0_sq * C1 * C2 * b * b / (v * v),
            ]
        )

    def approximate_critical_speed_m_s(self) -> float:
        """Critical speed of seed 000 eq. 30: ω_cr² = c3/c1 ≈ v_cr² γ/(b r0)."""
        m, J = self.mass_kg, self.yaw_inertia_kg_m2
        b, r0, gamma = self.contact_semi_distance_m, self.rolling_radius_m, self.conicity
        C1, C2 = 2.0 * self.f11_n, 2.0 * self.f22_n
        cy, cpsi = self.lateral_stiffness_n_per_m, self.yaw_stiffness_n_m_per_rad
        omega_sq = (C2 * cpsi + C1 * cy * b * b) / (C2 * J + C1 * m * b * b)
        return math.sqrt(omega_sq * b * r0 / gamma)

    def critical_speed_m_s(self, upper_m_s: float = 1000.0, tol_m_s: float = 1e-6) -> float:
        """Lowest speed at which an eigenvalue of A crosses into the right half-plane [m/s].

        Bisection on the largest real part of the eigenvalues; ``math.inf`` if the wheelset is
        stable up to ``upper_m_s``.
        """

        def growth(v: float) -> float:
            return float(np.max(np.linalg.eigvals(self.state_matrices(v)[0]).real))

        low, high = 1e-3, positive('upper_m_s', upper_m_s)
        if growth(high) < 0.0:
            return math.inf
        while high - low > tol_m_s:
            mid = 0.5 * (low + high)
            if growth(mid) < 0.0:
                low = mid
            else:
                high = mid
        return 0.5 * (low + high)

    def frequency_response(self, speed_m_s: float, wavelength_m: float) -> NDArray[np.complex128]:
        """Complex steady-state amplitudes of x per unit alignment amplitude at one wavelength.

        For y_t = Re(e^{iωt}) with ω = 2πv/λ: x = Re(X e^{iωt}), X = (iω I - A)⁻¹ B, shape (4,).
        """
        A, B = self.state_matrices(speed_m_s)
        omega = 2.0 * math.pi * speed_m_s / positive('wavelength_m', wavelength_m)
        return np.asarray(np.linalg.solve(1j * omega * np.eye(4) - A, B), dtype=np.complex128)

    def simulate(
        self, speed_m_s: float, step_s: float, alignment_m: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """States on a uniform time grid for the alignment sampled on the same grid.

        Parameters
        ----------
        speed_m_s : forward speed v [m/s]
        step_s : sample period h [s]; sample k is at t = k h, s = v k h
        alignment_m : (n,) track alignment y_t at the samples [m]

        Returns
        -------
        (n, 4) array of [y, ψ, ẏ, ψ̇] in the ``track`` frame, starting at rest in the centre;
        exact for an alignment linear between samples (:class:`sim_core.integrate.lti.FirstOrderHold`).
        """
        A, B = self.state_matrices(speed_m_s)
        return FirstOrderHold.of(A, B, step_s).simulate(np.asarray(alignment_m, dtype=np.float64))

    def creep_forces_n(
        self, speed_m_s: float, states: NDArray[np.float64], alignment_m: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Longitudinal and lateral creep force of one wheel [N], arrays of shape (n,).

        Fx = f11 ξx, Fy = f22 ξy with ξx = bψ̇/v + γ(y - y_t)/r0 and ξy = ẏ/v - ψ.
        """
        v = positive('speed_m_s', speed_m_s)
        y, psi, ydot, psidot = states.T
        b, r0, gamma = self.contact_semi_distance_m, self.rolling_radius_m, self.conicity
        xi_x = b * psidot / v + gamma * (y - alignment_m) / r0
        xi_y = ydot / v - psi
        return self.f11_n * xi_x, self.f22_n * xi_y
