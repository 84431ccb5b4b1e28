#!/usr/bin/env python3
"""Delta benchmarks: FK per solve (warm start), IK of 500,000 poses (the workspace of eq. 20,
with its picture), and the graph in real time (loop rates, loss on every hop, frame ->
valve and setpoint -> valve latency, CPU per process), on each executor in one invocation and
for several control rates: ``--publish-every`` encoder frames per servo answer (1: every 500
Hz frame) and ``--steps-per-frame`` control steps and valve commands per answer (2: 1 kHz
on the 500 Hz frames; 1: the servo at the frame rate).

    python bench/bench_delta.py [--seconds 20] [--skip-graph] [--mode hold|tracking]
        [--publish-every 1 2] [--steps-per-frame 2 1]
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


BARS = {'loop_pct': 99.0, 'loss_pct': 0.5, 'p99_ms': 3.0}


def graph(seconds: float, publish_every: int, steps: int, executor: str, warmup: float = 8.0,
          rt_priority: int = 0, mode: str = 'tracking', layout: str = 'separate') -> dict:
    """The graph in real time while tracking: loop rates, loss per hop, the latency from an
    encoder frame to its valve command (at the mock, from the stamps) and from a setpoint to
    its first valve command (at the servo), CPU per process."""
    import os
    from delta_robot.launch.delta import graph as delta_graph, parser
    from graph_probe import hop_table, latencies, loop_stats, measure_graph, status_rate
    from nodekit.launcher import failure_lines
    os.environ['LAB_EXECUTOR'] = executor
    names = list(tj.TRAJECTORIES)
    extra = ['--trajectories', *names] if mode == 'tracking' else []
    nodes = delta_graph(parser().parse_args(['--mode', mode, '--clock', 'realtime', *extra]))
    leaves = {leaf.name: leaf for n in nodes for leaf in n.leaves()}
    frame_hz = 500.0 / publish_every
    leaves['encoder_driver'].params['publish_every'] = publish_every
    leaves['servo_drive'].params.update(frame_rate_hz=frame_hz, steps_per_frame=steps)
    leaves['mock_delta'].params['commands_per_frame'] = steps
    if rt_priority:     # the drive chain: the mock's hardware, the composed drive process
        for name in ('mock_delta', 'encoder_driver', 'servo_drive'):
            leaves[name].params['rt_priority'] = rt_priority
    control_hz = frame_hz * steps
    if layout == 'composed':        # the mock with the drive chain (ros2_control's layout)
        from nodekit.launcher import compose_all
        nodes = compose_all(nodes)
    before, after, cpu, lines = measure_graph(nodes, seconds, warmup)
    hops = hop_table(before, after, NS, {
        'encoder_driver->servo_drive': ('encoder_driver', 'actuators/measured_js',
                                        'servo_drive', 'actuators/measured_js'),
        'servo_drive->mock_delta': ('servo_drive', 'valves/command',
                                    'mock_delta', 'valves/command')}, seconds)
    sent = status_rate(before, after, f'{NS}/mock_delta: hardware', 'frames_sent', seconds)
    got = status_rate(before, after, f'{NS}/encoder_driver: serial', 'frames', seconds)
    hops['mock_delta->encoder_driver (serial frames)'] = {
        'sent': round(sent * seconds), 'received': round(got * seconds), 'rate_hz': sent,
        'loss_pct': 100.0 * (1 - got / sent) if sent else float('nan')}
    mock = after.get(f'{NS}/mock_delta: traffic', {})
    servo = after.get(f'{NS}/servo_drive: traffic', {})
    loops = {name: loop_stats(after, before, f'{NS}/{node}', loop) for name, (node, loop) in {
        'mock_delta (frames)': ('mock_delta', 'hardware'),
        'encoder_driver (published frames)': ('encoder_driver', 'frames'),
        'servo_drive (control)': ('servo_drive', 'control'),
        'trajectory': ('trajectory', 'setpoint')}.items()}
    r = {'executor': executor, 'mode': mode, 'layout': layout, 'seconds': seconds,
         'control_rate_hz': control_hz,
         'frames_answered_hz': frame_hz, 'steps_per_frame': steps,
         'valve_commands_hz': hops['servo_drive->mock_delta']['rate_hz'],
         'rt_priority': rt_priority,
         'loops': loops,
         'fk_rate_hz': status_rate(before, after, f'{NS}/fk: traffic', 'measured_cp',
                                   seconds),
         'hops': hops,
         'latency_ms': {
             'frame_to_command_p50': float(mock.get('frame_to_command_p50_ms', 'nan')),
             'frame_to_command_p99': float(mock.get('frame_to_command_p99_ms', 'nan')),
             'setpoint_to_command_p50': float(servo.get('setpoint_to_command_p50_ms', 'nan')),
             'setpoint_to_command_p99': float(servo.get('setpoint_to_command_p99_ms', 'nan'))},
         'latency_by_hop_ms': latencies(after, NS),
         'cpu_pct': cpu, 'cpu_total_pct': sum(cpu.values()),
         'died': failure_lines(lines)}
    nominal = {'mock_delta (frames)': 500.0, 'encoder_driver (published frames)': frame_hz,
               'servo_drive (control)': frame_hz, 'trajectory': 100.0}
    r['meets_bars'] = (all(l['rate_hz'] >= BARS['loop_pct'] / 100 * nominal[k]
                           for k, l in loops.items())
                       and all(h['loss_pct'] < BARS['loss_pct'] for h in hops.values())
                       and r['latency_ms']['frame_to_command_p99'] < BARS['p99_ms'])
    return r


def summary(r: dict) -> str:
    from graph_probe import summary_line
    rt = f" SCHED_FIFO {r['rt_priority']}" if r.get('rt_priority') else ''
    return summary_line(r, f"{r['executor']:6s}{rt} {r['mode']} {r['layout']} control "
                        f"{r['control_rate_hz']:.0f} Hz (valve commands "
                        f"{r['valve_commands_hz']:.0f} Hz)", ('frame->command', 'frame_to_command'))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=20.0)
    ap.add_argument('--skip-graph', action='store_true')
    ap.add_argument('--skip-kinematics', action='store_true')
    ap.add_argument('--mode', choices=('hold', 'tracking'), default='hold')
    ap.add_argument('--layouts', nargs='+', choices=('separate', 'composed'),
                    default=['separate', 'composed'],
                    help='separate: the launch script\'s processes; composed: the whole graph '
                    'in one process, the mock included')
    ap.add_argument('--publish-every', type=int, nargs='+', default=[1],
                    help='encoder frames per servo answer (1: every 500 Hz frame)')
    ap.add_argument('--steps-per-frame', type=int, nargs='+', default=[2],
                    help='control steps and valve commands per answer (2: 1 kHz)')
    ap.add_argument('--executors', nargs='+', default=['events', 'single'],
                    choices=('events', 'lean', 'single'))
    ap.add_argument('--rt-priority', type=int, nargs='+', default=[0],
                    help='SCHED_FIFO priority of the drive chain (mock_delta, the drive '
                         'process) per run; 0: normal scheduling')
    args = ap.parse_args()
    res = ROOT / 'bench' / 'results'
    (ROOT / 'results').mkdir(exist_ok=True)
    if not args.skip_kinematics:
        k = kinematics()
        (res / 'delta_kinematics.json').write_text(json.dumps(k, indent=2) + '\n')
        print(json.dumps(k, indent=2))
    if args.skip_graph:
        return
    runs = []
    for every in args.publish_every:
        for steps in args.steps_per_frame:
            for layout in args.layouts:
                for ex in args.executors:
                    for prio in (args.rt_priority if ex == args.executors[0] else [0]):
                        r = graph(args.seconds, every, steps, ex, rt_priority=prio,
                                  mode=args.mode, layout=layout)
                        runs.append(r)
                        print(summary(r), flush=True)
    from graph_probe import cpu_ratios
    cpu_ratios(runs, 'control_rate_hz', 'Hz control')
    met = [r['control_rate_hz'] for r in runs if r['meets_bars']
           and r['executor'] == args.executors[0]]
    out = {'bars': BARS, 'runs': runs, 'highest_control_rate_meeting_bars_hz':
           max(met) if met else None}
    (res / 'delta_graph.json').write_text(json.dumps(out, indent=2) + '\n')


if __name__ == '__main__':
    main()
