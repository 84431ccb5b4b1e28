"""Time for a graph of nodes: real time, or lockstep with the mock hardware as clock master.

``realtime``: every node runs on the wall clock; a mock's hardware loop is a timer, a drive
answers each sample as it comes, a source samples on a timer.

``lockstep`` (docs/time.md): the mock owns time. It publishes ``/clock``, every other
node runs with ``use_sim_time``, and the mock advances its physics by one bus period only
when every answer it waits for has arrived: the drive's command stamped with the sample it
answers, and the acknowledgement of every sensor frame a consumer must have seen before the
next tick. Nothing is lost in between (streams reliable, a few samples deep) and nothing is
decided by arrival times: a source samples on the simulated grid, and a node that joins
inputs from different paths uses, for its work at time t, each input's latest sample
stamped at or before ``t - delay`` and waits until that input has reached it (its
watermark). So a run's result depends on its parameters, not on how busy the machine is.
If an answer does not come within ``lockstep_timeout_s`` (wall clock), the mock goes to
FAULT and says which input it waited for; it never steps on silently.

Pieces:
- :class:`ClockMaster` (in the mock): ticks, ``/clock``, answers, pacing (real_time_factor).
- :class:`SamplingClock` (in a source): samples on the node's clock at a fixed rate; under sim
  time once per grid instant passed, even when two /clock updates arrive at once.
- :class:`Gate` and :class:`Join` (in a node that joins inputs): watermarks and the pending
  work they release.
- :func:`ack`: a consumer acknowledges a sensor frame the master waits for.
"""
from __future__ import annotations

import sys
import threading
import time
from collections import deque
from typing import Any, Callable, Sequence

import rclpy
from lab_robots_msgs.msg import StringStamped
from rclpy.clock import Clock as RclClock, ClockType
from rclpy.time import Time as RclTime
from rclpy.timer import Timer
from rosgraph_msgs.msg import Clock

from . import qos
from .loops import RateLoop, TriggeredLoop
from .diagnostics import ERROR, OK, WARN
from .node import LabNode, stamp_from_ns
from .period_stats import PercentileWindow
from .params import Param

REALTIME, LOCKSTEP = 'realtime', 'lockstep'
CLOCK_MODES = (REALTIME, LOCKSTEP)
ACK_TOPIC = '/lockstep/ack'
READY_TOPIC = '/lockstep/ready'
TICK_TOPIC = '/lockstep/tick'       # every tick, for the sources' samplers (/clock is slower)
SETTLE_S = 1.0          # after the last node is ready: the rest of discovery, the recorder
YIELD_S = 0.02          # a composed graph's tick loop hands the executor back this often
_NS = 1_000_000_000
_SKIP_INPUTS = ('/clock', '/parameter_events', ACK_TOPIC, READY_TOPIC, TICK_TOPIC)

# the parameters of every mock (the clock master of its graph in lockstep)
CLOCK_PARAMS = {
    'clock': Param(REALTIME, 'realtime: the hardware runs on the wall clock; lockstep: this '
                   'mock is the clock master (nodekit.lockstep)', choices=CLOCK_MODES),
    'real_time_factor': Param(1.0, 'lockstep: simulated time per wall time (0: as fast as '
                              'the graph goes)', range=(0.0, 100.0)),
    'lockstep_timeout_s': Param(2.0, 'lockstep: FAULT when an answer has not come after this '
                                'long (wall clock)', range=(0.01, 600.0)),
    'lockstep_nodes': Param([''], 'lockstep: the nodes (fully qualified names) to wait for '
                            'before t = 0'),
    'clock_publish_hz': Param(50.0, 'lockstep: /clock rate (every node\'s time; the sources '
                              'sample on /lockstep/tick)', range=(1.0, 10000.0)),
    'tick_publish_hz': Param(0.0, 'lockstep: /lockstep/tick rate, a common multiple of the '
                             'sources\' sampling rates (0: every tick)', range=(0.0, 10000.0)),
}


