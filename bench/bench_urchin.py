#!/usr/bin/env python3
"""Urchin benchmarks: one dynamics step of all twelve spikes (the mock's physics), and the
graph at its default rates while walking (loop rates, loss on sensors -> controller and
controller -> hardware, CPU per node).

    python bench/bench_urchin.py [--seconds 20] [--skip-graph] [--executors events single]
Writes bench/results/urchin_dynamics.json and urchin_graph.json.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from nodekit.testing import isolate_dds  # noqa: E402

isolate_dds()

from urchin_robot.controller import Pid, PidGains  # noqa: E402
from urchin_robot.kinematics import ik  # noqa: E402
from urchin_robot.plant import PlantParams, SpikePlant  # noqa: E402

NS = '/urchin'


def dynamics(n: int = 20000) -> dict:
    pp = PlantParams()
    q0, _ = ik(np.tile([0.10, 3 * np.sqrt(3) * 1e-2, 0.0], (12, 1)))
    plant = SpikePlant(pp, q0, 0.001)
    pid = Pid(PidGains(), pp.torque_limit)
    dt = np.empty(n)
    for k in range(n):
        tau = pid(0.001, q0, np.zeros((12, 3)), plant.q, plant.qd)
        t0 = time.perf_counter()
        plant.step(tau)
        dt[k] = time.perf_counter() - t0
    dt = dt[1000:] * 1e6
    return {'steps': int(dt.size), 'step_12_spikes_median_us': float(np.median(dt)),
            'step_12_spikes_p99_us': float(np.percentile(dt, 99)),
            'realtime_factor_at_1kHz': float(1e3 / np.median(dt))}


BARS = {'loss_pct': 0.5, 'cpu_cores': 0.6}


def graph(seconds: float, executor: str, warmup: float = 8.0) -> dict:
    """The graph in real time while walking: loop rates and overruns, loss per hop, the
    latency from a sensor sample to its torque command (at the mock, from the stamps), CPU
    per process."""
    import os
    from urchin_robot.launch.urchin import graph as urchin_graph, parser
    from graph_probe import hop_table, latencies, loop_stats, measure_graph
    from nodekit.launcher import failure_lines
    os.environ['LAB_EXECUTOR'] = executor
    nodes = urchin_graph(parser().parse_args(['--clock', 'realtime',
                                              '--script', '1000 0.004 0']))
    before, after, cpu, lines = measure_graph(nodes, seconds, warmup)
    hops = hop_table(before, after, NS, {
        'mock_urchin->encoder_driver': ('mock_urchin', 'joint_sensors/raw',
                                        'encoder_driver', 'joint_sensors/raw'),
        'encoder_driver->controller': ('encoder_driver', 'measured_js',
                                       'controller', 'measured_js'),
        'controller->mock_urchin': ('controller', 'servo_jf', 'mock_urchin', 'servo_jf')},
        seconds)
    loops = {name: loop_stats(after, before, f'{NS}/{node}', loop) for name, (node, loop) in {
        'mock_urchin (hardware)': ('mock_urchin', 'hardware'),
        'controller (control)': ('controller', 'control'),
        'gait (targets)': ('gait', 'targets'),
        'master_console (cmd_vel)': ('master_console', 'cmd_vel')}.items()}
    mock = after.get(f'{NS}/mock_urchin: traffic', {})
    r = {'executor': executor, 'seconds': seconds, 'loops': loops, 'hops': hops,
         'latency_ms': {k: float(mock.get(f'{k}_ms', 'nan'))
                        for k in ('sample_to_command_p50', 'sample_to_command_p99')},
         'latency_by_hop_ms': latencies(after, NS),
         'cpu_pct': cpu, 'cpu_total_pct': sum(cpu.values()),
         'died': failure_lines(lines)}
    r['meets_bars'] = (all(h['loss_pct'] < BARS['loss_pct'] for h in hops.values())
                       and r['cpu_total_pct'] < 100.0 * BARS['cpu_cores'])
    return r


def summary(r: dict) -> str:
    from graph_probe import summary_line
    return summary_line(r, f"{r['executor']:6s}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=20.0)
    ap.add_argument('--skip-graph', action='store_true')
    ap.add_argument('--executors', nargs='+', default=['events', 'single'],
                    choices=('events', 'lean', 'single'))
    args = ap.parse_args()
    res = ROOT / 'bench' / 'results'
    d = dynamics()
    (res / 'urchin_dynamics.json').write_text(json.dumps(d, indent=2) + '\n')
    print(json.dumps(d, indent=2))
    if not args.skip_graph:
        runs = []
        for ex in args.executors:
            runs.append(graph(args.seconds, ex))
            print(summary(runs[-1]), flush=True)
        from graph_probe import cpu_ratios
        cpu_ratios(runs)
        (res / 'urchin_graph.json').write_text(
            json.dumps({'bars': BARS, 'runs': runs}, indent=2) + '\n')


if __name__ == '__main__':
    main()
