"""bag_recorder: records topics of a running graph into a rosbag2 directory (MCAP).

Topics are chosen by name (``topics``), by regular expression (``regex``) or all
(``all``), minus ``exclude``; they are discovered while recording, so nodes may start
later. Each topic is subscribed raw with a QoS compatible with all its publishers (reliable
only if every publisher is; transient local only if every publisher is), and the bytes
received are written as they are (no decode/encode), stamped with the receive time. The
offered QoS profiles go into the bag. SIGINT/SIGTERM close the bag completely; after a
SIGKILL at most ``flush_period_s`` is lost and ``bag_recover`` rebuilds the index.
"""
from __future__ import annotations

import re
import time
from datetime import datetime
from pathlib import Path

from rclpy.clock import Clock as RclClock
from rclpy.clock_type import ClockType
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                       ReliabilityPolicy)
from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                QosReliability, QosTime)

from nodekit.node import LabNode
from nodekit.runtime import run_node
from nodekit.params import Param, ParameterError

from .types import message_class, typestore_for
from .writer import BagWriter


def to_bag_qos(profile: QoSProfile) -> Qos:
    """rclpy QoS of a publisher -> the offered_qos_profiles entry of rosbag2."""

    def t(d) -> QosTime:
        ns = d.nanoseconds
        return QosTime(sec=ns // 10**9, nsec=ns % 10**9)

    return Qos(
        history=QosHistory(int(profile.history)), depth=profile.depth,
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=t(profile.deadline), lifespan=t(profile.lifespan),
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration=t(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions)


def subscription_qos(offered: list[QoSProfile], depth: int) -> QoSProfile:
    """A subscription QoS that matches every offered profile (as rosbag2 adapts it)."""
    reliable = bool(offered) and all(p.reliability == ReliabilityPolicy.RELIABLE
                                     for p in offered)
    transient = bool(offered) and all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL
                                      for p in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=(ReliabilityPolicy.RELIABLE if reliable
                                   else ReliabilityPolicy.BEST_EFFORT),
                      durability=(DurabilityPolicy.TRANSIENT_LOCAL if transient
                                  else DurabilityPolicy.VOLATILE),
                      liveliness=LivelinessPolicy.AUTOMATIC)


class Recorder(LabNode):
    PARAMS = {
        'output': Param('', 'bag directory to create (default: bags/rec_<date-time>)'),
        'topics': Param([''], 'topic names to record (resolved against the namespace)'),
        'regex': Param('', 'record topics matching this regular expression'),
        'all': Param(False, 'record every topic'),
        'exclude': Param(r'^/(rosout|parameter_events)$', 'regular expression of topics to skip'),
        'discovery_period_s': Param(0.2, 'how often to look for new topics', range=(0.01, 10.0)),
        'flush_period_s': Param(0.5, 'close and flush a chunk at least this often (bounds '
                                'what a SIGKILL loses)', range=(0.05, 10.0)),
        'queue_depth': Param(1000, 'subscription queue depth', range=(1, 100000)),
        'max_duration_s': Param(0.0, 'stop after this many seconds (0: until stopped)',
                                range=(0.0, 1e7)),
        'compress': Param(True, 'zstd chunk compression'),
        'lockstep_nodes': Param([''], 'lockstep: the graph\'s nodes, whose topics must be '
                                'subscribed before the simulation may start'),
    }

    def __init__(self) -> None:
        super().__init__('bag_recorder')
        self.names = {self.resolve_topic_name(t) for t in self.p.topics if t}
        try:
            self.regex = re.compile(self.p.regex) if self.p.regex else None
            self.exclude = re.compile(self.p.exclude) if self.p.exclude else None
        except re.error as err:
            raise ParameterError('regex', self.p.regex, f'a valid regular expression ({err})')
        if not (self.names or self.regex or self.p.all):
            raise ParameterError('topics', self.p.topics, 'at least one topic, a regex, or all')
        out = self.p.output or f'bags/rec_{datetime.now():%Y%m%d_%H%M%S}'
        self.path = Path(out)
        self.writer: BagWriter | None = None
        self.subs: dict[str, object] = {}
        self.conns: dict[str, object] = {}
        self.counts: dict[str, int] = {}
        self.t0 = time.monotonic()
        # discovery and disk I/O run on the wall clock, also when the recording is on a
        # simulated one (which stands still until the graph is up)
        steady = RclClock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(self.p.discovery_period_s, self.discover, clock=steady)
        self.create_timer(min(0.1, self.p.flush_period_s / 2), self.flush, clock=steady)
        self.add_status('recording', self._status)
        self.get_logger().info(f'recording into {self.path}')
        self.discover()

    def wanted(self, topic: str) -> bool:
        if self.exclude and self.exclude.search(topic) and topic not in self.names:
            return False
        return (topic in self.names or self.p.all
                or bool(self.regex and self.regex.search(topic)))

    def discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subs or not self.wanted(topic):
                continue
            if len(types) != 1:
                self.get_logger().warning(f'{topic} has {len(types)} types {types}: skipped')
                continue
            offered = [i.qos_profile for i in self.get_publishers_info_by_topic(topic)]
            if not offered:
                continue
            msgtype = types[0]
            try:
                cls = message_class(msgtype)
                if self.writer is None:
                    self.writer = BagWriter(self.path, typestore_for([msgtype]),
                                            self.p.flush_period_s, self.p.compress)
                else:
                    typestore_for([msgtype], store=self.writer.typestore)
                conn = self.writer.add_topic(topic, msgtype, [to_bag_qos(q) for q in offered])
            except (LookupError, ImportError) as err:
                self.get_logger().error(f'cannot record {topic} ({msgtype}): {err}')
                self.subs[topic] = None
                continue
            self.conns[topic] = conn
            self.counts[topic] = 0
            self.subs[topic] = self.create_subscription(
                cls, topic, self._make_cb(topic, conn),
                subscription_qos(offered, self.p.queue_depth), raw=True)
            self.get_logger().info(f'recording {topic} [{msgtype}]')

    def lockstep_missing(self) -> list[str]:
        """Under lockstep the simulation starts once this is empty (nodekit.lockstep.
        ReadyAnnouncer): every node of the graph (``lockstep_nodes``) discovered, and every
        wanted topic they publish subscribed to."""
        missing = []
        for fqn in (n for n in self.p.lockstep_nodes if n):
            ns, _, name = fqn.rpartition('/')
            try:
                topics = self.get_publisher_names_and_types_by_node(name, ns or '/')
            except Exception:                     # not discovered yet
                missing.append(f'node {fqn}')
                continue
            missing += [t for t, _ in topics if self.wanted(t) and t not in self.subs]
        return missing or ([] if self.subs else ['no topic to record yet'])

    def _make_cb(self, topic: str, conn):
        clock = self.get_clock()
        writer = self.writer
        assert writer is not None               # opened before any subscription
        counts = self.counts

        def cb(data: bytes) -> None:
            writer.write(conn, clock.now().nanoseconds, data)
            counts[topic] += 1
        return cb

    def flush(self) -> None:
        if self.writer is not None:
            self.writer.maybe_flush()
        if self.p.max_duration_s and time.monotonic() - self.t0 >= self.p.max_duration_s:
            self.request_exit(0, 'max_duration_s reached')

    def _status(self):
        total = sum(self.counts.values())
        return 0, f'{len(self.counts)} topics, {total} messages', {
            'path': str(self.path), **{t: n for t, n in self.counts.items()}}

    def on_shutdown(self) -> None:
        if self.writer is not None:
            self.writer.close()
            self.get_logger().info(f'closed {self.path}: {self.writer.count} messages')
        else:
            self.get_logger().warning('no matching topic appeared: no bag written')


def main() -> None:
    run_node(Recorder)


if __name__ == '__main__':
    main()