class ReadyAnnouncer:
    """Under sim time, until the simulation starts: whether every input of the node has a
    publisher, said on /lockstep/ready (latched; ``<node>`` ready, ``!<node>`` not ready any
    more, say a recorder that found a new topic to subscribe to); the clock master starts
    the simulation once every node has been ready for a settling second. A node lists in
    ``optional_inputs`` the topics it can do without (force feedback, say), or defines
    ``lockstep_missing()`` for a condition of its own."""

    def __init__(self, node: LabNode) -> None:
        self.node = node
        self.ready: bool | None = None
        self._n_subs = -1
        self._pub = node.create_publisher(StringStamped, READY_TOPIC, qos.READY_WRITER)
        self._checks = 0
        self._timer = node.create_timer(0.1, self._check,
                                        clock=RclClock(clock_type=ClockType.STEADY_TIME))

    def missing(self) -> list[str]:
        own = getattr(self.node, 'lockstep_missing', None)
        if own is not None:
            return own()
        out = []
        for sub in self.node.subscriptions:
            t = sub.topic_name
            if t in _SKIP_INPUTS or t.endswith('/state_command') or \
                    t in getattr(self.node, 'optional_inputs', ()):
                continue
            if self.node.count_publishers(t) == 0:
                out.append(t)
        return out

    def _check(self) -> None:
        if self.node.now_ns() > 0:              # the simulation runs: nothing more to say
            self.node.destroy_timer(self._timer)
            return
        # a new subscription (a recorder found a topic) is matched on the publisher's side
        # some time later: not ready this round, so the master's settling starts again
        n_subs = len(list(self.node.subscriptions))
        ready = not self.missing() and n_subs == self._n_subs
        self._n_subs = n_subs
        self._checks += 1
        # said again every second: a reader that lost it (a full queue) hears it next time
        if ready != self.ready or self._checks % 10 == 0:
            self.ready = ready
            name = self.node.get_fully_qualified_name()
            self._pub.publish(StringStamped(string=name if ready else f'!{name}'))


def ack_publisher(node: LabNode) -> Any | None:
    """The acknowledgement publisher of a lockstep node (None in real time)."""
    return node.create_publisher(StringStamped, ACK_TOPIC, qos.STREAM_LOCKSTEP) \
        if node.sim_time else None


def ack(pub: Any | None, key: str, stamp: Any) -> None:
    """Acknowledge the frame ``key`` stamped ``stamp`` (a no-op in real time)."""
    if pub is not None:
        msg = StringStamped(string=key)
        msg.header.stamp = stamp
        pub.publish(msg)


