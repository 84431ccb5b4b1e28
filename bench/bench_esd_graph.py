#!/usr/bin/env python3
"""ESD graph in real time: achieved rates, loss on every hop, latency, CPU; executors; rates.

Runs the whole graph in real time (closed loop, the scripted circle; the console chain and
the motor bus at ``--rate``, the tracker at 60 Hz) and, after a warm-up, measures over a
window, from the nodes' own counters and statistics on /diagnostics (the probe subscribes to
nothing else):
- loop rates of the console, the servo drive (one loop per arm, clocked by the encoder
  samples) and the mock's motor bus, with their late ticks and overruns;
- loss on every hop of both arms' chains (1 - received / sent over the window);
- latency from a console sample to the motor command it causes (servo_drive, from the
  stamps), per hop on the way (teleop, ik, feedback_controller), and from a bus cycle's
  encoder sample to its command (the drive's answer, at the mock);
- CPU of every node process (psutil, all threads).

``--executors events single`` runs the same graph on each executor in one invocation and
prints the ratio; ``--rates 200 300 400`` sweeps the rate and reports the highest that meets
the bars (loops >= 99 % of nominal, loss < 0.5 % on every hop, console -> command p99 < 5 ms).
Writes bench/results/esd_graph.json.

    python bench/bench_esd_graph.py [--seconds 20] [--rates 200] [--executors events single]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from nodekit.testing import isolate_dds  # noqa: E402

isolate_dds()

from esd_robot.launch.esd import graph, parser  # noqa: E402
from graph_probe import (GraphProbe, cpu_ratios, hop_table, loop_stats,  # noqa: E402
                         summary_line)
from nodekit.launcher import compose_graph, failure_lines  # noqa: E402

NS = '/esd'
ARMS, HANDS = ('lifter', 'dissector'), ('left', 'right')
BARS = {'loop_pct': 99.0, 'loss_pct': 0.5, 'p99_ms': 5.0}


def hops() -> dict[str, tuple[str, str, str, str]]:
    h = {}
    for arm, hand in zip(ARMS, HANDS):
        h[f'master_console->teleop {hand}'] = ('master_console', f'{hand}/measured_cp',
                                              'teleop', f'{hand}/measured_cp')
        h[f'teleop->ik {arm}'] = ('teleop', f'{arm}/setpoint_cp', 'ik', f'{arm}/setpoint_cp')
        h[f'ik->feedback_controller {arm}'] = ('ik', f'{arm}/configuration/setpoint_js',
                                               'feedback_controller',
                                               f'{arm}/configuration/setpoint_js')
        h[f'feedback_controller->servo_drive {arm}'] = (
            'feedback_controller', f'{arm}/actuators/setpoint_js', 'servo_drive',
            f'{arm}/actuators/setpoint_js')
        h[f'mock_arm->servo_drive {arm}'] = ('mock_arm', f'{arm}/measured_js', 'servo_drive',
                                             f'{arm}/measured_js')
        h[f'servo_drive->mock_arm {arm}'] = ('servo_drive', f'{arm}/servo_jp', 'mock_arm',
                                             f'{arm}/servo_jp')
    return h


def run(rate: float, seconds: float, warmup: float, executor: str,
        record: str | None = None, apart: bool = False) -> dict:
    os.environ['LAB_EXECUTOR'] = executor
    argv = ['--mode', 'closed_loop', '--cycles', '1000', '--clock', 'realtime']
    nodes = graph_of(argv + (['--record', record] if record else []), apart)
    for n in nodes:
        if n.name in ('master_console', 'teleop', 'mock_arm'):
            n.params['rate_hz'] = rate
        if n.name == 'servo_drive':
            n.params['bus_rate_hz'] = rate
    probe = GraphProbe(nodes)
    probe.start(warmup)
    before, after, cpu = probe.measure(seconds)
    probe.stop()
    died = failure_lines(probe.lines)
    loops = {name: loop_stats(after, before, f'{NS}/{node}', loop) for name, (node, loop) in {
        'master_console': ('master_console', 'device'), 'mock_arm': ('mock_arm', 'hardware'),
        'servo_drive lifter': ('servo_drive', 'servo lifter'),
        'servo_drive dissector': ('servo_drive', 'servo dissector')}.items()}
    traffic = {n: after.get(f'{NS}/{n}: traffic', {}) for n in
               ('teleop', 'ik', 'feedback_controller', 'servo_drive', 'mock_arm')}

    def lat(node: str, key: str) -> float:
        return float(traffic[node].get(key, 'nan'))
    latency = {'console_to_command_p50': lat('servo_drive', 'console_to_command_p50_ms'),
               'console_to_command_p99': lat('servo_drive', 'console_to_command_p99_ms'),
               **{f'console_to_{n}_p99': lat(n, 'from_console_p99_ms')
                  for n in ('teleop', 'ik', 'feedback_controller')},
               'sample_to_command_p50': lat('mock_arm', 'sample_to_command_p50_ms'),
               'sample_to_command_p99': lat('mock_arm', 'sample_to_command_p99_ms')}
    table = hop_table(before, after, NS, hops(), seconds)
    result = {'rate_hz': rate, 'executor': executor, 'recording': bool(record),
              'processes': [n.name for n in nodes], 'seconds': seconds, 'loops': loops,
              'hops': table, 'latency_ms': latency, 'cpu_pct': cpu,
              'cpu_total_pct': sum(cpu.values()), 'errors': died[:10]}
    result['meets_bars'] = meets(result)
    return result


def graph_of(argv: list[str], apart: bool = False) -> list:
    """The processes ``esd_launch ARGV`` starts (launcher.compose_graph, as launch_main);
    ``apart``: the recorder in a process of its own, the rest as without it."""
    nodes = graph(parser().parse_args(argv))
    return nodes if apart else compose_graph(nodes)


def meets(r: dict) -> bool:
    ok_loops = all(lp['rate_hz'] >= BARS['loop_pct'] / 100 * r['rate_hz']
                   for lp in r['loops'].values())
    ok_loss = all(h['loss_pct'] < BARS['loss_pct'] for h in r['hops'].values())
    return ok_loops and ok_loss and r['latency_ms']['console_to_command_p99'] < BARS['p99_ms']


def summary(r: dict) -> str:
    return summary_line(r, f"{r['executor']:6s} {r['rate_hz']:5.0f} Hz",
                        ('console->command', 'console_to_command'))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=20.0)
    ap.add_argument('--warmup', type=float, default=8.0)
    ap.add_argument('--rates', type=float, nargs='+', default=[200.0])
    ap.add_argument('--executors', nargs='+', default=['events', 'single'],
                    choices=('events', 'lean', 'single'))
    ap.add_argument('--record', action='store_true',
                    help='the graph with --record (a bag of every /esd topic, in a temporary '
                    'directory): what recording costs the live graph')
    ap.add_argument('--recorder-apart', action='store_true',
                    help='with --record: the recorder in a process of its own, the graph as '
                    'without it (the layout a composed recording replaces)')
    ap.add_argument('--out', default=None,
                    help='default bench/results/esd_graph.json (esd_graph_record.json with '
                    '--record)')
    args = ap.parse_args()
    out = Path(args.out or Path(__file__).resolve().parent / 'results' / (
        'esd_graph_record.json' if args.record else 'esd_graph.json'))
    runs = []
    for rate in args.rates:
        for ex in args.executors:
            with tempfile.TemporaryDirectory(prefix='esd_graph_') as tmp:
                r = run(rate, args.seconds, args.warmup, ex,
                        str(Path(tmp) / 'bag') if args.record else None,
                        args.recorder_apart)
            runs.append(r)
            print(summary(r), flush=True)
    result = {'bars': BARS, 'runs': runs, 'load_before_after': os.getloadavg()}
    cpu_ratios(runs, 'rate_hz')
    met = [r['rate_hz'] for r in runs if r['meets_bars'] and r['executor'] == args.executors[0]]
    result['highest_rate_meeting_bars_hz'] = max(met) if met else None
    out.write_text(json.dumps(result, indent=2) + '\n')
    print(f"highest rate meeting the bars ({args.executors[0]}): "
          f"{result['highest_rate_meeting_bars_hz']} Hz; wrote {out}")


if __name__ == '__main__':
    main()
