"""The topics of a vmv run (DESIGN.md), their message types and the QoS they are recorded with."""

from dataclasses import dataclass

__all__ = [
    'CLOCK',
    'DIAGNOSTICS',
    'ESTIMATE',
    'GRID_TOPICS',
    'MEASUREMENT',
    'ODOMETRY',
    'STATE',
    'TOPICS',
    'TRUTH',
    'Topic',
]


@dataclass(frozen=True, slots=True)
class Topic:
    """A topic: name as resolved in the root namespace, type, and whether it is on the grid."""

    name: str
    msgtype: str
    on_grid: bool = True


CLOCK = Topic('/clock', 'rosgraph_msgs/msg/Clock')
MEASUREMENT = Topic('/vehicle/measurement', 'sensor_msgs/msg/JointState')
ODOMETRY = Topic('/vehicle/odometry', 'nav_msgs/msg/Odometry')
STATE = Topic('/vehicle/state', 'sensor_msgs/msg/JointState')
TRUTH = Topic('/track/truth', 'sensor_msgs/msg/JointState')
ESTIMATE = Topic('/track/estimate', 'sensor_msgs/msg/JointState')
DIAGNOSTICS = Topic('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', on_grid=False)

#: Every topic of a run, in the order they are published within one step.
TOPICS = (CLOCK, MEASUREMENT, ODOMETRY, STATE, TRUTH, ESTIMATE, DIAGNOSTICS)
#: Topics that carry one message per sample of the distance grid.
GRID_TOPICS = tuple(t for t in TOPICS if t.on_grid)
#: Grid topics whose losses a run counts: /clock is global, so several namespaced vehicles on one
#: domain share it and another vehicle's clock would count as duplicates (it is still recorded).
COUNTED_TOPICS = tuple(t for t in GRID_TOPICS if t != CLOCK)
