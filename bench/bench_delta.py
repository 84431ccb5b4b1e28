#!/usr/bin/env python3
"""Delta benchmarks: FK per solve (warm start), IK of 500,000 poses (the workspace of eq. 20,
with its picture), and the graph at its default rates (achieved loop rates, loss on the
encoder -> servo and servo -> valves hops, setpoint -> valve latency, CPU per node).

    python bench/bench_delta.py [--seconds 20] [--skip-graph]
Writes bench/results/delta_kinematics.json, delta_graph.json and results/delta_workspace.png.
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

from delta_robot import trajectories as tj  # noqa: E402
from delta_robot.kinematics import ForwardKinematics, ik  # noqa: E402
from delta_robot.parameters import default_geometry  # noqa: E402
from delta_robot.workspace import plot, sample  # noqa: E402

NS = '/delta'


def kinematics() -> dict:
    g = default_geometry()
    out = {}
    for name in ('1d_x_alpha', '2d_xy_alpha', '3d_xyz'):
        tr = tj.TRAJECTORIES[name]
        q = ik(g, tr(np.arange(0.0, 4 * np.pi, 0.002))).q1           # 500 Hz samples
        fk = ForwardKinematics(g, tr(0.0))
        dt, iters = [], []
        for qk in q:
            t0 = time.perf_counter()
            fk.solve(qk)
            dt.append(time.perf_counter() - t0)
            iters.append(fk.iterations)
        dt = np.array(dt[100:]) * 1e6                                  # after a warm-up
        out[name] = {'solves': int(dt.size), 'median_us': float(np.median(dt)),
                     'p99_us': float(np.percentile(dt, 99)), 'max_iterations': int(max(iters))}
    t0 = time.perf_counter()
    poses, ok = sample(g, 500_000, seed=0)
    ws_s = time.perf_counter() - t0
    plot(poses, ok, str(ROOT / 'results' / 'delta_workspace.png'))
    return {'fk_warm_start': out, 'ik_500k_poses_s': ws_s,
            'workspace_reachable_fraction': float(ok.mean())}


def graph(seconds: float, control_rate: float | None = None) -> dict:
    from delta_robot.launch.delta import graph as delta_graph, parser
    from graph_probe import counter, hop_table, loop_rate, measure_graph
    names = list(tj.TRAJECTORIES)
    nodes = delta_graph(parser().parse_args(['--mode', 'tracking', '--trajectories', *names]))
    if control_rate:
        for n in nodes:
            if n.name == 'encoder_driver':
                n.params['control_rate_hz'] = control_rate
    before, after, cpu, lines = measure_graph(nodes, seconds)
    hops = hop_table(before, after, NS, {
        'encoder_driver->servo_drive': ('encoder_driver', 'actuators/measured_js',
                                        'servo_drive', 'actuators/measured_js'),
        'servo_drive->mock_delta': ('servo_drive', 'valves/command',
                                    'mock_delta', 'valves/command')}, seconds)
    traffic = after.get(f'{NS}/servo_drive: traffic', {})
    return {
        'seconds': seconds, 'control_rate_hz': control_rate or 'config',
        'loop_rate_hz': {'mock_delta (frames)': loop_rate(after, f'{NS}/mock_delta', 'physics'),
                         'encoder_driver (control)': loop_rate(after, f'{NS}/encoder_driver',
                                                               'publish'),
                         'trajectory': loop_rate(after, f'{NS}/trajectory', 'setpoint')},
        'fk_rate_hz': (counter(after, f'{NS}/fk', 'measured_cp')
                       - counter(before, f'{NS}/fk', 'measured_cp')) / seconds,
        'hops': hops,
        'latency_setpoint_to_valve_ms': {'p50': float(traffic.get('latency_p50_ms', 'nan')),
                                         'p99': float(traffic.get('latency_p99_ms', 'nan'))},
        'cpu_pct': cpu, 'cpu_total_pct': sum(cpu.values()),
        'died': [line for line in lines if 'died' in line],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=20.0)
    ap.add_argument('--skip-graph', action='store_true')
    ap.add_argument('--control-rate', type=float, default=None,
                    help='encoder_driver control_rate_hz (default: config/delta.yaml); the '
                         'result goes to delta_graph_<rate>hz.json')
    args = ap.parse_args()
    res = ROOT / 'bench' / 'results'
    (ROOT / 'results').mkdir(exist_ok=True)
    k = kinematics()
    (res / 'delta_kinematics.json').write_text(json.dumps(k, indent=2) + '\n')
    print(json.dumps(k, indent=2))
    if not args.skip_graph:
        gr = graph(args.seconds, args.control_rate)
        name = f'delta_graph_{args.control_rate:g}hz.json' if args.control_rate else 'delta_graph.json'
        (res / name).write_text(json.dumps(gr, indent=2) + '\n')
        print(json.dumps(gr, indent=2))


if __name__ == '__main__':
    main()
