#!/usr/bin/env python3
"""Every topic of a running graph: its type, rate, subscribers and DDS deliveries a second.

The graph runs in real time at its defaults; a probe node subscribes (raw, best effort) to
every topic of the graph's namespace that some other process reads, for ``--seconds`` (a topic
read only inside its publisher's process, or by nobody, costs no DDS delivery and is listed
without a rate: subscribing to it would make a composed publisher write it on DDS and load the
graph the table describes); a topic's rate is its writer's publication sequence numbers over
the writer's source timestamps (so a sample the probe misses does not lower it; a topic with
several writers: the count), and the probe asks the middleware how many subscriptions each
topic has besides its own. Deliveries a second = rate x those subscriptions: what the topic
costs the graph in DDS takes (a topic a composed process delivers in-process has no DDS
subscription and costs none; while the probe listens, the composed publisher also writes it on
DDS, so its rate is still measured). The probe's own takes are not counted.

    python bench/topic_rates.py esd|delta|urchin [--seconds 10] [--warmup 8]
Writes bench/results/<graph>_topics.json and prints a markdown table for the robot's README.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from nodekit.robots import ROBOTS  # noqa: E402
from nodekit.testing import isolate_dds  # noqa: E402

isolate_dds()

import rclpy  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402

from nodekit.bags.types import message_class  # noqa: E402

# the Delta graph tracking a trajectory (its rates as its README's table has them)
EXTRA = {'delta': ('--mode', 'tracking', '--trajectories', '1d_x_alpha'),
         'urchin': ('--script', '1000 0.004 0')}


def measure(name: str, seconds: float, warmup: float) -> list[dict]:
    from graph_probe import GraphProbe
    robot = ROBOTS[name]
    ns = robot.namespace
    probe = GraphProbe(robot.moving_graph(*EXTRA.get(name, ())))
    node, me = probe.node, probe.node.get_name()
    types: dict[str, str] = {}                # every topic of the graph seen
    counts: dict[str, int] = {}               # the probed ones: samples taken
    first: dict[str, tuple[int, int]] = {}    # (source stamp, sequence number) of the
    last: dict[str, tuple[int, int]] = {}     # first and the last sample counted
    counting = [False]

    def counter(topic: str):
        def cb(_data: bytes, info: dict) -> None:     # two parameters: with MessageInfo
            if counting[0]:
                counts[topic] += 1
                sample = (info['source_timestamp'], info['publication_sequence_number'])
                first.setdefault(topic, sample)
                last[topic] = sample
        return cb

    def others(topic: str) -> list:
        return [i for i in node.get_subscriptions_info_by_topic(topic) if i.node_name != me]

    def subscribe() -> None:
        for topic, tps in node.get_topic_names_and_types():
            if topic in types or not (topic.startswith(ns + '/') or topic in
                                      ('/clock', '/diagnostics', '/tf')):
                continue
            types[topic] = tps[0]
            if not others(topic):
                # nobody outside the publisher's process listens: in-process or unused; a
                # probe subscription would make a composed publisher write it on DDS
                continue
            counts[topic] = 0
            node.create_subscription(message_class(tps[0]), topic, counter(topic),
                                     QoSProfile(depth=100,
                                                reliability=ReliabilityPolicy.BEST_EFFORT),
                                     raw=True)

    try:
        probe.start(warmup / 2)
        subscribe()
        probe.spin_for(warmup / 2)
        subscribe()
        counting[0] = True
        probe.spin_for(seconds)
        counting[0] = False
        rows = []
        for topic in sorted(types):
            pubs = node.get_publishers_info_by_topic(topic)
            row = {'topic': topic, 'type': types[topic], 'rate_hz': None,
                   'publishers': sorted({p.node_name for p in pubs}),
                   'dds_subscribers': [], 'deliveries_per_s': 0.0}
            if topic in counts:
                subs = others(topic)
                rate = counts[topic] / seconds
                if len(pubs) == 1 and topic in first:
                    # the writer's own sequence numbers over its own timestamps: its rate,
                    # also where this probe (a busy single process) missed samples
                    (t0, n0), (t1, n1) = first[topic], last[topic]
                    if t1 > t0:
                        rate = (n1 - n0) / ((t1 - t0) * 1e-9)
                row.update(rate_hz=rate, dds_subscribers=sorted(s.node_name for s in subs),
                           deliveries_per_s=rate * len(subs))
            rows.append(row)
        return rows
    finally:
        probe.stop()
        rclpy.try_shutdown()


def table(rows: list[dict]) -> str:
    out = ['| topic | type | rate Hz | DDS subscribers | deliveries/s |', '|---|---|---|---|---|']
    for r in rows:
        rate = '(no DDS reader)' if r['rate_hz'] is None else f"{r['rate_hz']:.1f}"
        out.append(f"| `{r['topic']}` | {r['type'].split('/')[-1]} | {rate} | "
                   f"{', '.join(r['dds_subscribers']) or '-'} | {r['deliveries_per_s']:.0f} |")
    total = sum(r['deliveries_per_s'] for r in rows)
    out.append(f'| **all** | | | | **{total:.0f}** |')
    return '\n'.join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('graph', choices=sorted(ROBOTS))
    ap.add_argument('--seconds', type=float, default=10.0)
    ap.add_argument('--warmup', type=float, default=8.0)
    args = ap.parse_args()
    rows = measure(args.graph, args.seconds, args.warmup)
    res = ROOT / 'bench' / 'results' / f'{args.graph}_topics.json'
    res.write_text(json.dumps({'seconds': args.seconds, 'topics': rows,
                               'deliveries_per_s': sum(r['deliveries_per_s'] for r in rows)},
                              indent=2) + '\n')
    print(table(rows))


if __name__ == '__main__':
    main()
