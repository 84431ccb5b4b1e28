#!/usr/bin/env python3
"""Replay timing of bag_player: inter-message timing error and loss at several rates.

For each stream rate a synthetic bag (JointState at exact intervals) is written, played by
bag_player in its own process at rate 1.0, and received here by a subscriber. The timing
error of message i is (r_i - r_{i-1}) - (t_i - t_{i-1}): receive intervals against recorded
intervals. Two clocks give two figures: the DDS source timestamp of each sample (stamped by
the writer when bag_player publishes it: the replay's own timing, the figure quoted) and the
time this subscriber's callback ran (adds the receiving executor's jitter). Writes
bench/results/replay.json. After each rate, a process without ROS that only sleeps to
absolute deadlines at the same rate and priority measures what the machine itself adds
(wake-up lateness), and /proc/stat the VM's steal time during each.

    python bench/bench_replay.py [--seconds 10] [--rates 100 500 1000 2000]
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from nodekit.testing import isolate_dds  # noqa: E402

isolate_dds()

import rclpy  # noqa: E402
from nodekit.lean_executor import LeanExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from nodekit.bags.recorder import to_bag_qos  # noqa: E402
from nodekit.bags.types import typestore_for  # noqa: E402
from nodekit.bags.writer import BagWriter  # noqa: E402
from nodekit.testing import spawn, stop  # noqa: E402

TOPIC = '/bench/measured_js'
QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def make_bag(path: Path, rate_hz: float, seconds: float) -> int:
    w = BagWriter(path, typestore_for(['sensor_msgs/msg/JointState']))
    conn = w.add_topic(TOPIC, 'sensor_msgs/msg/JointState', [to_bag_qos(QOS)])
    n = int(rate_hz * seconds)
    t0 = 1_700_000_000 * 10**9
    for i in range(n):
        m = JointState(name=['j'], position=[float(i)])
        m.header.stamp.sec = i                       # sequence number in the stamp
        w.write(conn, t0 + int(i * 1e9 / rate_hz), serialize_message(m))
    w.close()
    return n


def cpu_times() -> tuple[int, int]:
    """(steal, total) jiffies of all CPUs so far (/proc/stat)."""
    with open('/proc/stat') as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return v[7], sum(v)


def steal_pct_since(t0: tuple[int, int]) -> float:
    """The VM's steal time since ``t0`` (cpu_times()), % of all CPU time."""
    t1 = cpu_times()
    return 100.0 * (t1[0] - t0[0]) / max(t1[1] - t0[1], 1)


WAKEUPS = """
import os, sys, time, json
rate, seconds, prio = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
if prio:
    os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(prio))
period, late = 1.0 / rate, []
t = time.monotonic() + period
end = t + seconds
while t < end:
    time.sleep(max(t - time.monotonic(), 0.0))
    late.append(time.monotonic() - t)
    t += period
print(json.dumps(late))
"""


def machine_wakeups(rate_hz: float, seconds: float, prio: int) -> dict:
    """What this machine adds, without ROS: a process that only sleeps to absolute
    deadlines at ``rate_hz`` (as the player's thread does), at the same priority: how late
    it wakes (ms), and the steal time of the VM meanwhile."""
    import subprocess
    s0 = cpu_times()
    out = subprocess.run([sys.executable, '-c', WAKEUPS, str(rate_hz), str(seconds), str(prio)],
                         capture_output=True, text=True, check=True).stdout
    steal = steal_pct_since(s0)
    a = np.array(json.loads(out)) * 1e3
    return {'rate_hz': rate_hz, 'realtime_priority': prio,
            'lateness_ms': {'p50': float(np.percentile(a, 50)),
                            'p99': float(np.percentile(a, 99)), 'max': float(a.max())},
            'steal_pct': steal}


