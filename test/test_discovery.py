"""Discovery closed by default: a launched graph cannot be reached from another host.

The test makes two network namespaces joined by a veth pair (its own addresses, inside
those namespaces only: no traffic leaves them) and runs the demo device there. From the
other namespace, a participant that discovers its subnet hears a device started with
``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` (so the path between them works) and hears nothing
of the same device launched by the launcher with the default, while a participant on the
device's own host still does. Needs root and iproute2 (skipped otherwise)."""
import os
import shutil
import subprocess
import sys
import textwrap
import time

import pytest

from nodekit.testing import REPO

pytestmark = pytest.mark.skipif(os.geteuid() != 0 or shutil.which('ip') is None,
                                reason='needs root and iproute2 for network namespaces')

PROBE = textwrap.dedent('''
    import sys, time, rclpy
    from lab_robots_msgs.msg import OperatingState
    from nodekit import qos
    rclpy.init()
    n = rclpy.create_node('probe')
    got = []
    n.create_subscription(OperatingState, '/l4/device/operating_state',
                          lambda m: got.append(m.state), qos.STATE)
    t0 = time.monotonic()
    while time.monotonic() - t0 < float(sys.argv[1]) and not got:
        rclpy.spin_once(n, timeout_sec=0.1)
    print('HEARD' if got else 'NOTHING')
''')
LAUNCH = ("import sys\nfrom nodekit.launcher import Launcher, NodeSpec\n"
          "sys.exit(Launcher([NodeSpec('device', 'nodekit.demo.device', namespace='/l4')], "
          "duration_s=25.0).run())")


@pytest.fixture
def two_hosts():
    a, b = f'lr{os.getpid()}a', f'lr{os.getpid()}b'
    va, vb = f'v{os.getpid() % 100000}a', f'v{os.getpid() % 100000}b'
    net = f'10.{os.getpid() % 200 + 20}.0'
    cmds = [['netns', 'add', a], ['netns', 'add', b],
            ['link', 'add', va, 'type', 'veth', 'peer', 'name', vb],
            ['link', 'set', va, 'netns', a], ['link', 'set', vb, 'netns', b],
            ['-n', a, 'addr', 'add', f'{net}.1/24', 'dev', va],
            ['-n', b, 'addr', 'add', f'{net}.2/24', 'dev', vb]]
    for ns, dev in ((a, va), (b, vb)):
        cmds += [['-n', ns, 'link', 'set', dev, 'up'], ['-n', ns, 'link', 'set', 'lo', 'up'],
                 ['-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', dev]]
    try:
        for c in cmds:
            subprocess.run(['ip', *c], check=True, capture_output=True)
        yield a, b
    finally:
        for ns in (a, b):
            subprocess.run(['ip', 'netns', 'delete', ns], capture_output=True)


def _in(ns, args, env, unset=()):
    opts = [x for name in unset for x in ('-u', name)]
    return subprocess.Popen(['ip', 'netns', 'exec', ns, 'env', *opts, *env, sys.executable,
                             *args],
                            cwd=str(REPO), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


def _probe(ns, seconds, discovery, env):
    p = _in(ns, ['-c', PROBE, str(seconds)], env + [f'ROS_AUTOMATIC_DISCOVERY_RANGE={discovery}'])
    out = p.communicate(timeout=seconds + 30)[0]
    return 'HEARD' in out, out


def test_a_launched_graph_is_not_reachable_from_another_host(two_hosts):
    host_a, host_b = two_hosts
    domain = str(int(os.environ.get('ROS_DOMAIN_ID', '0')) % 200 + 20)
    env = [f'ROS_DOMAIN_ID={domain}']
    # the path works: a device that opens itself to the subnet is heard from the other host
    dev = _in(host_a, ['-m', 'nodekit.demo.device', '--ros-args', '-r', '__ns:=/l4',
                       '-r', '__node:=device'], env + ['ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET'])
    try:
        time.sleep(2.0)
        heard, out = _probe(host_b, 15, 'SUBNET', env)
        assert heard, f'the control failed: the two namespaces do not discover each other\n{out}'
    finally:
        dev.kill()
        dev.communicate()
    # the default of a launched graph: this host only
    graph = _in(host_a, ['-c', LAUNCH], env,
                unset=('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_STATIC_PEERS'))
    try:
        time.sleep(2.0)
        heard, out = _probe(host_b, 10, 'SUBNET', env)
        assert not heard, 'a default graph was reachable from another host'
        heard, out = _probe(host_a, 10, 'LOCALHOST', env)
        assert heard, f'the graph is not reachable on its own host either\n{out}'
    finally:
        graph.terminate()
        graph.communicate(timeout=30)
