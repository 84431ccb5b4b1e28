"""What a node says on /diagnostics (LabNode wires it): its named statuses, its traffic
(messages counted per topic, the latency of each hop from the source sample's stamp) and
the peers whose QoS does not match its own.

A status is a function returning (level, message, values), called once a diagnostics period;
the level is ``OK``, ``WARN`` or ``ERROR`` (or 0-2).
"""
from __future__ import annotations

from typing import Any, Callable, Iterable

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rclpy.qos import QoSCompatibility, qos_check_compatible

from .period_stats import PercentileWindow

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR
StatusFn = Callable[[], tuple[int | bytes, str, dict[str, Any]]]   # level: OK, WARN, ERROR or 0-2


def level_byte(level: Any) -> bytes:
    """diagnostic_msgs wants a byte for the level (an int fails ROS_PYTHON_CHECK_FIELDS)."""
    return level if isinstance(level, bytes) else bytes([int(level)])


def diagnostic_array(fqn: str, statuses: Iterable[tuple[str, StatusFn]],
                     stamp: Time) -> DiagnosticArray:
    """One DiagnosticArray of the node ``fqn``: each status as ``<fqn>: <name>``."""
    arr = DiagnosticArray()
    arr.header.stamp = stamp
    for name, fn in statuses:
        level, message, values = fn()
        arr.status.append(DiagnosticStatus(
            level=level_byte(level), name=f'{fqn}: {name}', message=message, hardware_id=fqn,
            values=[KeyValue(key=k, value=str(v)) for k, v in values.items()]))
    return arr


class Traffic:
    """Messages counted per name (``counts``) and hop latencies (s) per name, reported as
    counts and ``<name>_p50_ms`` / ``_p99_ms``."""

    def __init__(self) -> None:
        self.counts: dict[str, int] = {}
        self._latency: dict[str, PercentileWindow] = {}

    def latency(self, name: str, seconds: float) -> None:
        w = self._latency.get(name)
        if w is None:
            w = self._latency[name] = PercentileWindow()
        w.add(seconds)

    def status(self) -> tuple[bytes, str, dict[str, Any]]:
        values: dict[str, Any] = dict(self.counts)
        for name, w in self._latency.items():
            pct = w.percentiles([50.0, 99.0])
            if pct is not None:
                values.update({f'{name}_samples': w.count, f'{name}_p50_ms': f'{1e3 * pct[0]:.3f}',
                               f'{name}_p99_ms': f'{1e3 * pct[1]:.3f}'})
        return OK, f'{sum(self.counts.values())} messages', values


def incompatible_peers(node: Node) -> list[str]:
    """The peers of ``node`` whose QoS does not match its own on a topic both use (they
    exchange nothing), from the graph's view of both ends (the profiles as the middleware
    reports them)."""
    me = (node.get_name(), node.get_namespace())
    found = []
    topics = {s.topic_name for s in node.subscriptions} | {p.topic_name for p in node.publishers}
    for topic in sorted(topics):
        pubs = node.get_publishers_info_by_topic(topic)
        subs = node.get_subscriptions_info_by_topic(topic)
        mine_p = [i for i in pubs if (i.node_name, i.node_namespace) == me]
        mine_s = [i for i in subs if (i.node_name, i.node_namespace) == me]
        for ours, theirs, role in ((mine_s, pubs, 'publisher'), (mine_p, subs, 'subscription')):
            for o in ours:
                for t in theirs:
                    if (t.node_name, t.node_namespace) == me:
                        continue
                    pq, sq = (t.qos_profile, o.qos_profile) if role == 'publisher' else (
                        o.qos_profile, t.qos_profile)
                    if qos_check_compatible(pq, sq)[0] == QoSCompatibility.ERROR:
                        found.append(f'{topic}: {role} {t.node_namespace.rstrip("/")}/'
                                     f'{t.node_name} has incompatible QoS')
    return sorted(set(found))
