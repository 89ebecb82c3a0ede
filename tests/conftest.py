"""Shared fixtures: a private DDS domain on loopback per test."""

import itertools
import os

import pytest

# VMV_TEST_DOMAIN_START lets two test sessions on one machine use disjoint domains
_DOMAINS = itertools.count(int(os.environ.get('VMV_TEST_DOMAIN_START', 11 + os.getpid() % 40)))
# the whole session on loopback, subprocesses and Dask workers included, in a domain of its own
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(next(_DOMAINS) % 100 + 1))


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> int:
    """A ROS_DOMAIN_ID of this test's own, with discovery restricted to localhost."""
    domain = next(_DOMAINS) % 100 + 1
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    return domain
