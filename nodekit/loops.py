"""The loops and the polled reads of a node (LabNode.create_loop, create_triggered_loop,
create_polled_subscription), each with its period statistics on /diagnostics.

- ``RateLoop``: a timer at a fixed rate (a source: a device sampled, a program played).
- ``TriggeredLoop``: a loop clocked by a device's samples (a drive answering each encoder
  sample): one tick per sample, its period from the sample stamps.
- ``PolledSubscription``: a subscription read on demand, the newest sample taken when the
  node wants it (a viewer at 30 Hz on a 200 Hz topic takes 30 a second).
"""
from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any, Callable

from rclpy.node import Node

from .diagnostics import OK, WARN
from .period_stats import PeriodStats

if TYPE_CHECKING:
    from .node import LabNode

class _Loop:
    """Period statistics of a loop, reported on /diagnostics as ``loop <name>``."""

    def __init__(self, node: 'LabNode', name: str, rate_hz: float) -> None:
        self.name, self.rate_hz = name, rate_hz
        self.stats = PeriodStats(1.0 / rate_hz)
        node.add_status(f'loop {name}', self._status)

    def _status(self) -> tuple[bytes, str, dict[str, Any]]:
        s = self.stats.summary()
        level = OK if s.late <= 0.01 * max(s.count, 1) and s.overruns <= 0.01 * max(
            s.count, 1) else WARN
        return level, f'{s.rate_hz:.1f} Hz (nominal {self.rate_hz:g})', {
            'rate_hz': f'{s.rate_hz:.2f}', 'period_p50_ms': f'{1e3 * s.p50_s:.3f}',
            'period_p99_ms': f'{1e3 * s.p99_s:.3f}', 'period_max_ms': f'{1e3 * s.max_s:.3f}',
            'overruns': s.overruns, 'late_ticks': s.late, 'ticks': s.count}


class PolledSubscription:
    """A subscription read on demand (LabNode.create_polled_subscription). ``close()``
    removes its reader (the writers stop sending to it), ``open()`` makes it again."""

    def __init__(self, node: Node, msg_type: type, topic: str, qos_profile: Any,
                 composition: Any = None) -> None:
        self.node, self.msg_type, self.topic, self.qos = node, msg_type, topic, qos_profile
        self.sub: Any = None
        self.msg: Any = None             # the newest sample taken so far
        self.taken = 0
        self._comp = composition         # composed: read in-process when a member publishes
        self._routed = self._wanted = False
        self.open()

    def _keep(self, msg: Any) -> None:
        self.msg = msg
        self.taken += 1

    def open(self) -> None:
        if self._comp is not None:
            # in a composed process the newest message is kept as it is published (a
            # reference, no copy); a topic no member publishes is not read
            self._wanted = True
            if not self._routed and self._comp.finalized:
                self._routed = self._comp.route(self.topic, self._keep)
            return
        if self.sub is None:
            self.sub = self.node.create_subscription(self.msg_type, self.topic,
                                                     lambda _m: None, self.qos)

    def close(self) -> None:
        if self._comp is not None:
            if self._routed:
                self._comp.unroute(self.topic, self._keep)
            self._routed = self._wanted = False
            self.msg = None
            return
        if self.sub is not None:
            self.node.destroy_subscription(self.sub)
            self.sub, self.msg = None, None

    def latest(self) -> Any:
        """The newest sample (taking what the middleware holds), or None before the first
        (or while closed)."""
        if self._comp is not None:
            if self._wanted and not self._routed:
                self.open()              # routed once the composition is complete
            return self.msg
        while self.sub is not None:
            got = self.sub.handle.take_message(self.sub.msg_type, self.sub.raw)
            if got is None:
                break
            self.msg, self.taken = got[0], self.taken + 1
        return self.msg


class RateLoop(_Loop):
    """A timer at a fixed rate on the node's clock (a source: a device sampled, a program
    played). Its periods are measured on the wall clock, what the machine delivered."""

    def __init__(self, node: 'LabNode', name: str, rate_hz: float,
                 callback: Callable[[], None]) -> None:
        super().__init__(node, name, rate_hz)
        self._cb = callback
        self._clock = time.perf_counter
        self.timer = node.create_timer(1.0 / rate_hz, self._tick)

    def _tick(self) -> None:
        t0 = self._clock()
        self._cb()
        self.stats.tick(t0, self._clock() - t0)


class TriggeredLoop(_Loop):
    """A loop clocked by a device's samples (a drive answering each encoder sample, as on an
    EtherCAT cyclic bus): one tick per sample, its period from the sample stamps (the
    device's clock: a missing sample is a late tick), the time taken to answer it measured
    here (an overrun when longer than the period). Use ``with loop.tick(stamp_ns):``."""

    def __init__(self, node: 'LabNode', name: str, rate_hz: float) -> None:
        super().__init__(node, name, rate_hz)
        self._t0 = 0.0
        self._stamp = 0

    def tick(self, sample_stamp_ns: int) -> 'TriggeredLoop':
        self._stamp = sample_stamp_ns
        return self

    def __enter__(self) -> 'TriggeredLoop':
        self._t0 = time.perf_counter()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stats.tick(self._stamp * 1e-9, time.perf_counter() - self._t0)
