#!/usr/bin/env python3
"""Urchin benchmarks: one dynamics step of all twelve spikes (the mock's physics), and the
graph at its default rates while walking (loop rates, loss on sensors -> controller and
controller -> hardware, CPU per node).

    python bench/bench_urchin.py [--seconds 20] [--skip-graph]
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

from urchin_robot.controllers import Pid, PidGains  # noqa: E402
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


def graph(seconds: float) -> dict:
    from urchin_robot.launch.urchin import graph as urchin_graph, parser
    from graph_probe import hop_table, loop_rate, measure_graph
    nodes = urchin_graph(parser().parse_args(['--script', '1000 0.004 0']))
    before, after, cpu, lines = measure_graph(nodes, seconds)
    hops = hop_table(before, after, NS, {
        'encoder_driver->controller': ('encoder_driver', 'measured_js',
                                       'controller', 'measured_js'),
        'controller->mock_urchin': ('controller', 'servo_jf', 'mock_urchin', 'servo_jf')},
        seconds)
    return {
        'seconds': seconds,
        'loop_rate_hz': {'mock_urchin': loop_rate(after, f'{NS}/mock_urchin', 'physics'),
                         'gait': loop_rate(after, f'{NS}/gait', 'targets'),
                         'master_console': loop_rate(after, f'{NS}/master_console', 'cmd_vel')},
        'hops': hops,
        'cpu_pct': cpu, 'cpu_total_pct': sum(cpu.values()),
        'died': [line for line in lines if 'died' in line],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=20.0)
    ap.add_argument('--skip-graph', action='store_true')
    args = ap.parse_args()
    res = ROOT / 'bench' / 'results'
    d = dynamics()
    (res / 'urchin_dynamics.json').write_text(json.dumps(d, indent=2) + '\n')
    print(json.dumps(d, indent=2))
    if not args.skip_graph:
        gr = graph(args.seconds)
        (res / 'urchin_graph.json').write_text(json.dumps(gr, indent=2) + '\n')
        print(json.dumps(gr, indent=2))


if __name__ == '__main__':
    main()