def run(rate_hz: float, seconds: float, node, ex, tmp: Path, rt_prio: int = 0) -> dict:
    tmp.mkdir(parents=True, exist_ok=True)
    bag = tmp / f'r{int(rate_hz)}_rt{rt_prio}'
    n = make_bag(bag, rate_hz, seconds)
    recv_t, src_t, seq = [], [], []

    def cb(m, info):
        recv_t.append(time.perf_counter_ns())
        src_t.append(info['source_timestamp'])
        seq.append(m.header.stamp.sec)
    sub = node.create_subscription(JointState, TOPIC, cb, QOS)
    steal0 = cpu_times()
    player = spawn('nodekit.bags.player', '-p', f'bag:={bag}', '-p', 'delay_s:=0.5',
                   '-p', 'wait_for_subscribers:=1', '-p', f'realtime_priority:={rt_prio}')
    try:
        deadline = time.monotonic() + seconds + 30
        while player.poll() is None and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        end = time.monotonic() + 0.5                 # what is still in flight
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
    finally:
        stop(player)
    steal = steal_pct_since(steal0)
    node.destroy_subscription(sub)
    s = np.array(seq)
    ok = np.diff(s) == 1                         # consecutive pairs only

    def interval_error(stamps: list[int]) -> dict:
        a = np.abs(np.diff(np.array(stamps, dtype=np.int64))[ok] - 1e9 / rate_hz) / 1e6
        return {'p50': float(np.percentile(a, 50)), 'p99': float(np.percentile(a, 99)),
                'max': float(a.max())}
    return {'rate_hz': rate_hz, 'sent': n, 'received': len(s),
            'loss_pct': 100.0 * (1 - len(set(s.tolist())) / n),
            'interval_error_ms': interval_error(src_t),
            'receive_interval_error_ms': interval_error(recv_t),
            'steal_pct': steal}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=10.0)
    ap.add_argument('--rates', type=float, nargs='+', default=[100, 500, 1000, 2000])
    ap.add_argument('--realtime-priorities', type=int, nargs='+', default=[0, 20],
                    help='bag_player realtime_priority values to compare (0: normal)')
    args = ap.parse_args()
    rclpy.init()
    node = rclpy.create_node('bench_replay')
    # the receiver needs each sample's MessageInfo (the DDS source timestamp), which rclpy
    # 7.1.6's EventsExecutor cannot deliver (SystemError: null argument to internal
    # routine), so it spins the lean executor, in this thread while the player plays
    ex = LeanExecutor()
    ex.add_node(node)
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        run(100.0, 2.0, node, ex, Path(tmp) / 'warmup')      # discovery settles; not reported
        for prio, rate in [(p, r) for p in args.realtime_priorities for r in args.rates]:
            res = run(rate, args.seconds, node, ex, Path(tmp), prio)
            res['realtime_priority'] = prio
            results.append(res)
            e, er = res['interval_error_ms'], res['receive_interval_error_ms']
            print(f"rt {prio:2d} {rate:7.0f} Hz: received {res['received']}/{res['sent']} "
                  f"(loss {res['loss_pct']:.2f} %), |interval error| p50 {e['p50']:.3f} ms, "
                  f"p99 {e['p99']:.3f} ms, max {e['max']:.3f} ms; at the receiver p99 "
                  f"{er['p99']:.3f} ms; steal {res['steal_pct']:.1f} %", flush=True)
            m = machine_wakeups(rate, args.seconds, prio)
            res['machine_wakeups'] = m
            lm = m['lateness_ms']
            print(f"   the machine alone (a sleep loop, no ROS): lateness p50 {lm['p50']:.3f} "
                  f"ms, p99 {lm['p99']:.3f} ms, max {lm['max']:.3f} ms; steal "
                  f"{m['steal_pct']:.1f} %", flush=True)
    out = Path(__file__).resolve().parent / 'results' / 'replay.json'
    out.write_text(json.dumps({'seconds': args.seconds, 'results': results}, indent=2) + '\n')
    print(f'wrote {out}')
    ex.shutdown()
    rclpy.shutdown()


if __name__ == '__main__':
    main()