# --------------------------------------------------------------------------- master
class ClockMaster:
    """The hardware loop of a mock, in either clock mode.

    ``tick(t_ns)`` runs the hardware for one bus period ending at ``t_ns`` and publishes
    its samples, stamped ``t_ns``; in lockstep it names, with :meth:`expect`, the answers it
    needs before the next tick. Answers arrive through :meth:`answer` (the drive's commands)
    and through ``/lockstep/ack`` (sensor frames). Real time: a wall-clock timer calls
    ``tick(now)``. Lockstep: t = k / rate_hz exactly; the next tick runs when every answer
    of this one is in, no earlier than ``t / real_time_factor`` of wall time since the start
    (0: as fast as the graph goes).
    """

    @classmethod
    def of(cls, node: LabNode, tick: Callable[[int], None]) -> 'ClockMaster':
        """The master of a mock whose PARAMS include CLOCK_PARAMS and ``rate_hz``."""
        p = node.p
        return cls(node, p.rate_hz, tick, mode=p.clock, real_time_factor=p.real_time_factor,
                   timeout_s=p.lockstep_timeout_s, on_fault=node.fault,
                   nodes=p.lockstep_nodes, clock_publish_hz=p.clock_publish_hz,
                   tick_publish_hz=p.tick_publish_hz)

    def __init__(self, node: LabNode, rate_hz: float, tick: Callable[[int], None], *,
                 mode: str, real_time_factor: float, timeout_s: float,
                 on_fault: Callable[[str], None], nodes: Sequence[str] = (),
                 clock_publish_hz: float = 50.0, tick_publish_hz: float = 0.0) -> None:
        if mode not in CLOCK_MODES:
            raise ValueError(f'clock mode {mode!r}')
        self.node, self.rate_hz, self._tick = node, rate_hz, tick
        self.mode, self.rtf, self.timeout_s, self._on_fault = (mode, real_time_factor,
                                                                timeout_s, on_fault)
        self.period_ns = int(round(_NS / rate_hz))
        self.k = 0
        self.t_ns = 0
        self.waiting: dict[str, int] = {}        # answer key -> stamp it must carry
        self.faulted = False
        self.ticks = 0
        # both modes: the device cycles' period statistics (before either branch returns)
        self.loop = TriggeredLoop(node, 'hardware', rate_hz)
        self._wall0: float | None = None
        self._waited_since = 0.0
        self._early: dict[str, int] = {}         # answers that came before they were expected
        # held through every tick: a callback that changes the device's state (a state
        # command, a brake) takes it, so the change lands between two bus cycles, as a
        # drive applies it at its next cycle, never halfway through a physics step
        # (real time ticks in a thread of their own); reentrant: a tick may fault
        self.lock = threading.RLock()
        if mode == REALTIME:
            # the device's own clock: a thread of its own on absolute deadlines (cheaper and
            # steadier than an executor timer at 500 Hz; rt_priority applies to it too)
            sys.setswitchinterval(min(sys.getswitchinterval(), 2e-4))
            self._running = True
            self._thread = threading.Thread(target=self._hardware_thread, daemon=True,
                                            name='hardware')
            # started from the executor, once the node's constructor has returned: a tick
            # that ran before it finished would find the node half-built (a mock_delta under
            # load died of "no attribute 'clock'" on its first frame)
            self._starter = node.create_timer(
                0.001, self._start_thread, clock=RclClock(clock_type=ClockType.STEADY_TIME))
            node.close_with(self._join)
            return
        # the master's own clock is the simulated time it ticks (LabNode: one time base for
        # the graph); what waits on the wall clock (start-up, the timeout, pacing) says so
        self._own_clock: Any = node.get_clock()     # a ROSClock (rclpy 7.1's stubs: Clock)
        self._steady = steady = RclClock(clock_type=ClockType.STEADY_TIME)
        comp = getattr(node, '_composition', None)      # composed (nodekit.container):
        self._after_tick: list[Callable[[int], None]] = []   # members polling their devices
        if comp is not None:
            comp.clock_master = self
            self._after_tick = comp.after_tick
        self._clock_pub = node.create_publisher(Clock, '/clock', qos.STREAM_LOCKSTEP)
        self._tick_pub = node.create_publisher(Clock, TICK_TOPIC, qos.STREAM_LOCKSTEP)
        self.clock_every = max(1, int(round(rate_hz / clock_publish_hz)))
        self.tick_every = max(1, int(round(rate_hz / tick_publish_hz))) if tick_publish_hz \
            else 1
        self.round_trip = PercentileWindow()     # wall time from a tick to its last answer
        node.create_subscription(StringStamped, ACK_TOPIC, self._on_ack, qos.STREAM_LOCKSTEP)
        self._pace: Timer | None = None
        self._in_loop = False
        self._watch = node.create_timer(0.05, self._check_timeout, clock=steady)
        self.expected_nodes = {n for n in nodes if n}
        self.ready_nodes: set[str] = set()
        self._all_ready_at: float | None = None
        node.create_subscription(StringStamped, READY_TOPIC, self._on_ready, qos.READY_READER)
        self._startup = node.create_timer(0.1, self._start_when_ready, clock=steady)
        node.add_status('lockstep', self._status)

    def _start_thread(self) -> None:
        self.node.destroy_timer(self._starter)
        if self._running and self._thread.ident is None:
            self._thread.start()

    # ---------------------------------------------------------------- lockstep
    def _on_ready(self, msg: StringStamped) -> None:
        name = msg.string
        if name.startswith('!'):
            self.ready_nodes.discard(name[1:])
        else:
            self.ready_nodes.add(name)

    def _start_when_ready(self) -> None:
        missing = sorted(self.expected_nodes - self.ready_nodes)
        if missing:
            self._all_ready_at = None            # settle again once they are all back
            self.node.report_recurring('lockstep start', 'lockstep: waiting for '
                                       + ', '.join(missing), 'info')
            return
        now = time.monotonic()
        if self._all_ready_at is None:
            self._all_ready_at = now
        if now - self._all_ready_at < SETTLE_S:
            return
        self.node.destroy_timer(self._startup)
        self.node.get_logger().info(f'lockstep: the graph is up, t = 0 at {self.rate_hz:g} Hz '
                                    f'(real_time_factor {self.rtf:g})')
        self._wall0 = time.monotonic()
        self._loop()

    def expect(self, key: str, stamp_ns: int | None = None) -> None:
        """In lockstep: the next tick waits for ``key`` stamped ``stamp_ns`` (default: this
        tick's time, for a command answering this tick's sample)."""
        if self.mode == LOCKSTEP:
            want = self.t_ns if stamp_ns is None else stamp_ns
            if self._early.get(key) == want:
                del self._early[key]
                return
            self.waiting[key] = want

    def answer(self, key: str, stamp_ns: int) -> None:
        """An answer arrived (a command stamped with the sample it answers)."""
        if self.mode != LOCKSTEP:
            return
        want = self.waiting.get(key)
        if want is None:
            self._early[key] = stamp_ns          # before tick() said it expects it
            return
        if stamp_ns == want:
            del self.waiting[key]
            if not self.waiting:
                self.round_trip.add(time.monotonic() - self._waited_since)
                if not self._in_loop:        # else the tick loop under way goes on
                    self._schedule()

    def _on_ack(self, msg: StringStamped) -> None:
        self.answer(msg.string, msg.header.stamp.sec * _NS + msg.header.stamp.nanosec)

    def _schedule(self) -> None:
        if self.faulted:
            return
        if self._pace_delay() > 0.0:
            self._pace_later()
            return
        self._loop()

    def _pace_delay(self) -> float:
        """Wall time to wait before the next tick (real_time_factor > 0), else 0."""
        if self.rtf <= 0.0 or self._wall0 is None:
            return 0.0
        due = self._wall0 + (self.k + 1) * self.period_ns * 1e-9 / self.rtf
        delay = due - time.monotonic()
        return delay if delay > 5e-4 else 0.0

    def _pace_later(self, delay: float | None = None) -> None:
        """The next tick loop after ``delay`` of wall time, on one timer re-armed each time
        (a timer made and destroyed per tick changes the executor's entities, and the lean
        executor rebuilds its wait set for that: 0.8 of real time paced, 1.4 unpaced)."""
        delay = self._pace_delay() if delay is None else delay
        if self._pace is None:
            self._pace = self.node.create_timer(max(delay, 1e-6), self._paced,
                                                clock=self._steady)
            return
        self._pace.timer_period_ns = max(int(delay * 1e9), 1000)
        self._pace.reset()

    def _paced(self) -> None:
        assert self._pace is not None          # it is what called this
        self._pace.cancel()
        if not self.faulted:
            self._loop()

    def _loop(self) -> None:
        """Ticks, one after the other, while every answer of the last one is in: in a
        composed process (nodekit.container) the answers come within the tick itself (the
        drive's callback runs inside the encoder's publish), so the graph runs in this loop
        without a wake-up per tick; answers still to come over DDS end it (their arrival
        calls it again), and so does pacing. It hands the executor back every YIELD_S of
        wall time (timers, services, readers outside the process), resuming at once."""
        if self._in_loop:
            return
        self._in_loop = True
        t_end = time.monotonic() + YIELD_S
        try:
            while True:
                self._next()
                if self.waiting or self.faulted:
                    return
                if self._pace_delay() > 0.0:
                    self._pace_later()
                    return
                if time.monotonic() > t_end:
                    self._pace_later(0.0)            # the executor's turn, then on
                    return
        finally:
            self._in_loop = False

    def _next(self) -> None:
        self.k += 1
        self.t_ns = self.k * self.period_ns
        msg = Clock()
        msg.clock = stamp_from_ns(self.t_ns)
        if self.k % self.clock_every == 1 or self.clock_every == 1:
            self._clock_pub.publish(msg)
        if self.k % self.tick_every == 0:
            self._tick_pub.publish(msg)
        self._waited_since = time.monotonic()
        with self.loop.tick(self.t_ns):
            self._run(self.t_ns)
        for hook in self._after_tick:
            hook(self.t_ns)

    def _check_timeout(self) -> None:
        if self.faulted or self._wall0 is None or not self.waiting:
            return
        waited = time.monotonic() - self._waited_since
        if waited > self.timeout_s:
            self.faulted = True
            what = ', '.join(f'{k} stamped {v * 1e-9:.4f} s' for k, v in self.waiting.items())
            self._on_fault(f'lockstep: waited {waited:.1f} s for {what}; the simulation '
                           'is stopped')
            # a stopped simulation cannot go on: the mock ends (exit 3), so its launcher
            # ends the graph and names it
            self.node.request_exit(3)

    def achieved_factor(self) -> float:
        """Simulated time over wall time since the start."""
        if self._wall0 is None:
            return 0.0
        wall = time.monotonic() - self._wall0
        return self.t_ns * 1e-9 / wall if wall > 0 else 0.0

    def _status(self) -> tuple[bytes, str, dict[str, Any]]:
        vals = {'sim_time_s': f'{self.t_ns * 1e-9:.4f}', 'ticks': self.ticks,
                'real_time_factor': self.rtf,
                'achieved_real_time_factor': f'{self.achieved_factor():.3f}',
                'waiting_for': ', '.join(self.waiting) or '-'}
        comp = getattr(self.node, '_composition', None)
        if comp is not None and self.ticks:   # composed: the traffic a tick carries
            vals.update(messages_per_tick=f'{comp.messages / self.ticks:.2f}',
                        deliveries_per_tick=f'{comp.deliveries / self.ticks:.2f}')
        pct = self.round_trip.percentiles([50.0, 99.0])
        if pct is not None:
            vals.update(round_trip_p50_ms=f'{1e3 * pct[0]:.3f}',
                        round_trip_p99_ms=f'{1e3 * pct[1]:.3f}')
        if self.faulted:
            return ERROR, 'stopped: an answer did not come', vals
        if self._wall0 is None:
            return WARN, 'waiting for the graph to start', vals
        return OK, f'x{self.achieved_factor():.2f} real time', vals

    def _hardware_thread(self) -> None:
        """Real time: tick at k / rate_hz of the wall clock (a late tick is not caught up:
        the next deadline is the next period from now)."""
        period = self.period_ns * 1e-9
        deadline = time.monotonic() + period
        node = self.node
        while self._running and node.exit_code is None:
            wait = deadline - time.monotonic()
            if wait > 0:
                time.sleep(wait)                     # the kernel's timer: no spinning
            t = node.now_ns()
            try:
                with self.loop.tick(t):
                    self._run(t)
            except Exception as err:                 # the context is gone (shutdown)
                if node.exit_code is None and rclpy.ok():
                    node.get_logger().error(f'hardware loop: {err!r}')
                    node.request_exit(1)
                return
            deadline += period
            now = time.monotonic()
            if now > deadline + period:              # fell behind: resume from now
                deadline = now + period

    def stop(self) -> None:
        self._running = False

    def _join(self) -> None:
        """The node is destroyed: the hardware thread ends first (no tick on a destroyed
        publisher)."""
        self.stop()
        if self._thread.ident is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)           # (a thread never started: nothing to end)

    # ---------------------------------------------------------------- both
    def _run(self, t_ns: int) -> None:
        with self.lock:
            if self.mode == LOCKSTEP:
                self._own_clock.set_ros_time_override(RclTime(nanoseconds=t_ns))
            self.t_ns = t_ns
            self.ticks += 1
            self._tick(t_ns)

    def device_now_ns(self) -> int:
        """The device's time now: the wall clock in real time, the last tick's in lockstep
        (what a command answering a sample taken from now on is stamped at least)."""
        return self.node.now_ns() if self.mode == REALTIME else self.t_ns


