#!/usr/bin/env python3
"""What recording a message costs in one process: the exact CDR of an rclpy message
(nodekit.bags.types.CdrSerializer, what a composed recorder writes) beside rclpy's own
``serialize_message`` (inexact: rmw_fastrtps's size estimate), per topic of a recorded bag.

    python bench/bench_cdr.py [--bag bags/esd_circle_closed_loop] [--repeat 500]

One message of each topic is read back into its rclpy class and serialized ``--repeat`` times
by each; the median of 5 rounds, in microseconds. Writes bench/results/cdr.json.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import timeit
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--bag', default=str(REPO / 'bags' / 'esd_circle_closed_loop'))
    ap.add_argument('--repeat', type=int, default=500)
    ap.add_argument('--out', default=str(REPO / 'bench' / 'results' / 'cdr.json'))
    args = ap.parse_args()

    from rclpy.serialization import deserialize_message, serialize_message

    from nodekit.bags.reader import open_bag
    from nodekit.bags.types import CdrSerializer, message_class

    first: dict[str, tuple[str, bytes]] = {}
    with open_bag(args.bag) as reader:
        for con, _, raw in reader.messages():
            first.setdefault(con.topic, (con.msgtype, bytes(raw)))
    exact = CdrSerializer()
    rows = []
    for topic, (msgtype, raw) in sorted(first.items()):
        msg = deserialize_message(raw, message_class(msgtype))
        ours = exact(msg)

        def us(fn) -> float:
            return 1e6 * statistics.median(timeit.repeat(fn, number=args.repeat, repeat=5)) \
                / args.repeat
        rows.append({'topic': topic, 'type': msgtype, 'bytes': len(ours),
                     'same_as_bag': ours == raw,
                     'exact_us': round(us(lambda: exact(msg)), 1),
                     'rclpy_us': round(us(lambda: serialize_message(msg)), 1)})
        r = rows[-1]
        print(f"{topic:44s} {r['bytes']:6d} B  exact {r['exact_us']:7.1f} us  "
              f"rclpy {r['rclpy_us']:6.1f} us  same as the bag: {r['same_as_bag']}")
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps({'bag': str(Path(args.bag).relative_to(REPO))
                                          if Path(args.bag).is_relative_to(REPO) else args.bag,
                                          'repeat': args.repeat, 'topics': rows}, indent=1)
                              + '\n')
    print(args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
