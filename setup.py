"""Package metadata for colcon (ament_python) and pip; configuration lives in pyproject.toml."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'virtual_measurement_vehicle'

setup(
    packages=find_packages(include=['sim_core*', 'inverse*', 'bags*', 'ros_nodes*', 'vmv*']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', [*glob('config/*.yaml'), 'config/foxglove_layout.json']),
        (f'share/{PACKAGE}/config/cases', glob('config/cases/*.yaml')),
        (f'share/{PACKAGE}/config/studies', glob('config/studies/*.yaml')),
        (f'share/{PACKAGE}/data', ['data/README.md']),
        (f'share/{PACKAGE}/data/dtu-rsgeo', glob('data/dtu-rsgeo/*')),
        (f'share/{PACKAGE}/launch', glob('launch/*.launch.py')),
    ],
    entry_points={
        'console_scripts': [
            'vmv = vmv.cli:main',
            'vmv-simulator = ros_nodes.simulator:main',
            'vmv-estimator = ros_nodes.estimator:main',
            'vmv-comparator = ros_nodes.comparator:main',
            'vmv-replay = ros_nodes.replay:main',
            # names used by `ros2 run virtual_measurement_vehicle <node>`
            'simulator = ros_nodes.simulator:main',
            'estimator = ros_nodes.estimator:main',
            'comparator = ros_nodes.comparator:main',
            'replay = ros_nodes.replay:main',
        ],
    },
)
