"""A recorded bag made ready for analysis: its topics, its scenario, on the distance grid.

``vmv compare`` and ``vmv estimate`` accept three kinds of recording: vmv's comparator's (the
scenario is in metadata.yaml's custom data ``vmv/scenario``), ``ros2 bag record`` of the vmv
topics next to other nodes (maybe under a namespace, no vmv scenario), and a real instrumented
vehicle (other names, stamps off any grid, a varying speed, no ``track/truth``). The scenario
(vehicle, sensor, estimator) comes from ``--scenario FILE`` if given, else from the bag; the
topics from a :class:`~bags.topic_map.TopicMap`. The recording is put on the scenario's distance
grid by :func:`bags.resample.resample_run`; its length is the recording's, not the scenario's
``run.distance_m`` (which only a vmv recording's own scenario keeps, so that the comparator's
losses at the end of a run stay counted).
"""

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bags import MEASUREMENT, STATE, TRUTH, LossReport, RunBag, read_run_bag
from bags.errors import BagError
from bags.resample import DistanceGrid, resample_run
from bags.topic_map import ROLES, TopicMap
from vmv.report import count_losses
from vmv.scenario import Scenario, load_scenario, parse_scenario

__all__ = ['SCENARIO_KEY', 'VERTICAL', 'Recording', 'load_recording']

#: The custom data entry of metadata.yaml that holds the scenario of a vmv recording.
SCENARIO_KEY = 'vmv/scenario'
#: The vertical channel (the level) is optional for an estimate: an axle may measure only the
#: lateral motion; alignment does not depend on it.
VERTICAL = 'wheelset_1/vertical'
_JOINTS = {
    'measurement': ('wheelset_1/lateral', 'wheelset_1/yaw'),
    'state': ('wheelset_1/lateral',),
    'truth': ('alignment', 'gauge', 'left', 'level'),
}


@dataclass(frozen=True, slots=True, kw_only=True)
class Recording:
    """A recording on the distance grid with the scenario it is analysed with."""

    path: Path
    bag: RunBag
    grid: DistanceGrid
    scenario: Scenario
    scenario_source: str
    topics: dict[str, str]

    @property
    def has_vertical(self) -> bool:
        """Whether the measurement has the axle's vertical displacement (for the level)."""
        return VERTICAL in self.bag.joints[MEASUREMENT.name].names

    @property
    def has_truth(self) -> bool:
        """Whether the recording holds the track's truth (a simulated run)."""
        return TRUTH.name in self.bag.joints

    def losses(self) -> dict[str, LossReport]:
        """Loss accounting of the grid topics the recording has (vmv's own: all of them)."""
        losses = count_losses(self.bag, self.scenario)
        if self.scenario_source == 'bag' and self.grid.on_grid:
            return losses
        return {topic: report for topic, report in losses.items() if topic in self.bag.stamps_ns}

    def describe(self) -> dict[str, Any]:
        """The ``recording`` keys of a report: where it came from and how it was gridded."""
        return {
            'bag': str(self.path),
            'scenario_source': self.scenario_source,
            'topics': self.topics,
            'truth': self.has_truth,
            'grid': self.grid.as_dict(),
        }


def _scenario(path: Path, bag: RunBag, scenario_file: Path | None) -> tuple[Scenario, str]:
    if scenario_file is not None:
        return load_scenario(scenario_file), str(scenario_file)
    text = bag.custom_data.get(SCENARIO_KEY)
    if text is None:
        raise BagError(
            f'{path} holds no vmv scenario (metadata.yaml custom_data {SCENARIO_KEY}, written '
            "by vmv's comparator) and none was given: pass --scenario FILE with the vehicle, "
            'sensor and estimator (e.g. config/demo.yaml; `vmv scenario` prints every key)'
        )
    return parse_scenario(text, f'{path} ({SCENARIO_KEY})'), 'bag'


def _check_joints(path: Path, bag: RunBag, topics: TopicMap) -> None:
    for role, needed in _JOINTS.items():
        series = bag.joints.get(ROLES[role].name)
        missing = [name for name in needed if series is not None and name not in series.names]
        if missing:
            assert series is not None
            raise BagError(
                f'{path}: the {role} {topics.topic(role)} has joints {list(series.names)}, '
                f'vmv needs {", ".join(missing)} (sensor_msgs/JointState names of a vmv run)'
            )


def _fit_length(scenario: Scenario, samples: int) -> Scenario:
    """The scenario with run.distance_m spanning ``samples`` samples of its grid."""
    run = scenario.run
    step_m = run.speed_m_s * run.period_ns * 1e-9
    fitted = dataclasses.replace(run, distance_m=(samples - 1) * step_m)
    if fitted.samples != samples:  # pragma: no cover - guards the rounding of RunParams.samples
        raise BagError(f'cannot fit {samples} samples into the scenario grid of {step_m} m')
    return dataclasses.replace(scenario, run=fitted)


def load_recording(
    path: Path,
    scenario_file: Path | None = None,
    topics: TopicMap | None = None,
    need_truth: bool = False,
) -> Recording:
    """Read, check and grid the recording at ``path`` (see the module docstring).

    ``need_truth``: refuse, naming how to map them, a recording without truth or vehicle state
    (what a comparison needs). Every refusal is a one-line :class:`BagError` or ScenarioError.
    """
    path = Path(path)
    topic_map = topics or TopicMap.parse()
    raw = read_run_bag(path, topic_map)
    scenario, source = _scenario(path, raw, scenario_file)
    _check_joints(path, raw, topic_map)
    if need_truth and TRUTH.name not in raw.joints:
        raise BagError(
            f'{path} has no {topic_map.topic("truth")} (truth): there is nothing to compare '
            'against; map it with --topics truth=TOPIC, or run `vmv estimate '
            f'{path} --method METHOD` for what can be said without truth'
        )
    if need_truth and VERTICAL not in raw.joints[MEASUREMENT.name].names:
        raise BagError(
            f'{path}: the measurement {topic_map.topic("measurement")} has no joint {VERTICAL}; '
            'the report scores the level from it (`vmv estimate` works without it)'
        )
    if need_truth and STATE.name not in raw.joints:
        raise BagError(
            f'{path} has no {topic_map.topic("state")} (state): the report classifies the '
            "wheelset's response from its noise-free state; map it with --topics state=TOPIC"
        )
    if MEASUREMENT.name not in raw.joints:  # pragma: no cover - resolve() requires it
        raise BagError(f'{path} has no {topic_map.topic("measurement")} messages')
    resampled = resample_run(raw, scenario.run.period_ns, scenario.run.speed_m_s)
    if source != 'bag' or not resampled.grid.on_grid:
        scenario = _fit_length(scenario, resampled.grid.s_m.size)
    present = {role: topic_map.topic(role) for role, t in ROLES.items() if t.name in raw.stamps_ns}
    return Recording(
        path=path,
        bag=resampled.bag,
        grid=resampled.grid,
        scenario=scenario,
        scenario_source=source,
        topics=present,
    )
