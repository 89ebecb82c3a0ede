"""The pipeline in-process, without DDS: simulate, estimate, record and report one run.

It calls the same core functions in the same order as the three nodes do, and writes the same
run folder, so every tool reads both kinds of run. Without a bag (``bag=False``, what a study's
tasks use: their bags would be deleted unread) the same messages are gathered in memory into the
:class:`~bags.RunBag` the report is computed from, so the report is the same, minus the disk.
Without the live estimator as well (``live=False``) the report computes every method, the live
one included, from the recorded measurement, as it does for the others.
"""

import math
from pathlib import Path
from typing import Any

import numpy as np

from bags import (
    CLOCK,
    DIAGNOSTICS,
    ESTIMATE,
    MEASUREMENT,
    ODOMETRY,
    STATE,
    TRUTH,
    BagRecorder,
    Joints,
    JointSeries,
    RunBag,
    clock_cdr,
    diagnostics_cdr,
    joints_cdr,
    odometry_cdr,
    read_run_bag,
)
from sim_core import RunRecord
from vmv.estimators import streaming_estimator
from vmv.messages import (
    estimate_record,
    estimator_status,
    health_statuses,
    run_status,
    step_records,
)
from vmv.report import count_losses, write_report
from vmv.run_folder import bag_path, prepare_run_folder
from vmv.scenario import Scenario, scenario_to_yaml

__all__ = ['diagnostics_every', 'live_estimates', 'memory_run_bag', 'run_offline']


def diagnostics_every(scenario: Scenario) -> int:
    """Samples between two diagnostics messages: one per simulated second."""
    return max(1, round(1e9 / scenario.run.period_ns))


def run_offline(
    scenario: Scenario,
    output_dir: Path,
    plots: bool = True,
    bag: bool = True,
    live: bool = True,
) -> tuple[Path, dict[str, Any]]:
    """Run the scenario in-process; return the run folder and its report (figures optional).

    With ``bag=False`` the folder holds scenario.yaml and the report only; ``live=False`` (only
    without a bag) skips the live estimator.
    """
    folder = prepare_run_folder(output_dir, scenario)
    record = scenario.simulate()
    if bag:
        run_bag = _recorded_run(scenario, record, folder)
    else:
        estimates = live_estimates(scenario, record) if live else None
        run_bag = memory_run_bag(scenario, record, estimates)
    losses = count_losses(run_bag, scenario)
    if not live:
        del losses[ESTIMATE.name]  # not lost: never estimated live
    report = write_report(folder, run_bag, scenario, losses, plots=plots)
    return folder, report


def live_estimates(scenario: Scenario, record: RunRecord) -> list[Joints]:
    """The track/estimate messages of the live estimator over the whole record."""
    estimator = streaming_estimator(scenario)
    out: list[Joints] = []
    for k in range(record.samples):
        measurement, odometry, _, _ = step_records(record, k)
        pushed = estimator.push(measurement.stamp_ns, odometry.s_m, *measurement.positions)
        out.extend(estimate_record(e) for e in pushed)
    out.extend(estimate_record(e) for e in estimator.flush())
    return out


def _series(records: list[Joints]) -> JointSeries:
    # as bags.reader decodes them: missing velocities are NaN
    width = len(records[0].names)
    missing = (math.nan,) * width
    return JointSeries(
        stamps_ns=np.array([r.stamp_ns for r in records], dtype=np.int64),
        names=records[0].names,
        positions=np.array([r.positions for r in records], dtype=np.float64).reshape(-1, width),
        velocities=np.array(
            [r.velocities if len(r.velocities) == width else missing for r in records],
            dtype=np.float64,
        ).reshape(-1, width),
    )


def memory_run_bag(
    scenario: Scenario, record: RunRecord, estimates: list[Joints] | None
) -> RunBag:
    """The RunBag a recorded run would read back (of the diagnostics, the final run status);
    ``estimates`` None: a run without the live estimator (no track/estimate topic)."""
    steps = [step_records(record, k) for k in range(record.samples)]
    stamps = [int(stamp) for stamp in record.stamps_ns]
    joints = {
        MEASUREMENT.name: _series([step[0] for step in steps]),
        STATE.name: _series([step[2] for step in steps]),
        TRUTH.name: _series([step[3] for step in steps]),
    }
    topics = {topic.name: stamps for topic in (CLOCK, MEASUREMENT, ODOMETRY, STATE, TRUTH)}
    if estimates is not None:
        topics[ESTIMATE.name] = [e.stamp_ns for e in estimates]
        if estimates:
            joints[ESTIMATE.name] = _series(estimates)
    return RunBag(
        stamps_ns=topics,
        joints=joints,
        odometry_stamps_ns=np.asarray(record.stamps_ns, dtype=np.int64),
        odometry_s_m=np.array([step[1].s_m for step in steps], dtype=np.float64),
        odometry_speed_m_s=np.array([step[1].speed_m_s for step in steps], dtype=np.float64),
        diagnostics=[(stamps[-1], [run_status(record, record.samples)])],
        custom_data={'vmv/scenario': scenario_to_yaml(scenario)},
        message_counts={topic: len(values) for topic, values in topics.items()},
    )


def _recorded_run(scenario: Scenario, record: RunRecord, folder: Path) -> RunBag:
    """Record the run into the folder's bag (as the nodes publish it) and read it back."""
    estimator = streaming_estimator(scenario)
    every = diagnostics_every(scenario)
    recorder = BagRecorder(
        bag_path(folder),
        mcap_stem=scenario.name,
        custom_data={'vmv/scenario': scenario_to_yaml(scenario)},
    )
    published = 0

    def publish(estimates: list[Any]) -> None:
        nonlocal published
        for estimate in estimates:
            recorder.write(ESTIMATE.name, joints_cdr(estimate_record(estimate)))
        published += len(estimates)

    recorder.open()
    try:
        n = record.samples
        for k in range(n):
            measurement, odometry, state, truth = step_records(record, k)
            stamp = measurement.stamp_ns
            recorder.write(CLOCK.name, clock_cdr(stamp))
            recorder.write(MEASUREMENT.name, joints_cdr(measurement))
            recorder.write(ODOMETRY.name, odometry_cdr(odometry))
            recorder.write(STATE.name, joints_cdr(state))
            recorder.write(TRUTH.name, joints_cdr(truth))
            if (k + 1) % every == 0 or k == n - 1:
                statuses = [
                    *health_statuses(record, max(0, k + 1 - every), k + 1),
                    run_status(record, k + 1),
                ]
                recorder.write(DIAGNOSTICS.name, diagnostics_cdr(stamp, statuses))
            publish(estimator.push(stamp, odometry.s_m, *measurement.positions))
        publish(estimator.flush())
        recorder.write(
            DIAGNOSTICS.name,
            diagnostics_cdr(
                int(record.stamps_ns[-1]),
                [estimator_status(scenario.estimator.method, estimator.delay_m, published)],
            ),
        )
    finally:
        recorder.close()
    return read_run_bag(bag_path(folder))
