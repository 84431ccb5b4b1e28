"""The thin ROS shell every node of the project is built on.

``LabNode`` wires the pure pieces of nodekit to rclpy:
- ``PARAMS`` (a ``{name: Param}`` table) declared and checked at construction -> ``self.p``,
  plus the real-time settings every node has (``rt_priority``, ``cpu_affinity``);
- one clock: the node's ROS clock (``now_ns``), which is the simulated one when the graph
  runs with ``use_sim_time`` (lockstep, a replayed bag's /clock);
- loops: fixed-rate timers for the sources (``create_loop``) and loops clocked by a device's
  samples (``create_triggered_loop``: one tick per sample, the period from the sample stamps),
  their period statistics, late ticks and overruns reported on ``/diagnostics``
  (nodekit.loops);
- diagnostics (nodekit.diagnostics): named statuses, traffic counters and the latency from
  the source sample's stamp per named hop (``record_latency``), the QoS audit of its peers;
- input watchdogs on the node's clock, checked by the spin loop (nodekit.runtime) after
  every callback and at their deadlines (no timer of their own), reported on
  ``/diagnostics`` and calling the node's safe behaviour; a flapping input is logged once
  per 10 s with a count;
- for device nodes, the CRTK ``operating_state`` / ``state_command`` pair and the devices
  they follow (the logic in nodekit.safety).
``nodekit.runtime.run_node`` is the ``main()`` of every executable.
"""
from __future__ import annotations

from typing import Any, Callable, Sequence

import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from lab_robots_msgs.msg import OperatingState as OperatingStateMsg
from lab_robots_msgs.msg import StringStamped
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.timer import Timer
from rclpy.time import Time as RclTime

from . import qos
from .diagnostics import ERROR, OK, WARN, StatusFn, Traffic, diagnostic_array, incompatible_peers
from .safety.follower import HEARTBEAT_S, DeviceFollower
from .safety.operating_state import FAULT, OperatingState
from .params import Param, ParameterError, ParamSpec, declare_params
from .loops import PolledSubscription, RateLoop, TriggeredLoop
from .report_throttle import ReportThrottle
from .safety.watchdog import OnStale, Watchdog


MAX_WAIT_S = 0.5       # the longest wait of the spin loop (an infinite one busy-spins)
_NS = 1_000_000_000

# every node has these (read-only: they act at start-up, nodekit.realtime)
BASE_PARAMS: ParamSpec = {
    'rt_priority': Param(0, 'SCHED_FIFO priority of all the node\'s threads, 1-99 (0: normal '
                         'scheduling); needs CAP_SYS_NICE, else a warning and normal '
                         'scheduling', range=(0, 99)),
    'cpu_affinity': Param([-1], 'CPUs the node\'s threads may run on ([-1]: any)',
                          range=(-1, 4095)),
}


def stamp_from_ns(ns: int) -> Time:
    t = Time()
    t.sec, t.nanosec = divmod(int(ns), _NS)
    return t


def stamp_ns(stamp: Time) -> int:
    return stamp.sec * _NS + stamp.nanosec


# set by nodekit.container while it constructs one of its nodes: the composition (in-process
# routes) and that node's command-line arguments
COMPOSE: dict[str, Any] = {}


