"""Test session setup: an isolated DDS domain (localhost discovery only) for the whole
session and its child processes, and rclpy initialised once per session."""
import pytest

from nodekit.testing import isolate_dds

DOMAIN = isolate_dds()


@pytest.fixture(scope='session')
def ros():
    """rclpy, initialised once for the session; yields the context."""
    import rclpy
    rclpy.init()
    yield rclpy
    rclpy.try_shutdown()


@pytest.fixture
def node(ros):
    """A fresh helper node in the test process, destroyed after the test."""
    import uuid
    n = ros.create_node(f'test_{uuid.uuid4().hex[:8]}')
    yield n
    n.destroy_node()
