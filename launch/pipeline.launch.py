"""Launch the vmv pipeline (comparator, estimator, simulator) on one scenario file.

ros2 launch virtual_measurement_vehicle pipeline.launch.py scenario:=/path/to/scenario.yaml
ros2 launch virtual_measurement_vehicle pipeline.launch.py namespace:=car2  # one of several vehicles

Ctrl-C ends the three nodes cleanly (status 0): the comparator writes the interrupted run's report.
"""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, RegisterEventHandler, Shutdown
from launch.event_handlers import OnProcessExit
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

PACKAGE = 'virtual_measurement_vehicle'


def generate_launch_description() -> LaunchDescription:
    """Three nodes sharing one params file; the launch ends when the comparator has reported."""
    default = Path(get_package_share_directory(PACKAGE)) / 'config' / 'demo.yaml'
    scenario = LaunchConfiguration('scenario')
    namespace = LaunchConfiguration('namespace')
    nodes = {
        name: Node(
            package=PACKAGE,
            executable=name,
            name=name,
            namespace=namespace,
            parameters=[scenario],
            output='screen',
        )
        for name in ('comparator', 'estimator', 'simulator')
    }
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                'scenario', default_value=str(default), description='scenario (ROS 2 params) file'
            ),
            DeclareLaunchArgument(
                'namespace',
                default_value='',
                description='namespace of the vehicle (runs/<namespace>/<scenario>/)',
            ),
            *nodes.values(),
            RegisterEventHandler(
                OnProcessExit(target_action=nodes['comparator'], on_exit=[Shutdown()])
            ),
        ]
    )
