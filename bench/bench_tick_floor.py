#!/usr/bin/env python3
"""The floor of a composed lockstep tick: what the messages of one tick cost with no robot in
them, against the tick a real-time factor of 10 leaves.

In one process (nodekit.container) a message costs no DDS hop, but each node still builds
a real rosidl message, publishes it, and each subscriber takes its values out and checks
them. This measures that alone, composed exactly as the graphs are (two LabNodes in a
``Composition``, in-process delivery):

- ``build_publish_us``: a LabNode builds a ``sensor_msgs/JointState`` of ``--joints``
  joints stamped from its clock (``nodekit.conversions.joint_state``, as the nodes build
  theirs) and publishes it, no subscriber;
- ``delivery_us``: the extra cost of one composed subscriber that takes the positions
  (``finite_joint_values``, the check every node makes) and counts the message;
- ``least_*``: the least a rosidl message allows, for comparison: built field by field and
  checked with ``math.isfinite`` over its positions, nothing counted.

Then it runs each graph's short lockstep experiment in one process (bench_lockstep.py's runs)
and reads from its JSON the achieved factor and the traffic of a tick, counted by the
composition (``messages_per_tick``, ``deliveries_per_tick``). The floor of a tick is
messages x build_publish_us + deliveries x delivery_us (``floor_us``; ``least_floor_us``
with the least costs); a factor of 10 leaves a tenth of the bus period.

And the robot's own work, alone:

- ``mock_tick_us`` (the ESD and the Delta, whose physics steps with or without commands):
  the mock node's own ``tick`` called in a composition with nobody subscribed, no commands:
  its physics, sensors and messages as in the graph;
- ``esd_cores_us``: the functional cores three more ESD nodes call at every tick, no ROS
  (the teleop's map of both hands, the ik's tip solve for both arms, the tracker driver's
  pose fit at 60 of the 200 frames a second for both arms).

The floor plus these (``bound_us``) is the least a tick can cost with the robot's nodes
written as they are, every other node's own work counted as free. Writes
bench/results/tick_floor.json and .md.

    python bench/bench_tick_floor.py [--graphs esd delta urchin] [--rounds 5] [--runs 2]

(bench/results/tick_floor.md: the runs side by side, for the README)
"""
from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

N_MESSAGES = 20_000
# the mock nodes whose physics runs with or without commands (the urchin's brakes hold its
# spikes until the first command)
MOCKS = {'esd': 'esd_robot.nodes.mock_arm', 'delta': 'delta_robot.nodes.mock_delta'}
N_TICKS = 3000


def mock_tick_us(graph: str) -> float:
    """The wall time of one tick of ``graph``'s mock node alone (a composition of it, no
    subscriber, no commands) at its bus period, after 200 ticks of warm-up."""
    import bench_lockstep as bl
    import rclpy
    from nodekit.container import Composition, build_member, node_class
    rclpy.init(args=[])
    comp = Composition()
    mock = build_member(comp, node_class(MOCKS[graph]), ['--ros-args'])
    comp.finalize()
    period, t = int(round(1e9 / bl.GRAPHS[graph][2])), 10**9
    for _ in range(200):
        mock.tick(t)
        t += period
    t0 = time.perf_counter()
    for _ in range(N_TICKS):
        mock.tick(t)
        t += period
    us = (time.perf_counter() - t0) / N_TICKS * 1e6
    mock.destroy_node()
    rclpy.shutdown()
    return round(us, 1)