# --------------------------------------------------------------------------- sources
class SamplingClock:
    """A source's sampling clock: ``callback(t_ns)`` at ``rate_hz`` on the node's clock.

    Real time: a timer (t = now). Under sim time: on every tick of the clock master
    (/lockstep/tick), once for each instant of the grid k / rate_hz passed since the last
    sample, in order, with t = that instant; so a source's samples land on the same
    simulated instants however the graph is scheduled, and none is skipped."""

    def __init__(self, node: LabNode, name: str, rate_hz: float,
                 callback: Callable[[int], None]) -> None:
        self.node, self._cb = node, callback
        self.period_ns = int(round(_NS / rate_hz))
        self.last_ns: int | None = None
        if not node.sim_time:
            self.loop: Any = RateLoop(node, name, rate_hz, lambda: callback(node.now_ns()))
            return
        self.loop = TriggeredLoop(node, name, rate_hz)
        node.create_subscription(Clock, TICK_TOPIC, self._on_tick, qos.STREAM_LOCKSTEP)

    def _on_tick(self, msg: Clock) -> None:
        now = msg.clock.sec * _NS + msg.clock.nanosec
        k = now // self.period_ns
        k0 = k if self.last_ns is None else self.last_ns // self.period_ns + 1
        for i in range(k0, k + 1):
            t = i * self.period_ns
            self.last_ns = t
            with self.loop.tick(t):
                self._cb(t)


