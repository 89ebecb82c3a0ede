"""Shared fixtures: paths to ../shared/data and a private DDS domain on loopback per test."""

import itertools
import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / 'shared' / 'data'
# VMV_TEST_DOMAIN_START lets two test sessions on one machine use disjoint domains
_DOMAINS = itertools.count(int(os.environ.get('VMV_TEST_DOMAIN_START', 11 + os.getpid() % 40)))
# the whole session on loopback, subprocesses and Dask workers included, in a domain of its own
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(next(_DOMAINS) % 100 + 1))


@pytest.fixture
def shared_data() -> Path:
    """The project's reference data (never copied into the repository)."""
    assert SHARED_DATA.is_dir(), f'missing reference data at {SHARED_DATA}'
    return SHARED_DATA


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> int:
    """A ROS_DOMAIN_ID of this test's own, with discovery restricted to localhost."""
    domain = next(_DOMAINS) % 100 + 1
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    return domain
