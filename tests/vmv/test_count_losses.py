"""A recording's losses are counted on the vehicle's own topics, never on the global /clock."""

import numpy as np

from bags import COUNTED_TOPICS, RunBag
from vmv.report import count_losses, loss_summary
from vmv.scenario import scenario_from_flat


def test_another_vehicles_clock_is_not_counted_as_duplicates() -> None:
    scenario = scenario_from_flat({'run.distance_m': 30.0})
    period, samples = scenario.run.period_ns, scenario.run.samples
    own = [k * period for k in range(samples)]
    stamps = {t.name: list(own) for t in COUNTED_TOPICS}
    stamps['/clock'] = sorted(own + own)  # two namespaced vehicles share one /clock
    stamps['/vehicle/measurement'].pop(5)  # and one sample of this vehicle was lost
    bag = RunBag(
        stamps_ns=stamps,
        joints={},
        odometry_stamps_ns=np.zeros(0, dtype=np.int64),
        odometry_s_m=np.zeros(0),
        odometry_speed_m_s=np.zeros(0),
        diagnostics=[],
        custom_data={},
        message_counts={},
    )
    summary = loss_summary(count_losses(bag, scenario))
    assert summary['duplicated'] == 0
    assert summary['out_of_order'] == 0
    assert summary['dropped'] == 1
    assert '/clock' not in summary['topics']