def per_message_us(joints: int, rounds: int) -> dict[str, float]:
    """Median over ``rounds`` of the wall time of one message without and with one composed
    subscriber (the process does nothing else)."""
    import rclpy
    from sensor_msgs.msg import JointState
    from nodekit import node as nodekit_node
    from nodekit.container import Composition, build_member
    from nodekit.conversions import finite_joint_values, joint_state
    names = [f'j{i}' for i in range(joints)]
    rclpy.init(args=[])
    comp = Composition()
    built = [build_member(comp, lambda name=name: nodekit_node.LabNode(name), ['--ros-args'])
             for name in ('floor_source', 'floor_sink')]
    src, sink = built
    taken = []

    def take(msg: JointState) -> None:
        sink.count('in')
        taken.append(finite_joint_values(msg, names) is not None)

    def take_least(msg: JointState) -> None:
        taken.append(all(map(math.isfinite, msg.position)))
    topics = {}
    for topic, cb in (('nodes', take), ('least', take_least), ('alone', None)):
        topics[topic] = src.create_publisher(JointState, f'/floor/{topic}', src.qos_stream)
        if cb is not None:
            sink.create_subscription(JointState, f'/floor/{topic}', cb, sink.qos_stream)
    comp.finalize()
    position = [0.1 * i for i in range(joints)]

    def as_the_nodes() -> JointState:
        return joint_state(names, position, src.stamp_now())

    def least() -> JointState:
        m = JointState()
        m.name, m.position = names, position
        m.header.stamp = src.stamp_now()
        return m

    def timed(topic: str, build: object) -> float:
        p = topics[topic]
        t0 = time.perf_counter()
        for _ in range(N_MESSAGES):
            p.publish(build())                                 # type: ignore[operator]
        return (time.perf_counter() - t0) / N_MESSAGES * 1e6
    runs: dict[str, list[float]] = {k: [] for k in ('alone', 'nodes', 'least_alone', 'least')}
    for _ in range(rounds):                 # interleaved: the VM's drift hits them all
        runs['alone'].append(timed('alone', as_the_nodes))
        runs['nodes'].append(timed('nodes', as_the_nodes))
        runs['least_alone'].append(timed('alone', least))
        runs['least'].append(timed('least', least))
    assert taken and all(taken)
    for n in built:
        n.destroy_node()
    rclpy.shutdown()
    med = {k: statistics.median(v) for k, v in runs.items()}
    return {'build_publish_us': round(med['alone'], 2),
            'delivery_us': round(med['nodes'] - med['alone'], 2),
            'least_build_publish_us': round(med['least_alone'], 2),
            'least_delivery_us': round(med['least'] - med['least_alone'], 2),
            'runs_us': {k: [round(x, 2) for x in v] for k, v in runs.items()}}


def esd_cores_us() -> dict[str, float]:
    """The ESD's teleop, ik and tracker-fit cores per 5 ms tick, alone (no ROS): median
    of 5 rounds of 2,000 calls each, times the calls a tick makes."""
    import numpy as np
    from esd_robot import kinematics as kin
    from esd_robot import tracker as trk
    from esd_robot.teleop_core import ArmTeleop, TeleopConfig
    layout = trk.marker_layout(8.0)
    markers = trk.markers_world(kin.rotation(np.array([0.3, 0.2])), np.array([1.0, 2.0, 30.0]),
                                layout)
    teleop = ArmTeleop(TeleopConfig(), 20.0, 20.0)
    hand, target = np.array([1.0, 2.0, 3.0]), np.array([3.0, 4.0, 40.0])
    calls = {'teleop (2 hands)': (lambda: teleop.update(hand, 0.1, 0.1, True), 2.0),
             'ik (2 arms)': (lambda: kin.solve_tip_target(target, 20.0), 2.0),
             'tracker fit (2 arms, 60 Hz)': (lambda: trk.fit_pose(markers, layout),
                                             2.0 * 60.0 / 200.0)}
    out = {}
    for name, (call, per_tick) in calls.items():
        rounds = []
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(2000):
                call()
            rounds.append((time.perf_counter() - t0) / 2000 * 1e6)
        out[name] = round(statistics.median(rounds) * per_tick, 1)
    return out


def one_run(args: argparse.Namespace) -> dict:
    """The per-message costs, then each graph's short experiment in one process."""
    import bench_lockstep as bl
    ref = bl.reference_loop_s()
    cost = per_message_us(args.joints, args.rounds)
    print(f'one message: build + publish {cost["build_publish_us"]} us, a composed '
          f'delivery {cost["delivery_us"]} us (the least: {cost["least_build_publish_us"]} / '
          f'{cost["least_delivery_us"]} us); reference loop {ref} s', flush=True)
    mocks = {g: mock_tick_us(g) for g in args.graphs if g in MOCKS}
    print('the mock alone: ' + ', '.join(f'{g} {us} us a tick' for g, us in mocks.items()),
          flush=True)
    cores = esd_cores_us() if 'esd' in args.graphs else {}
    if cores:
        print(f'the ESD cores a tick: {cores}', flush=True)
    result: dict = {'date': time.strftime('%Y-%m-%d %H:%M'), 'reference_loop_s': ref,
                    'per_message': cost, 'mock_tick_us': mocks, 'esd_cores_us': cores,
                    'graphs': {}}
    for graph in args.graphs:
        _, _, rate = bl.GRAPHS[graph]
        r = bl.run_json(graph, 'one', 0.0)
        if 'error' in r:
            print(f'{graph}: {r["error"][-300:]}', file=sys.stderr)
            result['graphs'][graph] = r
            continue
        runs = {}
        for path, v in bl.lockstep_entries(r['doc']).items():
            if 'messages_per_tick' not in v:
                continue
            m, d = v['messages_per_tick'], v['deliveries_per_tick']
            floor = m * cost['build_publish_us'] + d * cost['delivery_us']
            least = m * cost['least_build_publish_us'] + d * cost['least_delivery_us']
            tick = 1e6 / (rate * v['achieved_real_time_factor'])
            budget = 1e6 / (rate * args.factor)
            bound = floor + mocks[graph] + (sum(cores.values()) if graph == 'esd' else 0.0) \
                if graph in mocks else None
            runs[bl.label(path)] = {
                'achieved_real_time_factor': v['achieved_real_time_factor'],
                'tick_us': round(tick, 1), 'messages_per_tick': m, 'deliveries_per_tick': d,
                'floor_us': round(floor, 1), 'least_floor_us': round(least, 1),
                'budget_us': round(budget, 1),
                'floor_share_of_budget': round(floor / budget, 2),
                'floor_share_of_tick': round(floor / tick, 2),
                'bound_us': None if bound is None else round(bound, 1),
                'bound_factor': None if bound is None else round(1e6 / (rate * bound), 1)}
            print(f'{graph:6s} {bl.label(path):12s} x{v["achieved_real_time_factor"]:.2f}: '
                  f'tick {tick:.0f} us, {m:.1f} messages / {d:.1f} deliveries a tick, '
                  f'floor {floor:.0f} us (the least {least:.0f}); x{args.factor:g} leaves '
                  f'{budget:.0f} us', flush=True)
        result['graphs'][graph] = {'bus_rate_hz': rate, 'runs': runs,
                                   'command_wall_s': r['command_wall_s']}
    return result


