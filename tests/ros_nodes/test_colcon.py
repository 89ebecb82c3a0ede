"""The package builds with colcon as ament_python and resolves like `ros2 run` resolves it."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
COLCON = Path(sys.executable).with_name('colcon')

pytestmark = pytest.mark.skipif(not COLCON.exists(), reason='colcon is part of the test extra')


def test_colcon_build_installs_nodes_where_ros2_run_looks(tmp_path: Path) -> None:
    source = tmp_path / 'src' / 'virtual_measurement_vehicle'
    shutil.copytree(
        REPO,
        source,
        ignore=shutil.ignore_patterns(
            '.git',
            '.venv',
            'runs',
            'build',
            'install',
            'log',
            '*.egg-info',
            '__pycache__',
            '.mypy_cache',
            '.ruff_cache',
            '.pytest_cache',
        ),
    )
    build = subprocess.run(
        [str(COLCON), 'build', '--base-paths', 'src'],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert build.returncode == 0, build.stdout + build.stderr
    prefix = tmp_path / 'install' / 'virtual_measurement_vehicle'
    site = next(prefix.glob('lib/python*/site-packages'))
    env = dict(os.environ, AMENT_PREFIX_PATH=str(prefix), PYTHONPATH=str(site))
    lookup = subprocess.run(
        [
            sys.executable,
            '-c',
            'from ament_index_python.packages import get_package_prefix as g; '
            "print(g('virtual_measurement_vehicle'))",
        ],
        env=env,
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert lookup.returncode == 0, lookup.stderr
    assert Path(lookup.stdout.strip()) == prefix
    for node in ('simulator', 'estimator', 'comparator'):
        executable = prefix / 'lib' / 'virtual_measurement_vehicle' / node
        assert executable.is_file(), node
        assert os.access(executable, os.X_OK), node
        result = subprocess.run(
            [str(executable), '--help'],
            env=env,
            capture_output=True,
            text=True,
            cwd=tmp_path,
            timeout=60,
        )
        assert result.returncode == 0, result.stderr
        assert f'usage: {node}' in result.stdout
        assert 'run.speed_m_s' in result.stdout
    assert (prefix / 'share' / 'virtual_measurement_vehicle' / 'config' / 'demo.yaml').is_file()
    assert (site / 'ros_nodes' / 'fastdds_profiles.xml').is_file()  # the nodes' Fast DDS timers
    share = prefix / 'share' / 'virtual_measurement_vehicle'
    for shipped in (
        'config/cases/true_christiansen_60.yaml',
        'config/studies/true_christiansen.yaml',
        'config/foxglove_layout.json',
        'data/dtu-rsgeo/RSGEO_1o40.dat',
    ):
        assert (share / shipped).is_file(), shipped
