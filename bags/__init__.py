"""rosbag2/MCAP writing and reading of vmv runs (rosbags and mcap only, no ROS)."""

from bags.cdr import deserialize, diagnostics_cdr, parse_diagnostics
from bags.errors import BagError
from bags.fast_cdr import (
    clock_cdr,
    clock_cdr_many,
    joints_cdr,
    joints_cdr_many,
    odometry_cdr,
    odometry_cdr_many,
    parse_joints,
    parse_odometry,
)
from bags.info import BagInfo, Grid, TopicInfo, bag_info, format_info
from bags.loss import LossCounter, LossReport, stamp_from_cdr
from bags.reader import JointSeries, RunBag, bag_topics, raw_messages, read_run_bag
from bags.recorder import BagRecorder, recorded_qos
from bags.records import Joints, Odometry, Status, StatusLevel
from bags.repair import RepairReport, repair_bag
from bags.scan import McapScan, check_bag
from bags.topics import (
    CLOCK,
    COUNTED_TOPICS,
    DIAGNOSTICS,
    ESTIMATE,
    GRID_TOPICS,
    MEASUREMENT,
    ODOMETRY,
    STATE,
    TOPICS,
    TRUTH,
    Topic,
)

__all__ = [
    'CLOCK',
    'COUNTED_TOPICS',
    'DIAGNOSTICS',
    'ESTIMATE',
    'GRID_TOPICS',
    'MEASUREMENT',
    'ODOMETRY',
    'STATE',
    'TOPICS',
    'TRUTH',
    'BagError',
    'BagInfo',
    'BagRecorder',
    'Grid',
    'JointSeries',
    'Joints',
    'LossCounter',
    'LossReport',
    'McapScan',
    'Odometry',
    'RepairReport',
    'RunBag',
    'Status',
    'StatusLevel',
    'Topic',
    'TopicInfo',
    'bag_info',
    'bag_topics',
    'check_bag',
    'clock_cdr',
    'clock_cdr_many',
    'deserialize',
    'diagnostics_cdr',
    'format_info',
    'joints_cdr',
    'joints_cdr_many',
    'odometry_cdr',
    'odometry_cdr_many',
    'parse_diagnostics',
    'parse_joints',
    'parse_odometry',
    'raw_messages',
    'read_run_bag',
    'recorded_qos',
    'repair_bag',
    'stamp_from_cdr',
]
