"""Conversions between vmv's records and ROS messages, QoS profiles, and scenario parameters."""

import sys
from typing import Any

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args

from bags import Status
from vmv.errors import ScenarioError
from vmv.scenario import SCHEMA, Scenario, scenario_from_flat

__all__ = [
    'data_qos',
    'declare_scenario',
    'diagnostics_msg',
    'estimate_qos',
    'node_help',
    'vehicle_id',
]

_PARAMETER_TYPES = {
    float: ParameterType.PARAMETER_DOUBLE,
    int: ParameterType.PARAMETER_INTEGER,
    str: ParameterType.PARAMETER_STRING,
    bool: ParameterType.PARAMETER_BOOL,
    tuple: ParameterType.PARAMETER_DOUBLE_ARRAY,
}


def data_qos() -> QoSProfile:
    """Reliable, keep-all, volatile: no sample of the grid is ever dropped by the middleware."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


def estimate_qos() -> QoSProfile:
    """As :func:`data_qos` but transient-local, so a recorder that matches late gets every estimate."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )


def _time(stamp: int) -> Time:
    sec, nanosec = divmod(stamp, 1_000_000_000)
    return Time(sec=sec, nanosec=nanosec)


def vehicle_id(node: Node) -> str:
    """The ``hardware_id`` of the statuses of the vehicle a node belongs to: 'vmv' in the root
    namespace (as offline runs write), 'vmv/car2' under ``__ns:=/car2``.

    /diagnostics is global, so several namespaced pipelines share it; each node keeps only the
    statuses of its own vehicle.
    """
    namespace = node.get_namespace().rstrip('/')
    return f'vmv{namespace}'


def diagnostics_msg(
    stamp: int, statuses: list[Status], hardware_id: str | None = None
) -> DiagnosticArray:
    """diagnostic_msgs/DiagnosticArray of statuses (``hardware_id``, if given, for all)."""
    msg = DiagnosticArray()
    msg.header.stamp = _time(stamp)
    msg.status = [
        DiagnosticStatus(
            level=bytes([s.level]),
            name=s.name,
            message=s.message,
            hardware_id=hardware_id or s.hardware_id,
            values=[KeyValue(key=k, value=v) for k, v in s.values.items()],
        )
        for s in statuses
    ]
    return msg


def declare_scenario(node: Node, mutable: frozenset[str] = frozenset()) -> Scenario:
    """Declare every scenario parameter on ``node`` and return the validated scenario.

    The parameters are read-only (``ros2 param set`` is refused with the reason), except those
    in ``mutable``, which the node applies while it runs. Raises ScenarioError (a ValueError)
    naming the parameter when a value is wrong.
    """
    values: dict[str, Any] = {}
    for name, spec in SCHEMA.items():
        descriptor = ParameterDescriptor(
            name=name,
            type=_PARAMETER_TYPES[spec.kind],
            description=spec.description
            + ('' if name in mutable else ' (read-only: fixed when the node starts)'),
            read_only=name not in mutable,
        )
        if spec.range is not None and spec.kind is float:
            low, high = spec.range
            descriptor.floating_point_range = [FloatingPointRange(from_value=low, to_value=high)]
        elif spec.range is not None and spec.kind is int:
            low, high = spec.range
            descriptor.integer_range = [
                IntegerRange(from_value=int(low), to_value=int(high), step=1)
            ]
        override = node._parameter_overrides.get(name)  # what the params file or -p gave
        given = override.value if override is not None else None
        if spec.kind is float and type(given) is int:
            # ROS reads `240` as an integer; vmv's scenario files take it as 240.0, so do the nodes
            node._parameter_overrides[name] = Parameter(name, value=float(given))
        if spec.kind is tuple and isinstance(given, list) and all(type(v) is int for v in given):
            node._parameter_overrides[name] = Parameter(name, value=[float(v) for v in given])
        try:
            parameter = node.declare_parameter(name, spec.default, descriptor)
        except InvalidParameterTypeException as error:
            kind = spec.kind.__name__
            raise ScenarioError(
                f'{name} must be of type {kind}, got {given!r} ({type(given).__name__})'
            ) from error
        except InvalidParameterValueException as error:
            expected = (
                f'in [{spec.range[0]:g}, {spec.range[1]:g}]' if spec.range else spec.kind.__name__
            )
            raise ScenarioError(f'{name} must be {expected}, got {given!r}') from error
        values[name] = tuple(parameter.value) if spec.kind is tuple else parameter.value
    return scenario_from_flat(values)


def node_help(
    name: str, summary: str, argv: list[str] | None = None, scenario: bool = True
) -> bool:
    """Print the node's usage if ``--help`` is among the non-ROS arguments; return whether it did."""
    args = remove_ros_args(list(sys.argv if argv is None else argv))[1:]
    if not {'-h', '--help'} & set(args):
        return False
    lines = [
        f'usage: {name} [--ros-args --params-file FILE.yaml] [-p NAME:=VALUE ...]',
        '',
        summary,
    ]
    if scenario:
        lines += [
            '',
            'parameters (dotted names, as in a scenario file under /**: ros__parameters):',
        ]
        lines += [
            f'  {s.name} ({s.kind.__name__}, default {s.default!r}): {s.description}'
            for s in SCHEMA.values()
        ]
    print('\n'.join(lines))
    return True
