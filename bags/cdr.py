"""CDR through rosbags' Jazzy type store (no ROS): diagnostics, decoding, and the reference for
the hand-written serialisers of bags/fast_cdr.py."""

from functools import cache
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from bags.records import Joints, Odometry, Status
from bags.topics import CLOCK, DIAGNOSTICS, ODOMETRY

__all__ = [
    'clock_cdr_reference',
    'deserialize',
    'diagnostics_cdr',
    'joints_cdr_reference',
    'odometry_cdr_reference',
    'typestore',
]


@cache
def typestore() -> Typestore:
    """The ROS 2 Jazzy type store (message definitions and type hashes)."""
    return get_typestore(Stores.ROS2_JAZZY)


def _time(stamp_ns: int) -> Any:
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    return typestore().types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec)


def _header(stamp_ns: int, frame_id: str) -> Any:
    return typestore().types['std_msgs/msg/Header'](stamp=_time(stamp_ns), frame_id=frame_id)


def joints_cdr_reference(record: Joints) -> bytes:
    """CDR of a sensor_msgs/JointState."""
    msg = typestore().types['sensor_msgs/msg/JointState'](
        header=_header(record.stamp_ns, record.frame_id),
        name=list(record.names),
        position=np.array(record.positions, dtype=np.float64),
        velocity=np.array(record.velocities, dtype=np.float64),
        effort=np.array([], dtype=np.float64),
    )
    return bytes(typestore().serialize_cdr(msg, 'sensor_msgs/msg/JointState'))


def odometry_cdr_reference(record: Odometry) -> bytes:
    """CDR of a nav_msgs/Odometry with x = s and linear.x = speed."""
    T = typestore().types
    pose = T['geometry_msgs/msg/PoseWithCovariance'](
        pose=T['geometry_msgs/msg/Pose'](
            position=T['geometry_msgs/msg/Point'](x=record.s_m, y=0.0, z=0.0),
            orientation=T['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0),
        ),
        covariance=np.zeros(36),
    )
    twist = T['geometry_msgs/msg/TwistWithCovariance'](
        twist=T['geometry_msgs/msg/Twist'](
            linear=T['geometry_msgs/msg/Vector3'](x=record.speed_m_s, y=0.0, z=0.0),
            angular=T['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=0.0),
        ),
        covariance=np.zeros(36),
    )
    msg = T[ODOMETRY.msgtype](
        header=_header(record.stamp_ns, record.frame_id),
        child_frame_id=record.child_frame_id,
        pose=pose,
        twist=twist,
    )
    return bytes(typestore().serialize_cdr(msg, ODOMETRY.msgtype))


def clock_cdr_reference(stamp_ns: int) -> bytes:
    """CDR of a rosgraph_msgs/Clock."""
    msg = typestore().types[CLOCK.msgtype](clock=_time(stamp_ns))
    return bytes(typestore().serialize_cdr(msg, CLOCK.msgtype))


def diagnostics_cdr(stamp_ns: int, statuses: list[Status]) -> bytes:
    """CDR of a diagnostic_msgs/DiagnosticArray."""
    T = typestore().types
    msg = T[DIAGNOSTICS.msgtype](
        header=_header(stamp_ns, ''),
        status=[
            T['diagnostic_msgs/msg/DiagnosticStatus'](
                level=s.level,
                name=s.name,
                message=s.message,
                hardware_id=s.hardware_id,
                values=[
                    T['diagnostic_msgs/msg/KeyValue'](key=k, value=v) for k, v in s.values.items()
                ],
            )
            for s in statuses
        ],
    )
    return bytes(typestore().serialize_cdr(msg, DIAGNOSTICS.msgtype))


def deserialize(data: bytes | memoryview, msgtype: str) -> Any:
    """Message object of type ``msgtype`` from CDR bytes."""
    return typestore().deserialize_cdr(bytes(data), msgtype)


def statuses_of(msg: Any) -> list[Status]:
    """The statuses of a decoded diagnostic_msgs/DiagnosticArray."""
    return [
        Status(
            name=s.name,
            level=int(s.level),
            message=s.message,
            values={kv.key: kv.value for kv in s.values},
            hardware_id=s.hardware_id,
        )
        for s in msg.status
    ]


def parse_diagnostics(data: bytes | memoryview) -> list[Status]:
    """The statuses of a /diagnostics message in CDR (rare messages: the type store decodes)."""
    return statuses_of(deserialize(data, DIAGNOSTICS.msgtype))
