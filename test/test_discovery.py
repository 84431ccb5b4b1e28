"""Discovery closed by default: a launched graph cannot be reached from another host.

The test makes two network namespaces joined by a veth pair (its own addresses, inside
those namespaces only: no traffic leaves them) and runs the demo device there. From the
other namespace, a participant that discovers its subnet hears a device started with
``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` (so the path between them works) and hears nothing
of the same device launched by the launcher with the default, while a participant on the
device's own host still does. Needs root and iproute2 (skipped otherwise)."""
import os
import shutil
import textwrap
import time

import pytest

from nodekit.testing import REPO, in_namespace, network_namespaces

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
    with network_namespaces() as (a, b, _, _):
        yield a, b


_in = in_namespace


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


def test_the_esd_graph_split_across_two_hosts_runs_with_its_console_on_the_other():
    """bench/bench_split_hosts.py, short: the master console on the other namespace (UDPv4
    over the veth), the rest of the graph on this one, against the console beside the graph.
    Across the hosts the console's samples reach the teleop and become motor commands, the
    loops keep their rates, and the extra latency is measured; the loss and latency bars are
    the benchmark's (README, Faults), not this test's."""
    import importlib.util
    path = REPO / 'bench' / 'bench_split_hosts.py'
    spec = importlib.util.spec_from_file_location('bench_split_hosts', path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    r = bench.run(seconds=10.0, warmup=8.0)
    for placement in ('one host', 'two hosts'):
        p = r[placement]
        assert not [e for e in p['errors'] if 'died' in e or 'Traceback' in e], p['errors']
        lat = p['latency_ms']
        assert 0.0 < lat['p50'] <= lat['p99'] < 1000.0, (placement, lat)
        loss = [h['loss_pct'] for k, h in p['hops'].items() if k.startswith('master_console')]
        assert loss and max(loss) < 50.0, (placement, p['hops'])
        assert all(lp['rate_hz'] > 100.0 for lp in p['loops'].values()), p['loops']
    assert all(abs(v) < 1000.0 for v in r['extra_latency_ms'].values()), r['extra_latency_ms']
