"""Reduced nonlinear lateral model of the half car: the estimator's vehicle for the unscented
smoother (:mod:`inverse.unscented`).

The simulator's half car (:mod:`sim_core.bogie.half_car`) has 30 states and a stiff Hertz vertical
contact (266 Hz); an estimator that carries dozens of copies of the vehicle needs fewer and
slower ones. This model keeps the lateral and yaw motion and its nonlinearity — the contact
table looked up at the wheelset's displacement relative to the track, the creep law and its
saturation — and makes the vertical contact quasi-static:

* 9 degrees of freedom, q = [y₁, ψ₁, y₂, ψ₂, y_f, φ_f, ψ_f, y_c, φ_c] (wheelsets, frame with its
  roll, car body with its roll), state x = [q, q̇] (18); the suspension is the simulator's K, C
  and masses restricted to them (the vertical, wheelset-roll and spin freedoms held at their
  static values; K couples no vertical to a lateral freedom at the symmetric rest state);
* per wheelset, both wheels looked up at u = y_i − a(s − x_i), the rails moving together with the
  alignment a (a gauge variation is not modelled: its effect is model error);
* normal forces from the wheelset's vertical and roll balance with the normal components only,
  N_L cos δ_L + N_R cos δ_R = 2 Q₀ and N_L (a_L cos δ_L − r_L sin δ_L) = N_R (a_R cos δ_R −
  r_R sin δ_R) (Q₀ the static wheel load), Hertz semi-axes scaled by (N/N₀)^(1/3);
* spin quasi-static: Ω makes the longitudinal Kalker forces' moment about the axle vanish,
  Ω = Σ r k (V + ψ ẏ ∓ a ψ̇) / Σ r² k with k = G a b C₁₁ (the spin mode's time constant is
  below 1 ms);
* creepages and forces as :func:`sim_core.bogie.half_car.wheel_forces` with φ = ż = φ̇ = 0, saturated
  by Shen–Hedrick–Elkins (the Polach law is not modelled and is refused by the estimator).

Its error against the simulator, started from the simulator's own states on the German-low S1002
case and run 10 m (40 samples) on the same track: 0.23 mm in y₁ and 0.19 mrad in ψ₁ RMS, 9 % and
20 % of their RMS (0.007 mm and 0.034 mrad over one sample, mostly the Hertz vibration it
lacks); ``tests/inverse/test_unscented.py`` checks it on a sinusoid.
:func:`propagate` advances many states (the sigma points) over one sample with classical
Runge–Kutta substeps, the alignment under each wheelset linear in time over the step.
"""

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from inverse.errors import EstimatorError

__all__ = ['LATERAL_DOFS', 'N_LATERAL_STATE', 'LateralHalfCar', 'lateral_rhs', 'propagate']

Array = NDArray[np.float64]

