"""Which network a node's DDS participant listens on: this host only, unless asked.

Fast DDS (2.14, in these wheels) binds its UDP ports on every interface and answers any
unicast discovery message: ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` only turns multicast
off and adds 127.0.0.1 as a peer, so a participant on another host that names this one as
its peer still discovers the graph and can command it. A node of this project therefore
gets a transport profile (``config/dds/this_host_only.xml``: shared memory and UDPv4 on the
loopback interface, the built-in transports off) unless the environment opens it:

=====================================================  ===================================
environment                                            the node listens on
=====================================================  ===================================
nothing set, or ``ROS_AUTOMATIC_DISCOVERY_RANGE``      shared memory and 127.0.0.1 only
``=LOCALHOST``
``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` (or           every interface (Fast DDS's default:
``SYSTEM_DEFAULT``), or ``ROS_STATIC_PEERS``           multicast discovery on the subnet,
                                                       or the named peers)
``FASTDDS_DEFAULT_PROFILES_FILE`` or                   what that profile says (a user's own
``FASTRTPS_DEFAULT_PROFILES_FILE``                     profile always wins)
=====================================================  ===================================

``FASTDDS_BUILTIN_TRANSPORTS`` has no effect in these wheels. The launcher gives every node
:func:`dds_environment` and every node's entry point applies it to its own process before
``rclpy.init`` (``ros2 run`` included).
"""
from __future__ import annotations

import os
from collections.abc import Mapping, MutableMapping
from pathlib import Path

PROFILE_VARS = ('FASTDDS_DEFAULT_PROFILES_FILE', 'FASTRTPS_DEFAULT_PROFILES_FILE')
OPEN_RANGES = ('SUBNET', 'SYSTEM_DEFAULT')
THIS_HOST_PROFILE = Path(__file__).resolve().parent.parent / 'config' / 'dds' / \
    'this_host_only.xml'


def exposure(env: Mapping[str, str]) -> str:
    """``this host``, ``opened`` (subnet or static peers) or ``user profile``."""
    if any(env.get(v) for v in PROFILE_VARS):
        return 'user profile'
    if env.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').upper() in OPEN_RANGES or \
            env.get('ROS_STATIC_PEERS'):
        return 'opened'
    return 'this host'


def dds_environment(env: Mapping[str, str]) -> dict[str, str]:
    """What to add to ``env`` for a node: the this-host-only profile and discovery range
    when nothing in ``env`` opens the node or names a profile of its own; else nothing."""
    if exposure(env) != 'this host':
        return {}
    return {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
            'FASTRTPS_DEFAULT_PROFILES_FILE': str(THIS_HOST_PROFILE)}


def close_by_default(env: MutableMapping[str, str] | None = None) -> None:
    """Apply :func:`dds_environment` to ``env`` (this process's environment): before
    ``rclpy.init``."""
    env = os.environ if env is None else env
    env.update(dds_environment(env))