# --------------------------------------------------------------------------- joins
class Gate:
    """One input of a node that joins inputs from different paths: its messages by stamp.

    ``ready(t)``: in lockstep, whether the input has reached ``t - delay`` (a message
    stamped at or after it has arrived: streams are in order and lossless there); always
    true in real time. ``at(t)``: in lockstep the latest value stamped at or before
    ``t - delay``; in real time simply the latest value (the lowest latency)."""

    def __init__(self, lockstep: bool, delay_s: float = 0.0, keep: int = 64) -> None:
        self.lockstep = lockstep
        self.delay_ns = int(round(delay_s * _NS))
        self._buf: deque[tuple[int, Any]] = deque(maxlen=keep)
        self.watermark = -1

    def put(self, stamp_ns: int, value: Any) -> None:
        if stamp_ns < self.watermark:
            return                                   # out of order: ignored
        self._buf.append((stamp_ns, value))
        self.watermark = stamp_ns

    def ready(self, t_ns: int) -> bool:
        return not self.lockstep or self.watermark >= t_ns - self.delay_ns

    def at(self, t_ns: int) -> tuple[int, Any] | None:
        """(stamp, value) to use for work at ``t_ns``, or None if there is none yet."""
        if not self._buf:
            return None
        if not self.lockstep:
            return self._buf[-1]
        limit = t_ns - self.delay_ns
        for item in reversed(self._buf):
            if item[0] <= limit:
                return item
        return None


class Join:
    """Work triggered by one input (a sample) that needs other inputs (its gates) to have
    reached its time: run at once when they have, else kept and run, in order, when the
    last of them arrives (call :meth:`retry` after every gated message)."""

    def __init__(self, gates: list[Gate], handler: Callable[..., None]) -> None:
        self.gates, self._handler = gates, handler
        self._pending: deque[tuple[int, tuple]] = deque()
        self.waits = 0

    def trigger(self, t_ns: int, *args: Any) -> None:
        if not self._pending and all(g.ready(t_ns) for g in self.gates):
            self._handler(t_ns, *args)
            return
        self.waits += 1
        self._pending.append((t_ns, args))

    def retry(self) -> None:
        while self._pending and all(g.ready(self._pending[0][0]) for g in self.gates):
            t_ns, args = self._pending.popleft()
            self._handler(t_ns, *args)