def markdown(results: dict) -> str:
    """The runs side by side: per graph and run, the tick, its traffic and its floor."""
    f = results['factor']
    lines = [f'What a simulated tick costs, composed in one process (the factor x{f:g} '
             'leaves a tick of the bus period over it)', '',
             '| graph | run | achieved factor | tick | messages / deliveries a tick | '
             'floor (as the nodes do it / the least) | the mock alone | floor + mock '
             '(+ the ESD cores; the factor it allows) | a tick at x' + f'{f:g} |',
             '|---|---|---|---|---|---|---|---|---|']
    for i, run in enumerate(results['runs'], 1):
        for graph, g in run['graphs'].items():
            for label, r in g.get('runs', {}).items():
                mock = run.get('mock_tick_us', {}).get(graph)
                alone, bound = '-', '-'
                if mock is not None and r.get('bound_us') is not None:
                    alone = f'{mock:.0f} us'
                    bound = f'{r["bound_us"]:.0f} us (x{r["bound_factor"]:.1f})'
                lines.append(
                    f'| {graph} {label} | {i} | {r["achieved_real_time_factor"]:.2f} | '
                    f'{r["tick_us"]:.0f} us | {r["messages_per_tick"]:.1f} / '
                    f'{r["deliveries_per_tick"]:.1f} | {r["floor_us"]:.0f} / '
                    f'{r["least_floor_us"]:.0f} us | {alone} | {bound} | '
                    f'{r["budget_us"]:.0f} us |')
    lines.append('')
    for i, run in enumerate(results['runs'], 1):
        cores = run.get('esd_cores_us')
        if cores:
            lines.append(f'Run {i}, the ESD cores three more nodes call a tick, alone: '
                         + ', '.join(f'{k} {v:.0f} us' for k, v in cores.items())
                         + f' ({sum(cores.values()):.0f} us).')
    lines.append('')
    for i, run in enumerate(results['runs'], 1):
        c = run['per_message']
        lines.append(f'Run {i}: one message {c["build_publish_us"]:.1f} us to build and '
                     f'publish, {c["delivery_us"]:.1f} us a composed delivery (the least a '
                     f'rosidl message allows: {c["least_build_publish_us"]:.1f} / '
                     f'{c["least_delivery_us"]:.1f} us); reference loop '
                     f'{run["reference_loop_s"]} s.')
    return '\n'.join(lines) + '\n'


def main() -> int:
    import bench_lockstep as bl
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--graphs', nargs='+', choices=list(bl.GRAPHS), default=list(bl.GRAPHS))
    ap.add_argument('--joints', type=int, default=6)
    ap.add_argument('--rounds', type=int, default=5)
    ap.add_argument('--runs', type=int, default=2, help='the whole measurement, N times')
    ap.add_argument('--factor', type=float, default=10.0, help='the factor to budget for')
    ap.add_argument('--out', type=Path, default=ROOT / 'bench' / 'results' / 'tick_floor.json')
    args = ap.parse_args()
    os.environ.setdefault('ROS_DOMAIN_ID', str(os.getpid() % 100 + 120))
    results = {'cores': os.cpu_count(), 'joints': args.joints, 'factor': args.factor,
               'runs': [one_run(args) for _ in range(args.runs)]}
    bl.write_results(args.out, results, markdown)
    return 0


if __name__ == '__main__':
    sys.exit(main())
