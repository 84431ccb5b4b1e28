"""Every input of the three graphs fuzzed while the robot moves (docs/safety.md).

    python tools/fuzz_inputs.py [--graph esd delta urchin] [--per-topic 1000]
        [--report results/fuzz_inputs.json]

Each graph is launched in real time with every node in its own process (``--no-compose``:
the members of a container hand each other messages in-process, where an outside publisher
cannot reach), the scripted console moving the robot. The topics its nodes subscribe to are
asked of the running graph; into each, one after the other, ``--per-topic`` messages of its
type drawn by hypothesis (nodekit.fuzz: NaN, inf, +-1e308, empty and oversized arrays,
mismatched names and lengths, stamps zero / past / future, and mutations of a real message
from the topic). Meanwhile every command the graph sends its device is checked against the
device's limits (tools/fault_injection.py's monitor; the topic being fuzzed is not: those are
the fuzzer's own). At the end: which nodes died (the launcher's lines), and whether the
device is still commanded (after an ``enable`` if it FAULTed).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import fault_injection as fi  # noqa: E402
from nodekit.launcher import failure_lines  # noqa: E402
from nodekit.testing import isolate_dds  # noqa: E402

SKIP = {'/parameter_events', '/clock', '/rosout'}


def input_topics(node, namespace: str, own: str) -> dict[str, str]:
    """Topic -> type of every subscription of the nodes in ``namespace`` (not ``own``)."""
    topics = {}
    for name, ns in node.get_node_names_and_namespaces():
        if ns != namespace or name == own:
            continue
        for topic, types in node.get_subscriber_names_and_types_by_node(name, ns):
            if topic not in SKIP:
                topics[topic] = types[0]
    return topics


def fuzz_topic(node, topic: str, type_name: str, n: int, gap_s: float) -> int:
    """Publish ``n`` hypothesis-drawn messages into ``topic``; returns how many went out."""
    from hypothesis import HealthCheck, given, settings
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    from nodekit import fuzz
    cls = fuzz.message_class(type_name)
    sample = []
    sub = node.create_subscription(cls, topic, sample.append, QoSProfile(
        depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
    fi._wait(lambda: bool(sample), 1.0, 0.02)         # a real message to mutate, if any
    node.destroy_subscription(sub)
    # reliable and transient local: matches every reader (latched state topics included)
    pub = node.create_publisher(cls, topic, QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    fi._wait(lambda: pub.get_subscription_count() > 0, 2.0, 0.02)
    sent = [0]

    @settings(max_examples=n, database=None, deadline=None, derandomize=False,
              suppress_health_check=list(HealthCheck), phases=('generate',))
    @given(fuzz.fuzz_strategy(cls, sample[0] if sample else None))
    def send(msg) -> None:
        pub.publish(msg)
        sent[0] += 1
        time.sleep(gap_s)
    send()
    node.destroy_publisher(pub)
    return sent[0]


def fuzz_graph(spec: fi.GraphSpec, per_topic: int, gap_s: float, warm_s: float = 4.0) -> dict:
    mon = fi.Monitor(spec)
    launcher, runner, lines, moved = fi.start_moving(spec, mon, warm_s, '--no-compose')
    result: dict = {'graph': spec.name, 'per_topic': per_topic}
    try:
        if not moved:
            result.update(fi.never_moved(mon, lines))
            return result
        namespace = '/' + spec.device.strip('/').split('/')[0]
        topics = input_topics(mon.node, namespace, mon.node.get_name())
        result['topics'] = {}
        t0 = time.monotonic()
        for topic, type_name in sorted(topics.items()):
            mon.ignore = {topic}
            result['topics'][topic] = {'type': type_name, 'sent': fuzz_topic(
                mon.node, topic, type_name, per_topic, gap_s)}
            print(f'[fuzz] {spec.name}: {topic} ({type_name}): '
                  f"{result['topics'][topic]['sent']} messages", flush=True)
        mon.ignore = set()
        result['fuzz_s'] = time.monotonic() - t0
        time.sleep(2.0)
        result['died'] = sorted({s.split(' died ', 1)[0].split()[-1] for _, s in lines
                                 if s.startswith('[launch]') and ' died ' in s})
        result['tracebacks'] = sum('Traceback' in s for _, s in lines)
        result['failure'] = failure_lines([s for _, s in lines])[:60]
        result['device_state'] = mon.state()
        if mon.state() != 'ENABLED':
            mon.enable()
            fi._wait(lambda: mon.state() == 'ENABLED', 5.0)
        n0 = mon.rec.checked
        time.sleep(2.0)
        result['commanded_at_end'] = mon.rec.checked - n0 > 50
        result['checked_commands'] = mon.rec.checked
        result['out_of_limits'] = mon.rec.out_of_limits
        return result
    finally:
        launcher.request_stop()
        runner.join(timeout=60)
        mon.close()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--graph', nargs='+', choices=list(fi.SPECS), default=list(fi.SPECS))
    ap.add_argument('--per-topic', type=int, default=1000)
    ap.add_argument('--gap-s', type=float, default=0.002, help='pause between two messages')
    ap.add_argument('--report', type=Path, default=None)
    args = ap.parse_args(argv)
    isolate_dds()
    import rclpy
    rclpy.init()
    results = []
    try:
        for g in args.graph:
            r = fuzz_graph(fi.SPECS[g](), args.per_topic, args.gap_s)
            print(json.dumps({k: v for k, v in r.items() if k not in ('topics', 'failure')}),
                  flush=True)
            print('\n'.join(r.get('failure', [])), flush=True)
            results.append(r)
    finally:
        rclpy.try_shutdown()
    if args.report:
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(json.dumps(results, indent=1) + '\n')
    bad = [r for r in results if 'error' in r or r['died'] or r['out_of_limits']]
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
