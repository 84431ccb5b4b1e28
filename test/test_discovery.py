"""Discovery closed by default: a launched graph cannot be reached from another host.

The test makes two network namespaces joined by a veth pair (its own addresses, inside
those namespaces only: no traffic leaves them) and runs the demo device there. From the
other namespace, a participant that discovers its subnet hears a device started with
``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` (so the path between them works) and hears nothing
of the same device launched by the launcher with the default, while a participant on the
device's own host still does. Needs root and iproute2 (skipped otherwise)."""
import json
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


@pytest.fixture
def two_hosts_addressed():
    with network_namespaces() as hosts:
        yield hosts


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


def _cyclone(ns, peer, interface, seconds, env):
    """nodekit.foreign_peer in namespace ``ns``: Cyclone DDS, multicast off, discovery sent
    to ``peer`` only; it says enable to the device and watches its state."""
    p = _in(ns, ['-m', 'nodekit.foreign_peer', '--domain', env[0].split('=')[1], '--peer', peer,
                 *(['--interface', interface] if interface else []), '--seconds', str(seconds),
                 '--command', '/l4/device', 'enable', '--watch', '/l4/device',
                 '--until-state', 'ENABLED'], env)
    out = p.communicate(timeout=seconds + 30)[0]
    return json.loads(out.strip().splitlines()[-1]), out


@pytest.mark.parametrize('opened', [False, True], ids=['default', 'subnet'])
def test_a_unicast_peer_on_another_host_cannot_reach_a_default_graph(two_hosts_addressed,
                                                                      opened):
    """The attack of issue 24: a participant of another vendor on another host names the
    robot host as its unicast peer (no multicast). With the defaults it matches nothing and
    cannot command the device, while a client on the robot host still can; a graph opened
    with ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` is reachable and obeys it (the control)."""
    host_a, host_b, addr_a, _ = two_hosts_addressed
    domain = str(int(os.environ.get('ROS_DOMAIN_ID', '0')) % 200 + 20)
    env = [f'ROS_DOMAIN_ID={domain}']
    graph = _in(host_a, ['-c', LAUNCH], env + (['ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET']
                                              if opened else []),
                unset=('ROS_STATIC_PEERS', 'FASTRTPS_DEFAULT_PROFILES_FILE',
                       'FASTDDS_DEFAULT_PROFILES_FILE')
                + (() if opened else ('ROS_AUTOMATIC_DISCOVERY_RANGE',)))
    try:
        time.sleep(3.0)
        remote, out = _cyclone(host_b, addr_a, None, 10 if not opened else 15, env)
        if opened:
            assert remote['matched_readers'] > 0 and remote['states'][-1:] == ['ENABLED'], \
                f'the control failed: an opened graph was not reachable\n{out}'
            return
        assert remote == {'matched_readers': 0, 'matched_writers': 0, 'states': []}, \
            f'a default graph was reachable from another host\n{out}'
        local, out = _cyclone(host_a, '127.0.0.1', 'lo', 15, env)
        assert local['states'][-1:] == ['ENABLED'], \
            f'a client on the robot host could not command the device\n{out}'
    finally:
        graph.terminate()
        graph.communicate(timeout=30)


def test_the_esd_graph_split_across_two_hosts_runs_with_its_console_on_the_other():
    """bench/bench_split_hosts.py, short: the master console on the other namespace (UDPv4
    over the veth), the rest of the graph on this one, against the console beside the graph.
    Across the hosts the console's samples reach the teleop and become motor commands, the
    loops keep at least half the rates they have with the console beside them in the same
    run (the machine's speed moves both: a slow VM starves the servo loops of either), and
    the extra latency is measured; the loss and latency bars are the benchmark's
    (docs/safety.md), not this test's."""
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
        assert all(lp['rate_hz'] > 0.0 for lp in p['loops'].values()), p['loops']
    one, two = r['one host']['loops'], r['two hosts']['loops']
    assert all(two[k]['rate_hz'] >= 0.5 * one[k]['rate_hz'] for k in one), (one, two)
    assert all(abs(v) < 1000.0 for v in r['extra_latency_ms'].values()), r['extra_latency_ms']
