"""The additive Runge–Kutta pair ARK4(3)6L[2]SA of Kennedy & Carpenter (2003, Appl. Numer. Math.
44, 139-181), the method of :mod:`sim_core.bogie.half_car_imex`.

Six stages; the explicit part (ERK) and the implicit part (an ESDIRK: explicit first stage,
diagonal γ = 1/4, L-stable and stiffly accurate) share the nodes c and the weights b (order 4
in each part and in every coupling of them) and the embedded weights b̂ (order 3). The
coefficients are the paper's rationals, as SUNDIALS' ARKODE tabulates them
(``ARK436L2SA_ERK_6_3_4``, ``ARK436L2SA_DIRK_6_3_4``).
"""

import numpy as np
from numpy.typing import NDArray

__all__ = ['GAMMA', 'VERSION', 'tableau']

Array = NDArray[np.float64]

#: Bump on any change of the coefficients (compiled users freeze them and check it).
VERSION = 1
#: The diagonal of the implicit part.
GAMMA = 0.25


def tableau() -> dict[str, Array]:
    """ARK4(3)6L[2]SA: explicit a_e, implicit a_i (6, 6), nodes c, weights b, embedded b_hat."""
    a_e = np.zeros((6, 6))
    a_e[1, 0] = 0.5
    a_e[2, :2] = [13861 / 62500, 6889 / 62500]
    a_e[3, :3] = [
        -116923316275 / 2393684061468,
        -2731218467317 / 15368042101831,
        9408046702089 / 11113171139209,
    ]
    a_e[4, :4] = [
        -451086348788 / 2902428689909,
        -2682348792572 / 7519795681897,
        12662868775082 / 11960479115383,
        3355817975965 / 11060851509271,
    ]
    a_e[5, :5] = [
        647845179188 / 3216320057751,
        73281519250 / 8382639484533,
        552539513391 / 3454668386233,
        3354512671639 / 8306763924573,
        4040 / 17871,
    ]
    b = np.array([82889 / 524892, 0.0, 15625 / 83664, 69875 / 102672, -2260 / 8211, GAMMA])
    a_i = np.zeros((6, 6))
    a_i[1, :2] = [GAMMA, GAMMA]
    a_i[2, :3] = [8611 / 62500, -1743 / 31250, GAMMA]
    a_i[3, :4] = [5012029 / 34652500, -654441 / 2922500, 174375 / 388108, GAMMA]
    a_i[4, :5] = [
        15267082809 / 155376265600,
        -71443401 / 120774400,
        730878875 / 902184768,
        2285395 / 8070912,
        GAMMA,
    ]
    a_i[5] = b
    b_hat = np.array(
        [
            4586570599 / 29645900160,
            0.0,
            178811875 / 945068544,
            814220225 / 1159782912,
            -3700637 / 11593932,
            61727 / 225920,
        ]
    )
    c = np.array([0.0, 0.5, 83 / 250, 31 / 50, 17 / 20, 1.0])
    return {'a_e': a_e, 'a_i': a_i, 'c': c, 'b': b, 'b_hat': b_hat}
