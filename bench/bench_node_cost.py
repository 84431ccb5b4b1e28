#!/usr/bin/env python3
"""What one node costs per delivered message, by executor: the figure every rate is designed to.

A source process publishes sensor_msgs/JointState (six joints) at ``--rate``; a relay process
subscribes to it and publishes one JointState per message received (take + publish); a sink
process takes them. The relay's CPU time (every thread of the process: executor, DDS
receive and event threads) over the active window, divided by the messages it relayed, is
its cost per message. Variants, each its own relay process, run in interleaved rounds so
that the VM's drift spreads over all of them:

- ``single``: rclpy's SingleThreadedExecutor, a bare rclpy Node;
- ``lean``: nodekit.lean_executor.LeanExecutor, a bare Node;
- ``events``: rclpy's EventsExecutor, spun by ``spin_once(timeout_sec)`` (finite waits: an
  infinite one busy-spins in these wheels), a bare Node;
- ``labnode``: a full LabNode (diagnostics, an input watchdog, traffic counters, latency
  from the source stamp) on the project's default executor (nodekit.node.make_executor),
  through nodekit.node.run_node like every node of the graphs.

The sink's cost (a take only) is reported too. Writes bench/results/node_cost.json.

    python bench/bench_node_cost.py [--rate 200] [--seconds 10] [--rounds 3]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

VARIANTS = ('single', 'lean', 'events', 'labnode')
IN, OUT = '/bench/in', '/bench/out'


# ---------------------------------------------------------------------- child processes
def _count_file(path: str, n: int) -> None:
    Path(path).write_text(str(n))


def child_source(rate: float) -> None:
    import rclpy
    from sensor_msgs.msg import JointState
    from nodekit import qos
    rclpy.init()
    node = rclpy.create_node('bench_source')
    pub = node.create_publisher(JointState, IN, qos.STREAM)
    msg = JointState(name=[f'j{i}' for i in range(6)], position=[0.0] * 6,
                     velocity=[0.0] * 6)

    def tick() -> None:
        msg.header.stamp = node.get_clock().now().to_msg()
        msg.position[0] += 1e-3
        pub.publish(msg)
    node.create_timer(1.0 / rate, tick)
    from nodekit.runtime import run_node  # noqa: F401  (same imports as the graphs)
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    try:
        while rclpy.ok():
            ex.spin_once(timeout_sec=0.5)
    except KeyboardInterrupt:
        pass
    rclpy.try_shutdown()


def _bare_relay(variant: str, count_path: str) -> None:
    import signal
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState
    from nodekit import qos
    rclpy.init()
    node = rclpy.create_node('bench_relay')
    n = [0]
    if variant == 'sink':
        def cb(msg: JointState) -> None:
            n[0] += 1
    else:
        pub = node.create_publisher(JointState, OUT, qos.STREAM)

        def cb(msg: JointState) -> None:
            pub.publish(msg)
            n[0] += 1
    node.create_subscription(JointState, IN, cb, qos.STREAM)
    if variant == 'single':
        ex = SingleThreadedExecutor()
    elif variant == 'lean':
        from nodekit.lean_executor import LeanExecutor
        ex = LeanExecutor()
    else:
        from rclpy.experimental import EventsExecutor
        ex = EventsExecutor()
    ex.add_node(node)
    stop = [False]
    signal.signal(signal.SIGUSR1, lambda *_: _count_file(count_path, n[0]))
    try:
        while rclpy.ok() and not stop[0]:
            ex.spin_once(timeout_sec=0.5)
    except KeyboardInterrupt:
        pass
    rclpy.try_shutdown()


def _labnode_relay(count_path: str) -> None:
    import signal
    from sensor_msgs.msg import JointState
    from nodekit import qos
    from nodekit.node import LabNode
    from nodekit.runtime import run_node

    class Relay(LabNode):
        def __init__(self) -> None:
            super().__init__('bench_relay')
            self.pub = self.create_publisher(JointState, OUT, qos.STREAM)
            self.create_subscription(JointState, IN, self.on_msg, qos.STREAM)
            self.wd = self.create_watchdog('in', 0.1, 'hold')
            self.n = 0
            signal.signal(signal.SIGUSR1, lambda *_: _count_file(count_path, self.n))

        def on_msg(self, msg: JointState) -> None:
            self.wd.feed()
            self.count('in')
            self.record_latency(msg.header.stamp)
            self.pub.publish(msg)
            self.n += 1
    run_node(Relay, ['bench_relay'])


# ---------------------------------------------------------------------- orchestration
def _spawn(*args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, __file__, *args], cwd=str(REPO),
                            stdin=subprocess.DEVNULL, start_new_session=True)


def _read_count(proc: subprocess.Popen, path: Path) -> int:
    path.unlink(missing_ok=True)
    proc.send_signal(__import__('signal').SIGUSR1)
    t_end = time.monotonic() + 5.0
    while time.monotonic() < t_end:
        if path.exists() and path.read_text():
            return int(path.read_text())
        time.sleep(0.01)
    raise RuntimeError('the relay did not report its count')


def measure(variant: str, rate: float, seconds: float, warmup: float, tmp: Path) -> dict:
    import psutil
    cnt_relay, cnt_sink = tmp / f'{variant}.relay', tmp / f'{variant}.sink'
    relay = _spawn('--child', 'labnode' if variant == 'labnode' else variant, str(cnt_relay))
    sink = _spawn('--child', 'sink', str(cnt_sink), '--topic-in', OUT)
    source = _spawn('--child', 'source', '-', '--rate', str(rate))
    try:
        time.sleep(warmup)
        pr, ps = psutil.Process(relay.pid), psutil.Process(sink.pid)
        c0 = sum(pr.cpu_times()[:2]), sum(ps.cpu_times()[:2])
        n0, s0 = _read_count(relay, cnt_relay), _read_count(sink, cnt_sink)
        time.sleep(seconds)
        c1 = sum(pr.cpu_times()[:2]), sum(ps.cpu_times()[:2])
        n1, s1 = _read_count(relay, cnt_relay), _read_count(sink, cnt_sink)
    finally:
        for p in (source, relay, sink):
            p.terminate()
        for p in (source, relay, sink):
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
    relayed, sunk = n1 - n0, s1 - s0
    return {'relayed': relayed, 'rate_hz': relayed / seconds,
            'us_per_message': 1e6 * (c1[0] - c0[0]) / max(relayed, 1),
            'sink_us_per_message': 1e6 * (c1[1] - c0[1]) / max(sunk, 1),
            'loss_pct': 100.0 * (1.0 - relayed / (rate * seconds))}


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == '--child':
        kind, path = sys.argv[2], sys.argv[3]
        if '--topic-in' in sys.argv:
            global IN
            IN = sys.argv[sys.argv.index('--topic-in') + 1]
        if kind == 'source':
            return child_source(float(sys.argv[sys.argv.index('--rate') + 1]))
        if kind == 'labnode':
            return _labnode_relay(path)
        return _bare_relay(kind, path)

    from nodekit.testing import isolate_dds
    from nodekit.runtime import executor_kind
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--rate', type=float, default=200.0)
    ap.add_argument('--seconds', type=float, default=10.0)
    ap.add_argument('--warmup', type=float, default=4.0)
    ap.add_argument('--rounds', type=int, default=3)
    ap.add_argument('--variants', nargs='+', default=list(VARIANTS), choices=VARIANTS)
    args = ap.parse_args()
    isolate_dds()
    tmp = Path(os.environ.get('TMPDIR', '/tmp')) / f'lab_node_cost_{os.getpid()}'
    tmp.mkdir(parents=True, exist_ok=True)
    runs: dict[str, list[dict]] = {v: [] for v in args.variants}
    for r in range(args.rounds):
        for v in args.variants:
            res = measure(v, args.rate, args.seconds, args.warmup, tmp)
            runs[v].append(res)
            print(f'round {r + 1} {v:8s} {res["us_per_message"]:6.0f} us/message relayed '
                  f'({res["rate_hz"]:.0f} Hz, loss {res["loss_pct"]:.2f} %), sink '
                  f'{res["sink_us_per_message"]:.0f} us', flush=True)

    def median(v: str, key: str) -> float:
        xs = sorted(x[key] for x in runs[v])
        return xs[len(xs) // 2]
    summary = {v: {'us_per_message_median': median(v, 'us_per_message'),
                   'us_per_message_runs': [x['us_per_message'] for x in runs[v]],
                   'sink_us_per_message_median': median(v, 'sink_us_per_message'),
                   'loss_pct_max': max(x['loss_pct'] for x in runs[v])} for v in args.variants}
    base = summary.get('single', {}).get('us_per_message_median')
    for v, s in summary.items():
        s['ratio_to_single'] = s['us_per_message_median'] / base if base else None
    result = {'rate_hz': args.rate, 'seconds': args.seconds, 'rounds': args.rounds,
              'default_executor': executor_kind(), 'variants': summary,
              'labnode_over_bare_same_executor_pct': (
                  100.0 * (summary['labnode']['us_per_message_median']
                           / summary[executor_kind()]['us_per_message_median'] - 1.0)
                  if 'labnode' in summary and executor_kind() in summary else None),
              'load': os.getloadavg()}
    out = REPO / 'bench' / 'results' / 'node_cost.json'
    out.write_text(json.dumps(result, indent=2) + '\n')
    print(json.dumps(result, indent=2))


if __name__ == '__main__':
    main()
