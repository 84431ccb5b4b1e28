#!/usr/bin/env python3
"""The ESD graph split across two hosts: the master console on one, the rest on the other
(docs/safety.md), against the same graph on one host, in one invocation.

    python bench/bench_split_hosts.py [--seconds 30] [--warmup 10]     (root: ip netns)

Two network namespaces joined by a veth pair stand in for the two hosts
(nodekit.testing.network_namespaces: addresses of their own, nothing leaves them). Host A
runs every node of the ESD graph but the console (real time, the launcher, discovery opened
to the subnet: ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``, the multi-host recipe) and the probe
(bench/graph_probe.py: /diagnostics only); the master console runs on host A too ("one
host", Fast DDS's default transports: shared memory) or on host B ("two hosts": the console
with UDPv4 only, ``config/dds/udp_only.xml``, as between two machines; the namespaces share
/dev/shm, so with shared memory on both ends its samples would not cross the veth). The
bytes that crossed the veth during each placement are counted from its interface counters
(a placement whose console traffic did not cross it is refused). Measured, from the nodes'
own counters and stamps: the loss of every hop (the console -> teleop hops cross the veth),
the loop rates, and the console -> motor command latency (p50 / p99); the extra latency of
the split is the difference of the two placements. Bars (the real-time issue's): loss
< 0.5 % per hop, loop rates >= 99 % of nominal. Writes bench/results/split_hosts.json.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

UDP_ONLY = ROOT / 'config' / 'dds' / 'udp_only.xml'
# host of the console, and its own environment
PLACEMENTS = {'one host': ('a', []),
              'two hosts': ('b', [f'FASTRTPS_DEFAULT_PROFILES_FILE={UDP_ONLY}'])}


def veth_bytes(ns: str) -> int:
    """Bytes received and sent by the namespace's interfaces but loopback."""
    import subprocess
    out = subprocess.run(['ip', '-n', ns, '-j', '-s', 'link', 'show'], capture_output=True,
                         text=True, check=True).stdout
    return sum(i['stats64']['rx']['bytes'] + i['stats64']['tx']['bytes']
               for i in json.loads(out) if i.get('ifname') != 'lo')


def graph_side(seconds: float, warmup: float) -> dict:
    """Host A: the ESD graph without its console, measured (prints the JSON)."""
    env = {k: os.environ.get(k) for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')}
    from bench_esd_graph import hops          # (its import isolates DDS: undone below)
    from graph_probe import GraphProbe, hop_table, loop_stats
    os.environ.update({k: v for k, v in env.items() if v is not None})

    from esd_robot.launch.esd import graph, parser
    from nodekit.launcher import failure_lines
    nodes = [n for n in graph(parser().parse_args(['--clock', 'realtime', '--cycles', '1000']))
             if n.name != 'master_console']
    probe = GraphProbe(nodes)
    probe.start(warmup)
    before, after, cpu = probe.measure(seconds)
    probe.stop()
    ns = '/esd'
    sd = after.get(f'{ns}/servo_drive: traffic', {})
    return {
        'hops': hop_table(before, after, ns, hops(), seconds),
        'loops': {name: loop_stats(after, before, f'{ns}/{node}', loop) for name, (node, loop)
                  in {'master_console': ('master_console', 'device'),
                      'mock_arm': ('mock_arm', 'hardware'),
                      'servo_drive lifter': ('servo_drive', 'servo lifter'),
                      'servo_drive dissector': ('servo_drive', 'servo dissector')}.items()},
        'latency_ms': {k: float(sd.get(f'console_to_command_{k}_ms', 'nan'))
                       for k in ('p50', 'p99')},
        'cpu_total_pct': sum(cpu.values()), 'errors': failure_lines(probe.lines)[:10]}


def run(seconds: float, warmup: float) -> dict:
    from esd_robot.launch.esd import NS
    from nodekit.launcher import config_path
    from nodekit.testing import in_namespace, network_namespaces
    domain = os.getpid() % 100 + 100
    env = [f'ROS_DOMAIN_ID={domain}', 'ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET']
    results = {}
    with network_namespaces() as (a, b, ip_a, ip_b):
        hosts = {'a': a, 'b': b}
        for placement, (host, extra) in PLACEMENTS.items():
            crossed0 = veth_bytes(b)
            console = in_namespace(hosts[host], [
                '-m', 'console.nodes.master_console', '--ros-args', '-r', f'__ns:={NS}',
                '--params-file', config_path('esd.yaml'), '-p', 'cycles:=1000.0'],
                env + extra, unset=('ROS_STATIC_PEERS',))
            side = in_namespace(a, [str(Path(__file__).resolve()), '--graph-side',
                                    '--seconds', str(seconds), '--warmup', str(warmup)],
                                env, unset=('ROS_STATIC_PEERS',))
            try:
                out = side.communicate(timeout=seconds + warmup + 120)[0]
            finally:
                console.terminate()
                console.communicate(timeout=30)
            line = [s for s in out.splitlines() if s.startswith('{"hops"')]
            if not line:
                raise SystemExit(f'{placement}: the graph side printed no result:\n{out[-3000:]}')
            results[placement] = json.loads(line[-1])
            r = results[placement]
            r['veth_bytes'] = veth_bytes(b) - crossed0
            if host == 'b' and r['veth_bytes'] < 1000 * (seconds + warmup):
                raise SystemExit(f'{placement}: only {r["veth_bytes"]} bytes crossed the veth: '
                                 'the console did not talk over the network')
            worst = max(h['loss_pct'] for h in r['hops'].values())
            console_loss = max(h['loss_pct'] for k, h in r['hops'].items()
                               if k.startswith('master_console'))
            print(f"{placement:9s}: console -> command p50 {r['latency_ms']['p50']:.2f} / p99 "
                  f"{r['latency_ms']['p99']:.2f} ms, console -> teleop loss "
                  f"{console_loss:.2f} %, worst hop {worst:.2f} %, loops " + ' / '.join(
                      f"{lp['rate_hz']:.1f}" for lp in r['loops'].values()) +
                  f" Hz, CPU {r['cpu_total_pct']:.0f} %, {r['veth_bytes'] / 1e6:.1f} MB over "
                  'the veth', flush=True)
    one, two = results['one host'], results['two hosts']
    results['extra_latency_ms'] = {k: two['latency_ms'][k] - one['latency_ms'][k]
                                   for k in ('p50', 'p99')}
    results['addresses'] = [ip_a, ip_b]
    return results


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=30.0)
    ap.add_argument('--warmup', type=float, default=10.0)
    ap.add_argument('--graph-side', action='store_true', help=argparse.SUPPRESS)
    ap.add_argument('--out', type=Path, default=ROOT / 'bench' / 'results' / 'split_hosts.json')
    args = ap.parse_args()
    if args.graph_side:
        print(json.dumps(graph_side(args.seconds, args.warmup)), flush=True)
        return 0
    t0 = time.time()
    results = run(args.seconds, args.warmup)
    results['date'] = time.strftime('%Y-%m-%d %H:%M', time.localtime(t0))
    args.out.write_text(json.dumps(results, indent=1) + '\n')
    e = results['extra_latency_ms']
    print(f"extra latency of the split: p50 {e['p50']:+.2f} ms, p99 {e['p99']:+.2f} ms; "
          f'{args.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