#: The half car's degrees of freedom (sim_core.bogie.half_car.DOF_NAMES indices) this model keeps.
LATERAL_DOFS = (0, 3, 4, 7, 8, 10, 11, 12, 13)
N_LATERAL_STATE = 2 * len(LATERAL_DOFS)
# contact table columns (sim_core.bogie.half_car.CONTACT_COLUMNS)
_R, _ARM, _N0, _A0, _B0, _C11, _C22, _C23, _COSD, _SIND = 0, 2, 5, 7, 8, 9, 10, 11, 12, 13
_FLAGS = {'nsz', 'arcp', 'contract', 'afn', 'reassoc'}


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class LateralHalfCar:
    """Arrays of the reduced model; build with :meth:`from_half_car`.

    ``mass`` (9,), ``stiffness``/``damping`` (9, 9), ``tables`` (2, n, 14) left/right contact on
    the grid u = ``u0_m`` + k ``step_m``; ``par`` = [V, r0, G, μ, Q₀].
    """

    mass: Array
    stiffness: Array
    damping: Array
    tables: Array
    u0_m: float
    step_m: float
    wheelbase_m: float
    par: Array

    @classmethod
    def from_half_car(cls, model: object, speed_m_s: float) -> 'LateralHalfCar':
        """The reduced model of a :class:`sim_core.bogie.half_car.HalfCarModel` at ``speed_m_s``."""
        p = model.params  # type: ignore[attr-defined]
        contact = model.contact  # type: ignore[attr-defined]
        if p.creep_law != 'shen_hedrick_elkins':
            raise EstimatorError(
                f'the unscented smoother models the Shen–Hedrick–Elkins creep law only, the '
                f'vehicle has {p.creep_law!r}'
            )
        keep = np.array(LATERAL_DOFS)
        mass = np.asarray(model.mass, dtype=np.float64)[keep]  # type: ignore[attr-defined]
        K = np.asarray(model.stiffness, dtype=np.float64)[np.ix_(keep, keep)]  # type: ignore[attr-defined]
        C = np.asarray(model.damping, dtype=np.float64)[np.ix_(keep, keep)]  # type: ignore[attr-defined]
        par = np.array(
            [
                speed_m_s,
                contact.nominal_radius_m,
                p.shear_modulus_pa,
                p.friction_coefficient,
                p.static_wheel_load_n,
            ]
        )
        return cls(
            mass=mass,
            stiffness=np.ascontiguousarray(K),
            damping=np.ascontiguousarray(C),
            tables=np.ascontiguousarray(np.stack([contact.left, contact.right])),
            u0_m=float(contact.u0_m),
            step_m=float(contact.step_m),
            wheelbase_m=2.0 * p.half_wheelbase_m,
            par=par,
        )

    @property
    def u_range_m(self) -> tuple[float, float]:
        """Relative displacements covered by the contact table [m]."""
        return self.u0_m, self.u0_m + self.step_m * (self.tables.shape[1] - 1)

    def rhs(self, x: Array, a_lead_m: float, a_trail_m: float) -> Array:
        """dx/dt (18,) at state ``x`` with the alignment under each wheelset."""
        out = np.empty(N_LATERAL_STATE)
        lateral_rhs(
            np.asarray(x, dtype=np.float64), a_lead_m, a_trail_m, self.mass, self.stiffness,
            self.damping, self.tables, self.u0_m, 1.0 / self.step_m, self.par, out,
        )  # fmt: skip
        return out


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def _wheelset(
    u: float,
    y_rate: float,
    psi: float,
    psi_rate: float,
    tables: Array,
    u0: float,
    inv_step: float,
    par: Array,
) -> tuple[float, float]:
    """(lateral force, yaw moment) of the rails on one wheelset at relative displacement u."""
    V, r0, G, mu, load = par[0], par[1], par[2], par[3], par[4]
    x = (u - u0) * inv_step
    n_rows = tables.shape[1]
    k = min(max(math.floor(x), 0), n_rows - 2)
    f = min(max(x - k, 0.0), 1.0)
    row = np.empty((2, 14))
    for side in range(2):
        for col in range(14):
            low = tables[side, k, col]
            row[side, col] = low + f * (tables[side, k + 1, col] - low)
    cl, sl, cr, sr = row[0, _COSD], row[0, _SIND], row[1, _COSD], row[1, _SIND]
    ml = row[0, _ARM] * cl - row[0, _R] * sl
    mr = row[1, _ARM] * cr - row[1, _R] * sr
    det = cl * mr + cr * ml
    normal = (2.0 * load * mr / det, 2.0 * load * ml / det)
    # quasi-static spin: the linear longitudinal forces' moment about the axle vanishes
    k11 = np.empty(2)
    ab = np.empty(2)
    num, den = 0.0, 0.0
    for side in range(2):
        s = 1.0 if side == 0 else -1.0
        scale = (max(normal[side], 1.0) / row[side, _N0]) ** (1.0 / 3.0)
        ab[side] = row[side, _A0] * row[side, _B0] * scale * scale
        k11[side] = G * ab[side] * row[side, _C11]
        r = row[side, _R]
        num += r * k11[side] * (V + psi * y_rate - s * row[side, _ARM] * psi_rate)
        den += r * r * k11[side]
    omega = num / den if den > 0.0 else V / r0
    force_y, moment = 0.0, 0.0
    for side in range(2):
        s = 1.0 if side == 0 else -1.0
        n = normal[side]
        if n <= 0.0:
            continue
        r, arm = row[side, _R], row[side, _ARM]
        cosd, sind = row[side, _COSD], row[side, _SIND]
        xi_x = (V + psi * y_rate - r * omega - s * arm * psi_rate) / V
        xi_y = (y_rate - V * psi) * cosd / V
        spin = (-s * omega * sind + psi_rate * cosd) / V
        fx = -k11[side] * xi_x
        fy = (
            -G * ab[side] * (row[side, _C22] * xi_y + math.sqrt(ab[side]) * row[side, _C23] * spin)
        )
        total = math.hypot(fx, fy)
        if total > 0.0:  # Shen–Hedrick–Elkins
            mu_n = mu * n
            w = total / mu_n
            sat = mu_n * (w - w * w / 3.0 + w**3 / 27.0) if w < 3.0 else mu_n
            fx *= sat / total
            fy *= sat / total
        fx_track = fx - fy * psi * cosd
        fy_track = fx * psi + fy * cosd - s * n * sind
        force_y += fy_track
        moment += -s * arm * (fx_track + fy_track * psi)
    return force_y, moment


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def lateral_rhs(
    x: Array,
    a_lead: float,
    a_trail: float,
    mass: Array,
    K: Array,
    C: Array,
    tables: Array,
    u0: float,
    inv_step: float,
    par: Array,
    out: Array,
) -> None:
    """dx/dt of the reduced model into ``out`` (18,)."""
    n = mass.shape[0]
    for i in range(n):
        force = 0.0
        for j in range(n):
            force -= K[i, j] * x[j] + C[i, j] * x[n + j]
        out[i] = x[n + i]
        out[n + i] = force
    for w in range(2):
        a = a_lead if w == 0 else a_trail
        fy, mz = _wheelset(
            x[2 * w] - a, x[n + 2 * w], x[2 * w + 1], x[n + 2 * w + 1], tables, u0, inv_step, par
        )
        out[n + 2 * w] += fy
        out[n + 2 * w + 1] += mz
    for i in range(n):
        out[n + i] /= mass[i]


