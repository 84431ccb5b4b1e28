#!/usr/bin/env python3
"""ESD graph at its default rates: achieved rates, message loss, console->motor latency, CPU.

Runs the whole graph (closed loop, the scripted circle, console and servo loops at 500 Hz,
tracker at 60 Hz) and, after a warm-up, measures over a window:
- loop rates of the console, servo drive and mock hardware (their own period statistics);
- loss on the first hop (console -> teleop, per hand) and the last (servo_drive -> mock_arm,
  per arm): 1 - received / sent over the window, from the nodes' traffic counters;
- latency from a console sample to the motor command it causes, measured by mock_arm as
  now - the console stamp carried through teleop, ik, controller and servo drive;
- CPU of every node process (psutil).
Writes bench/results/esd_graph.json.   python bench/bench_esd_graph.py [--seconds 20]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from nodekit.testing import isolate_dds  # noqa: E402

isolate_dds()

from esd_robot.launch.esd import graph, parser  # noqa: E402
from graph_probe import GraphProbe, counter, loop_rate  # noqa: E402
from nodekit.node import executor_kind  # noqa: E402

NS = '/esd'


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=20.0)
    ap.add_argument('--warmup', type=float, default=8.0)
    ap.add_argument('--rate', type=float, default=None,
                    help='console, servo and hardware loop rate (default: config/esd.yaml)')
    args = ap.parse_args()
    launch_args = parser().parse_args(['--mode', 'closed_loop', '--cycles', '1000'])
    nodes = graph(launch_args)
    if args.rate:
        for n in nodes:
            if n.name in ('master_console', 'teleop', 'servo_drive', 'mock_arm'):
                n.params['rate_hz'] = args.rate
    probe = GraphProbe(nodes)
    probe.start(args.warmup)
    before, after, cpu = probe.measure(args.seconds)
    probe.stop()
    died = [line for line in probe.lines if 'died' in line or 'ERROR' in line]
    if died:
        print('\n'.join(died[:20]), file=sys.stderr)

    def delta(node: str, key: str) -> int:
        return counter(after, f'{NS}/{node}', key) - counter(before, f'{NS}/{node}', key)

    hops = {}
    for hand in ('left', 'right'):
        sent, got = delta('master_console', f'{hand}/measured_cp'), delta('teleop',
                                                                         f'{hand}/measured_cp')
        hops[f'console->teleop {hand}'] = {'sent': sent, 'received': got}
    for arm in ('lifter', 'dissector'):
        sent, got = delta('servo_drive', f'{arm}/servo_jp'), delta('mock_arm', f'{arm}/servo_jp')
        hops[f'servo_drive->mock_arm {arm}'] = {'sent': sent, 'received': got}
    for h in hops.values():
        h['loss_pct'] = 100.0 * (1.0 - h['received'] / h['sent']) if h['sent'] else float('nan')
        h['rate_hz'] = h['sent'] / args.seconds
    traffic = after.get(f'{NS}/mock_arm: traffic', {})
    result = {
        'seconds': args.seconds, 'rate_hz': args.rate or 'config',
        'executor': executor_kind(),
        'loop_rate_hz': {
            'master_console': loop_rate(after, f'{NS}/master_console', 'device'),
            'servo_drive': loop_rate(after, f'{NS}/servo_drive', 'servo'),
            'mock_arm': loop_rate(after, f'{NS}/mock_arm', 'physics')},
        'hops': hops,
        'latency_console_to_motor_ms': {'p50': float(traffic.get('latency_p50_ms', 'nan')),
                                        'p99': float(traffic.get('latency_p99_ms', 'nan'))},
        'cpu_pct': cpu, 'cpu_total_pct': sum(cpu.values()),
    }
    out = Path(__file__).resolve().parent / 'results' / 'esd_graph.json'
    out.write_text(json.dumps(result, indent=2) + '\n')
    print(json.dumps(result, indent=2))


if __name__ == '__main__':
    main()