class LabNode(Node):
    """Base class of every node: parameters, diagnostics, loops, watchdogs, device state."""

    PARAMS: ParamSpec = {}
    DIAGNOSTICS_PERIOD_S = 1.0
    QOS_AUDIT_PERIOD_S = 5.0

    # rclpy 7.1.6's EventsExecutor calls into Python without the GIL when it delivers an
    # incompatible-QoS event (a segfault: test/test_events_executor.py), so no entity of a
    # LabNode registers rclpy's default QoS event handlers; the node audits the QoS of its
    # peers itself (``_audit_qos``) and reports a mismatch in the log and on /diagnostics.
    def create_subscription(self, msg_type: Any, topic: str, callback: Callable, qos_profile: Any,
                            *, event_callbacks: SubscriptionEventCallbacks | None = None,
                            **kwargs: Any) -> Any:
        kwargs['event_callbacks'] = event_callbacks or SubscriptionEventCallbacks(
            use_default_callbacks=False)
        comp = getattr(self, '_composition', None)
        if comp is not None:         # composed: routed in-process or created on DDS later
            comp.subscription(self, (msg_type, topic, callback, qos_profile), kwargs)
            return None
        return super().create_subscription(msg_type, topic, callback, qos_profile, **kwargs)

    def create_publisher(self, msg_type: Any, topic: str, qos_profile: Any, *,
                         event_callbacks: PublisherEventCallbacks | None = None,
                         **kwargs: Any) -> Any:
        pub = super().create_publisher(
            msg_type, topic, qos_profile, event_callbacks=event_callbacks
            or PublisherEventCallbacks(use_default_callbacks=False), **kwargs)
        comp = getattr(self, '_composition', None)
        return pub if comp is None else comp.publisher(self, pub)

    def __init__(self, name: str, **kwargs: Any) -> None:
        self._closers: list[Callable[[], None]] = []    # run by destroy_node
        self._sampler: Node | None = None               # create_polled_subscription
        composition = COMPOSE.get('composition')
        if composition is not None:
            kwargs.setdefault('cli_args', COMPOSE['cli_args'])
            kwargs.setdefault('use_global_arguments', False)
        # set before rclpy's Node.__init__: its time source subscribes to /clock there,
        # which a composed node then hears in-process from a composed clock master
        self._composition = composition
        super().__init__(name, **kwargs)
        try:
            self.p = declare_params(self, {**BASE_PARAMS, **self.PARAMS},
                                    on_change=lambda names: self.on_parameters(names))
        except ParameterError as err:
            err.node_name = self.get_fully_qualified_name()
            self.destroy_node()
            raise
        self._clock_handle = self.get_clock().handle
        self.sim_time = bool(self.get_parameter('use_sim_time').value)
        # a lockstep graph: every node on sim time but the clock master (``clock: lockstep``)
        self.lockstep = self.sim_time or getattr(self.p, 'clock', None) == 'lockstep'
        if self.lockstep and not self.sim_time:
            # the clock master: its own clock is the simulated time it ticks (set every tick
            # by nodekit.lockstep.ClockMaster), so the whole graph, the master's diagnostics
            # and operating state included, has one time base
            clock: Any = self.get_clock()            # a ROSClock (rclpy 7.1's stubs: Clock)
            clock._set_ros_time_is_active(True)      # noqa: SLF001 (rclpy 7.1)
            clock.set_ros_time_override(RclTime(nanoseconds=0))
        # in lockstep nothing may be lost on a stream: reliable, a few deep
        self.qos_stream = qos.STREAM_LOCKSTEP if self.lockstep else qos.STREAM
        self._statuses: list[tuple[str, StatusFn]] = []
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', qos.DIAGNOSTICS)
        self._diag_timer = self.create_timer(self.DIAGNOSTICS_PERIOD_S, self.publish_diagnostics)
        self._watchdogs: list[Watchdog] = []
        self._watchdog_timer: Timer | None = None
        self._next_deadline, self._checked = 0.0, -1
        self.device_state: OperatingState | None = None
        self.follower = DeviceFollower(())       # the devices it follows (setup_operating_state)
        self._state_pub: Publisher | None = None
        self.ready_announcer: Any = None         # under sim time (nodekit.runtime)
        self._busy = False                       # CRTK is_busy: the actuators are driven
        self._busy_ns: int | None = None
        self._traffic = Traffic()
        self.traffic = self._traffic.counts         # count() adds to it: one dict lookup
        self.reports = ReportThrottle(clock=self.now_s)   # recurring warnings, counted
        self.exit_code: int | None = None
        self.qos_mismatches: list[str] = []
        self._next_audit = 0.0
        self.add_status('traffic', self._traffic.status)
        self.add_status('qos', lambda: (WARN, f'{len(self.qos_mismatches)} incompatible peers', {
            f'mismatch_{i}': m for i, m in enumerate(self.qos_mismatches)}) if
            self.qos_mismatches else (OK, 'every peer compatible', {}))

    # ----------------------------------------------------------------- time
    def now_ns(self) -> int:
        """The node's clock (ROS time: simulated under use_sim_time), in ns."""
        return self._clock_handle.get_now().nanoseconds

    FUTURE_TOLERANCE_S = 1.0

    def stamp_plausible(self, t_ns: int) -> bool:
        """Whether a sample stamped ``t_ns`` can be real: not more than
        ``FUTURE_TOLERANCE_S`` ahead of this node's clock. A loop that refuses samples at or
        before the last one it answered would refuse every later sample after one stamped
        in the far future (found by tools/fuzz_inputs.py): such a sample is refused first."""
        return t_ns - self.now_ns() <= self.FUTURE_TOLERANCE_S * 1e9

    def now_s(self) -> float:
        return self._clock_handle.get_now().nanoseconds * 1e-9

    def stamp_now(self) -> Time:
        return stamp_from_ns(self._clock_handle.get_now().nanoseconds)

    # ----------------------------------------------------------------- life cycle
    def request_exit(self, code: int = 0, why: str = '') -> None:
        """End the node after the current callback (run_node returns ``code``): how a node
        finishes by itself, e.g. when its script is done or the operator pressed q."""
        if self.exit_code is None:
            if why:
                self.get_logger().info(why)
            self.exit_code = code

    def report_recurring(self, key: str, text: str, level: str = 'warning') -> bool:
        """Log a recurring event at most once per 10 s, with the count of the quiet ones.
        Returns whether it was logged."""
        n = self.reports.due(key)
        if n is None:
            return False
        getattr(self.get_logger(), level)(text + ReportThrottle.suffix(n))
        return True

    def on_parameters(self, names: set[str]) -> None:
        """Live parameters (``Param(live=True)``) were set: ``self.p`` holds the new values;
        override to put them into the running core (a parameter the node reads at each use
        needs nothing here). Runs in the executor's thread, between callbacks, so a loop
        never sees half of one call's values."""

    def open_keyboard(self) -> Any:
        """The terminal's keyboard (nodekit.keyboard.KeyReader), its settings restored when
        the node is destroyed."""
        from .keyboard import KeyReader
        kb = KeyReader()
        self.close_with(kb.close)
        return kb

    def close_with(self, close: Callable[[], None]) -> None:
        """Run ``close()`` when the node is destroyed, before its topics and timers go (a
        thread of its own stopped, a device file closed): also where no ``run_node`` calls
        ``on_shutdown``, as in a test that spins the node in its own process."""
        self._closers.append(close)

    def destroy_node(self) -> None:
        for close in self._closers:
            close()
        super().destroy_node()

    def on_shutdown(self) -> None:
        """Called once before the node is destroyed (after SIGINT/SIGTERM); override to
        leave the hardware safe or to close files."""

    # ----------------------------------------------------------------- diagnostics
    def add_status(self, name: str, fn: StatusFn) -> None:
        self._statuses.append((name, fn))

    def _audit_qos(self) -> None:
        """Log each peer newly found with a QoS that does not match ours."""
        found = incompatible_peers(self)
        for m in found:
            if m not in self.qos_mismatches:
                self.get_logger().warning(f'{m}: no messages pass between them')
        self.qos_mismatches = found

    def publish_diagnostics(self) -> None:
        now = self.now_s()
        if now >= self._next_audit:
            self._next_audit = now + self.QOS_AUDIT_PERIOD_S
            self._audit_qos()
        self._diag_pub.publish(diagnostic_array(self.get_fully_qualified_name(),
                                                self._statuses, self.stamp_now()))

    def count(self, name: str) -> None:
        """Count one message on ``name`` (sent or received); reported on /diagnostics."""
        self.traffic[name] = self.traffic.get(name, 0) + 1

    def record_latency(self, stamp: Time, name: str = 'latency') -> None:
        """Record now - ``stamp`` (the header stamp of the source sample a message came
        from) under ``name``: reported as ``<name>_p50_ms`` / ``_p99_ms``."""
        if self.lockstep:
            # under /clock a node's clock moves in steps (the master publishes it slower
            # than it ticks), so now - stamp is not a latency (it came out -5 ms); in
            # lockstep a hop's delay is the design's (nodekit.lockstep), not measured
            return
        self._traffic.latency(name, (self._clock_handle.get_now().nanoseconds
                                     - stamp.sec * _NS - stamp.nanosec) * 1e-9)

    # ----------------------------------------------------------------- loops, inputs
    def create_loop(self, name: str, rate_hz: float, callback: Callable[[], None]) -> RateLoop:
        return RateLoop(self, name, rate_hz, callback)

    def create_triggered_loop(self, name: str, rate_hz: float) -> TriggeredLoop:
        return TriggeredLoop(self, name, rate_hz)

    def create_polled_subscription(self, msg_type: type, topic: str,
                                    qos_profile: Any = None) -> 'PolledSubscription':
        """A subscription this node reads when it wants to, not on every message: its
        executor never wakes for it (it lives on a helper node no executor spins), and
        ``latest()`` takes the newest sample from the middleware's keep-last queue. A
        viewer at 30 Hz then costs 30 takes a second on a 200 Hz topic, not 200."""
        comp = self._composition
        if comp is not None:       # composed: the newest in-process message, if one publishes it
            return PolledSubscription(self, msg_type, self.resolve_topic_name(topic),
                           qos_profile or self.qos_stream, composition=comp)
        if self._sampler is None:
            self._sampler = rclpy.create_node(
                f'{self.get_name()}_sampler', namespace=self.get_namespace(),
                context=self.context, start_parameter_services=False, enable_rosout=False)
            self.close_with(self._sampler.destroy_node)
        return PolledSubscription(self._sampler, msg_type, topic, qos_profile or self.qos_stream)

    def create_hardware_watchdog(self, name: str, timeout_s: float, on_stale: OnStale | str,
                                 action: str) -> Watchdog:
        """A watchdog on an input the hardware clocks (its encoder samples): when it goes
        stale the hardware may have frozen, and a loop run by those samples never runs to
        notice, so the node doubts its followed devices (``doubt_devices``): PAUSED until
        they report a state stamped after the silence began, and what follows this node
        stops with it."""
        return self.create_watchdog(
            name, timeout_s, on_stale, stale_cb=lambda wd: self.doubt_devices(
                self.now_ns(), f'no {wd.name} for {wd.timeout_s:g} s'),
            action=f'{action}; PAUSED until the hardware reports')

    def create_watchdog(self, name: str, timeout_s: float, on_stale: OnStale | str,
                        stale_cb: Callable[[Watchdog], None] | None = None,
                        fresh_cb: Callable[[Watchdog], None] | None = None,
                        action: str | None = None) -> Watchdog:
        """A watchdog on one input, on the node's clock. On a stale transition it logs a
        warning (at most once per 10 s, with the count of the quiet ones: a flapping input
        stays readable), calls ``stale_cb`` and, for ``on_stale=fault``, moves the device to
        FAULT. ``action`` says in the log what the node does then (default: on_stale)."""

        logged = [False]       # was the last stale transition logged (then log the recovery)

        def stale(wd: Watchdog) -> None:
            logged[0] = self.report_recurring(
                f'watchdog {wd.name}',
                f'input {wd.name} silent for more than {wd.timeout_s:g} s: '
                f'{action or wd.on_stale.value}')
            if wd.on_stale is OnStale.FAULT and self.device_state is not None:
                self.fault(f'input {wd.name} timed out')
            if stale_cb:
                stale_cb(wd)

        def fresh(wd: Watchdog) -> None:
            self._checked = -1                  # it has a deadline again: recheck
            if logged[0]:
                self.get_logger().info(f'input {wd.name} is receiving again')
                logged[0] = False
            if fresh_cb:
                fresh_cb(wd)

        wd = Watchdog(name, timeout_s, on_stale, stale, fresh, clock=self.now_s)
        self._watchdogs.append(wd)
        if self._watchdog_timer is None:
            # for a node spun by another executor; run_node cancels it and checks the
            # watchdogs itself after every callback and at their deadlines
            self._watchdog_timer = self.create_timer(0.05, self.check_watchdogs)

        def status() -> tuple[bytes, str, dict[str, Any]]:
            age = wd.age()
            values = {'age_s': 'never' if age == float('inf') else f'{age:.3f}',
                      'timeout_s': wd.timeout_s, 'trips': wd.trips}
            return (WARN, f'stale ({wd.on_stale.value})', values) if wd.stale else (
                OK, 'fresh', values)

        self.add_status(f'input {name}', status)
        return wd

    def check_watchdogs(self, now: float | None = None) -> float:
        """Check every watchdog; returns the seconds (node clock) until the next can trip.

        Cheap when nothing can be due: feeding a watchdog only moves its deadline later, so
        the earliest deadline of the last full check is a lower bound until then."""
        if now is None:
            now = self._clock_handle.get_now().nanoseconds * 1e-9
        if now < self._next_deadline and len(self._watchdogs) == self._checked:
            return self._next_deadline - now
        nxt = float('inf')
        for wd in self._watchdogs:
            wd.check()
            d = wd.deadline()
            if d < nxt:
                nxt = d
        self._next_deadline, self._checked = nxt, len(self._watchdogs)
        return max(nxt - now, 0.0) if nxt != float('inf') else MAX_WAIT_S

    def take_over_watchdogs(self) -> None:
        """The spin loop checks the watchdogs: no timer wake-ups for them."""
        if self._watchdog_timer is not None:
            self.destroy_timer(self._watchdog_timer)
            self._watchdog_timer = None

    # ----------------------------------------------------------------- device state
    def setup_operating_state(self, initial: str,
                              on_change: Callable[[str, str], None] | None = None,
                              devices: Sequence[str] = (),
                              heartbeat_s: float = HEARTBEAT_S) -> None:
        """CRTK device state: ``~/state_command`` in (StringStamped), ``~/operating_state``
        out (latched, on change plus a heartbeat every ``heartbeat_s``: 1 s, a mock device's
        faster, nodekit.safety.follower.device_heartbeat_s), both under the node's own name: the
        device nodes of a graph share its namespace, and each has a state of its own (e.g.
        /esd/servo_drive/operating_state). ``on_change(old, new)`` is where the node makes
        the state act (brakes, valves, drives); it runs before the new state is published.

        ``devices``: the device nodes of this namespace it commands (the mock or real
        hardware, the drive below a controller): it is PAUSED while one of them reports
        anything but ENABLED and resumes when they all do again
        (nodekit.safety.follower.DeviceFollower)."""
        state = self.device_state = OperatingState(initial)
        self._state_change_cb = on_change
        self._state_pub = self.create_publisher(OperatingStateMsg, '~/operating_state',
                                                qos.STATE)
        self.create_subscription(StringStamped, '~/state_command', self._on_state_command,
                                 qos.COMMAND)
        self.create_timer(heartbeat_s, self.publish_operating_state)
        self.add_status('operating state', lambda: (
            ERROR if state.state == FAULT else OK, state.state, {'reason': state.reason}))
        self.follower = DeviceFollower(devices)
        for n in devices:
            self.create_subscription(OperatingStateMsg, f'{n}/operating_state',
                                     lambda m, n=n: self._on_device_state(
                                         n, m.state, stamp_ns(m.header.stamp)), qos.STATE)
        self.publish_operating_state()

    def pause_after_gap(self, t_ns: int, last_ns: int | None) -> bool:
        """Pause when this node's own cycles stopped for longer than ``RESYNC_GAP_S``
        (nodekit.safety.follower) before the sample stamped ``t_ns`` (the last one
        answered: ``last_ns``): the process hung or was starved while the hardware's
        watchdog went on, so the hardware may have quick-stopped without this node having
        heard it yet. PAUSED until every device it has heard from reports again, stamped at
        or after ``t_ns`` (``doubt_devices``); returns whether it was such a gap."""
        why = DeviceFollower.gap(t_ns, last_ns)
        if why:
            self.doubt_devices(t_ns, why)
        return bool(why)

    def doubt_devices(self, since_ns: int, why: str) -> None:
        """Count the followed devices heard from so far as UNKNOWN (this node PAUSED) until
        each reports a state stamped at or after ``since_ns`` (device time)."""
        if self.follower.doubt(since_ns, why):
            self._follow()

    def _on_device_state(self, name: str, state: str, t_ns: int = 0) -> None:
        if self.follower.heard_state(name, state, t_ns):
            self._follow()

    def _follow(self) -> None:
        state = self._state()
        old = state.state
        self.follower.apply(state)
        self._state_changed(old)

    def _on_state_command(self, msg: StringStamped) -> None:
        state = self._state()
        old = state.state
        ok, why = state.command(msg.string)
        if not ok:
            self.get_logger().warning(f'state command refused: {why}')
        self._state_changed(old)

    def fault(self, reason: str) -> None:
        state = self._state()
        old = state.state
        if state.fault(reason):
            self.get_logger().error(f'FAULT: {reason}')
        self._state_changed(old)

    def _state_changed(self, old: str) -> None:
        state = self._state()
        new = state.state
        if new != old:
            self.get_logger().info(f'operating state {old} -> {new} ({state.reason})')
            if self._state_change_cb:
                self._state_change_cb(old, new)
        self.publish_operating_state()

    def set_busy(self, busy: bool, t_ns: int) -> None:
        """CRTK ``is_busy``: whether commands drive the actuators now (False: held by the
        device itself). A change is published at once, stamped with the device cycle
        ``t_ns`` it happened at: the instant a tool can measure the time to safe from."""
        if busy != self._busy:
            self._busy, self._busy_ns = busy, t_ns
            self.publish_operating_state()

    def publish_operating_state(self) -> None:
        state = self._state()
        msg = OperatingStateMsg(state=state.state, reason=state.reason, is_homed=True,
                                is_busy=self._busy)
        # a change of is_busy carries the cycle it happened at; the heartbeat the time now
        t = self._busy_ns if self._busy_ns is not None else self.now_ns()
        msg.header.stamp = stamp_from_ns(t)
        self._busy_ns = None
        assert self._state_pub is not None      # created with the state
        self._state_pub.publish(msg)

    def _state(self) -> OperatingState:
        """The CRTK state (a device node: ``setup_operating_state`` first)."""
        if self.device_state is None:
            raise RuntimeError(f'{self.get_name()}: setup_operating_state() was not called')
        return self.device_state
