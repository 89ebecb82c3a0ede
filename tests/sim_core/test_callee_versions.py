"""The compiled loops refuse to import when a compiled callee has moved on without them."""

import pytest

from sim_core.bogie import half_car_kernel
from sim_core.integrate import rosw
from sim_core.integrate.callee_versions import check_callee_versions


def test_a_current_set_of_versions_passes_and_a_stale_one_names_the_callee() -> None:
    check_callee_versions(
        'caller', ((half_car_kernel, half_car_kernel.VERSION), (rosw, rosw.VERSION))
    )
    stale = half_car_kernel.VERSION - 1
    with pytest.raises(
        ImportError, match=r'caller: set the VERSION of sim_core\.bogie\.half_car_kernel here to'
    ):
        check_callee_versions('caller', ((rosw, rosw.VERSION), (half_car_kernel, stale)))