@njit(cache=True, error_model='numpy', fastmath=_FLAGS)
def propagate(
    states: Array,
    lead: Array,
    trail: Array,
    dt: float,
    substeps: int,
    mass: Array,
    K: Array,
    C: Array,
    tables: Array,
    u0: float,
    inv_step: float,
    par: Array,
) -> None:
    """Advance ``states`` (p, 18) in place by ``dt`` with ``substeps`` RK4 steps.

    ``lead``, ``trail`` (p, 2): the alignment under the leading and the trailing wheelset at the
    start and the end of the step (linear in between), per state.
    """
    m = states.shape[1]
    h = dt / substeps
    k1, k2, k3, k4, tmp = np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    for p in range(states.shape[0]):
        x = states[p]
        for j in range(substeps):
            t0, t1 = j / substeps, (j + 0.5) / substeps
            t2 = (j + 1.0) / substeps
            al0 = lead[p, 0] + t0 * (lead[p, 1] - lead[p, 0])
            al1 = lead[p, 0] + t1 * (lead[p, 1] - lead[p, 0])
            al2 = lead[p, 0] + t2 * (lead[p, 1] - lead[p, 0])
            at0 = trail[p, 0] + t0 * (trail[p, 1] - trail[p, 0])
            at1 = trail[p, 0] + t1 * (trail[p, 1] - trail[p, 0])
            at2 = trail[p, 0] + t2 * (trail[p, 1] - trail[p, 0])
            lateral_rhs(x, al0, at0, mass, K, C, tables, u0, inv_step, par, k1)
            for i in range(m):
                tmp[i] = x[i] + 0.5 * h * k1[i]
            lateral_rhs(tmp, al1, at1, mass, K, C, tables, u0, inv_step, par, k2)
            for i in range(m):
                tmp[i] = x[i] + 0.5 * h * k2[i]
            lateral_rhs(tmp, al1, at1, mass, K, C, tables, u0, inv_step, par, k3)
            for i in range(m):
                tmp[i] = x[i] + h * k3[i]
            lateral_rhs(tmp, al2, at2, mass, K, C, tables, u0, inv_step, par, k4)
            for i in range(m):
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
