#!/usr/bin/env python3
"""Replay timing of bag_player: inter-message timing error and loss at several rates.

For each stream rate a synthetic bag (JointState at exact intervals) is written, played by
bag_player in its own process at rate 1.0, and received here by a subscriber. The timing
error of message i is (r_i - r_{i-1}) - (t_i - t_{i-1}): receive intervals against recorded
intervals. Two clocks give two figures: the DDS source timestamp of each sample (stamped by
the writer when bag_player publishes it: the replay's own timing, the figure quoted) and the
time this subscriber's callback ran (adds the receiving executor's jitter). Writes
bench/results/replay.json.

    python bench/bench_replay.py [--seconds 10] [--rates 100 500 1000 2000]
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from nodekit.testing import isolate_dds  # noqa: E402

isolate_dds()

import rclpy  # noqa: E402
from nodekit.node import make_executor  # noqa: E402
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


def run(rate_hz: float, seconds: float, node, tmp: Path, rt_prio: int = 0) -> dict:
    tmp.mkdir(parents=True, exist_ok=True)
    bag = tmp / f'r{int(rate_hz)}_rt{rt_prio}'
    n = make_bag(bag, rate_hz, seconds)
    recv_t, src_t, seq = [], [], []

    def cb(m, info):
        recv_t.append(time.perf_counter_ns())
        src_t.append(info['source_timestamp'])
        seq.append(m.header.stamp.sec)
    sub = node.create_subscription(JointState, TOPIC, cb, QOS)
    ex = make_executor()
    ex.add_node(node)
    spinner = threading.Thread(target=ex.spin, daemon=True)
    spinner.start()
    player = spawn('nodekit.bags.player', '-p', f'bag:={bag}', '-p', 'delay_s:=0.5',
                   '-p', 'wait_for_subscribers:=1', '-p', f'realtime_priority:={rt_prio}')
    try:
        player.wait(timeout=seconds + 30)
    finally:
        time.sleep(0.5)
        stop(player)
        ex.shutdown()
        spinner.join(timeout=5)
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
            'receive_interval_error_ms': interval_error(recv_t)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=10.0)
    ap.add_argument('--rates', type=float, nargs='+', default=[100, 500, 1000, 2000])
    ap.add_argument('--realtime-priorities', type=int, nargs='+', default=[0, 20],
                    help='bag_player realtime_priority values to compare (0: normal)')
    args = ap.parse_args()
    rclpy.init()
    node = rclpy.create_node('bench_replay')
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        run(100.0, 2.0, node, Path(tmp) / 'warmup')      # discovery settles; not reported
        for prio, rate in [(p, r) for p in args.realtime_priorities for r in args.rates]:
            res = run(rate, args.seconds, node, Path(tmp), prio)
            res['realtime_priority'] = prio
            results.append(res)
            e, er = res['interval_error_ms'], res['receive_interval_error_ms']
            print(f"rt {prio:2d} {rate:7.0f} Hz: received {res['received']}/{res['sent']} "
                  f"(loss {res['loss_pct']:.2f} %), |interval error| p50 {e['p50']:.3f} ms, "
                  f"p99 {e['p99']:.3f} ms, max {e['max']:.3f} ms; at the receiver p99 "
                  f"{er['p99']:.3f} ms", flush=True)
    out = Path(__file__).resolve().parent / 'results' / 'replay.json'
    out.write_text(json.dumps({'seconds': args.seconds, 'results': results}, indent=2) + '\n')
    print(f'wrote {out}')
    rclpy.shutdown()


if __name__ == '__main__':
    main()
