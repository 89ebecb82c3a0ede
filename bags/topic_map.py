"""Which recorded topic plays which part of a run: the topic map of ``vmv compare``/``estimate``.

vmv's nodes publish relative names (DESIGN.md), so a recording made under a namespace
(``-r __ns:=/car2``), next to other nodes or on a real vehicle names its topics as its maker
chose. A topic map names the recorded topic of each *role* of a run: ``measurement=/car2/axle``.
``namespace`` puts every role that is not mapped under a namespace, as a ROS namespace does:
the relative names (measurement, odometry, state, truth, estimate) move, the absolute ones
(``/clock``, ``/diagnostics``) stay. Every recorded topic must carry its role's message type;
measurement and odometry are required, the others optional (a real vehicle has no truth).
"""

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from bags.errors import BagError
from bags.topics import CLOCK, DIAGNOSTICS, ESTIMATE, MEASUREMENT, ODOMETRY, STATE, TRUTH, Topic

__all__ = ['REQUIRED_ROLES', 'ROLES', 'TopicMap']

#: The roles of a run and the vmv topic each one is in a vmv recording.
ROLES: dict[str, Topic] = {
    'clock': CLOCK,
    'measurement': MEASUREMENT,
    'odometry': ODOMETRY,
    'state': STATE,
    'truth': TRUTH,
    'estimate': ESTIMATE,
    'diagnostics': DIAGNOSTICS,
}
#: Roles without which nothing can be estimated: the axle's signals and the distance.
REQUIRED_ROLES = ('measurement', 'odometry')
_RELATIVE = {'measurement', 'odometry', 'state', 'truth', 'estimate'}
_CONTENT = {
    'measurement': 'joints wheelset_1/lateral [m], wheelset_1/yaw [rad], wheelset_1/vertical [m]',
    'odometry': 'pose.position.x = distance s [m], twist.linear.x = speed [m/s]',
}


def _topic_name(name: str, what: str) -> str:
    if not name or any(c.isspace() for c in name):
        raise BagError(f'{what}: a topic name, got {name!r}')
    return name if name.startswith('/') else f'/{name}'


@dataclass(frozen=True, slots=True)
class TopicMap:
    """Recorded topic name of every role (the vmv names where nothing else was given)."""

    recorded: dict[str, str] = field(default_factory=dict)
    mapped: frozenset[str] = frozenset()  # the roles given explicitly

    @classmethod
    def parse(cls, items: Sequence[str] = (), namespace: str = '') -> 'TopicMap':
        """From ``ROLE=TOPIC`` items (``--topics``) and a namespace for the unmapped roles."""
        mapped: dict[str, str] = {}
        for item in items:
            role, sep, name = item.partition('=')
            if not sep or role not in ROLES:
                raise BagError(
                    f'--topics takes ROLE=TOPIC with ROLE one of {", ".join(ROLES)}, got {item!r}'
                )
            mapped[role] = _topic_name(name, f'--topics {role}=')
        prefix = _topic_name(namespace, '--namespace').rstrip('/') if namespace else ''
        recorded = {
            role: mapped.get(role, f'{prefix}{topic.name}' if role in _RELATIVE else topic.name)
            for role, topic in ROLES.items()
        }
        twice = {n for n in mapped.values() if list(mapped.values()).count(n) > 1}
        if twice:
            roles = [r for r, n in mapped.items() if n in twice]
            raise BagError(f'--topics names {sorted(twice)[0]} for {" and ".join(roles)}')
        return cls(recorded, frozenset(mapped))

    def topic(self, role: str) -> str:
        """The recorded name of ``role``."""
        return self.recorded.get(role, ROLES[role].name)

    def resolve(self, bag: Path, types: dict[str, str]) -> dict[str, str]:
        """Recorded name -> vmv name of every role the bag has (``types``: its topics' types).

        Raises a one-line :class:`BagError` for a required role the bag lacks and for a topic
        whose type is not its role's, naming the topic and how to map another one.
        """
        there = ', '.join(f'{t} ({m})' for t, m in sorted(types.items())) or 'no topics'
        resolved: dict[str, str] = {}
        # the roles given explicitly first: a default name they took is not the other role's
        for role in sorted(ROLES, key=lambda r: r not in self.mapped):
            topic = ROLES[role]
            name = self.topic(role)
            if name in resolved:
                continue
            msgtype = types.get(name)
            if msgtype is None:
                if role in REQUIRED_ROLES:
                    raise BagError(
                        f'{bag} has no topic {name} for the {role} ({topic.msgtype}: '
                        f'{_CONTENT[role]}); it has {there}; name the recorded one with '
                        f'--topics {role}=TOPIC or --namespace NS'
                    )
                continue
            if msgtype != topic.msgtype:
                raise BagError(
                    f'{bag}: topic {name} ({role}) is {msgtype}, vmv reads the {role} from '
                    f'{topic.msgtype}; record it as that or map another topic with '
                    f'--topics {role}=TOPIC'
                )
            resolved[name] = topic.name
        return resolved
