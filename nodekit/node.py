"""The thin ROS shell every node of the project is built on.

``LabNode`` wires the pure pieces of nodekit to rclpy:
- ``PARAMS`` (a ``{name: Param}`` table) declared and checked at construction -> ``self.p``;
- fixed-rate loops with period statistics, reported on ``/diagnostics``;
- input watchdogs, reported on ``/diagnostics`` and calling the node's safe behaviour;
- for device nodes, the CRTK ``operating_state`` / ``state_command`` pair.
``run_node`` is the ``main()`` of every executable: it turns a ParameterError into a message
and exit code 2, and SIGINT/SIGTERM into a clean exit 0 without traceback.
"""
from __future__ import annotations

import os
import sys
import time
from typing import Any, Callable, Sequence

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from lab_robots_msgs.msg import OperatingState as OperatingStateMsg
from lab_robots_msgs.msg import StringStamped
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from . import qos
from .operating_state import FAULT, OperatingState
from .params import ParameterError, ParamSpec, declare_params
from .lifeline import bind_to_launcher
from .period_stats import PeriodStats, SampleWindow
from .report_throttle import ReportThrottle
from .stamps import stamp_to_s
from .watchdog import OnStale, Watchdog

OK, WARN, ERROR, STALE = (DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR,
                          DiagnosticStatus.STALE)
StatusFn = Callable[[], tuple[bytes, str, dict[str, Any]]]

EXIT_BAD_PARAMETER = 2


class RateLoop:
    """A timer at a fixed rate whose period statistics go to /diagnostics."""

    def __init__(self, node: 'LabNode', name: str, rate_hz: float,
                 callback: Callable[[], None]) -> None:
        self.name, self.rate_hz, self._cb = name, rate_hz, callback
        self.stats = PeriodStats(1.0 / rate_hz)
        self._clock = time.perf_counter
        self.timer = node.create_timer(1.0 / rate_hz, self._tick)
        node.add_status(f'loop {name}', self._status)

    def _tick(self) -> None:
        t0 = self._clock()
        self._cb()
        self.stats.tick(t0, self._clock() - t0)

    def _status(self) -> tuple[bytes, str, dict[str, Any]]:
        s = self.stats.summary()
        level = OK if s.late <= 0.01 * max(s.count, 1) else WARN
        return level, f'{s.rate_hz:.1f} Hz (nominal {self.rate_hz:g})', {
            'rate_hz': f'{s.rate_hz:.2f}', 'period_p50_ms': f'{1e3 * s.p50_s:.3f}',
            'period_p99_ms': f'{1e3 * s.p99_s:.3f}', 'period_max_ms': f'{1e3 * s.max_s:.3f}',
            'overruns': s.overruns, 'late_ticks': s.late, 'ticks': s.count}


class LabNode(Node):
    """Base class of every node: parameters, diagnostics, loops, watchdogs, device state."""

    PARAMS: ParamSpec = {}
    DIAGNOSTICS_PERIOD_S = 1.0

    def __init__(self, name: str, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        try:
            self.p = declare_params(self, self.PARAMS)
        except ParameterError as err:
            err.node_name = self.get_fully_qualified_name()
            self.destroy_node()
            raise
        self._statuses: list[tuple[str, StatusFn]] = []
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', qos.DIAGNOSTICS)
        self._diag_timer = self.create_timer(self.DIAGNOSTICS_PERIOD_S, self.publish_diagnostics)
        self._watchdogs: list[Watchdog] = []
        self.device_state: OperatingState | None = None
        self._state_pub = None
        self.traffic: dict[str, int] = {}
        self._latency = SampleWindow()
        self.reports = ReportThrottle()          # recurring warnings: once per 10 s, counted
        self.exit_code: int | None = None
        self.add_status('traffic', self._traffic_status)

    def request_exit(self, code: int = 0, why: str = '') -> None:
        """End the node after the current callback (run_node returns ``code``): how a node
        finishes by itself, e.g. when its script is done or the operator pressed q."""
        if self.exit_code is None:
            if why:
                self.get_logger().info(why)
            self.exit_code = code

    def report(self, key: str, text: str, level: str = 'warning') -> bool:
        """Log a recurring event at most once per 10 s, with the count of the quiet ones.
        Returns whether it was logged."""
        n = self.reports.due(key)
        if n is None:
            return False
        getattr(self.get_logger(), level)(text + ReportThrottle.suffix(n))
        return True

    def on_shutdown(self) -> None:
        """Called once before the node is destroyed (after SIGINT/SIGTERM); override to
        leave the hardware safe or to close files."""

    # ----------------------------------------------------------------- diagnostics
    def add_status(self, name: str, fn: StatusFn) -> None:
        self._statuses.append((name, fn))

    def publish_diagnostics(self) -> None:
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        for name, fn in self._statuses:
            level, message, values = fn()
            arr.status.append(DiagnosticStatus(
                level=level, name=f'{self.get_fully_qualified_name()}: {name}',
                message=message, hardware_id=self.get_fully_qualified_name(),
                values=[KeyValue(key=k, value=str(v)) for k, v in values.items()]))
        self._diag_pub.publish(arr)

    def count(self, name: str) -> None:
        """Count one message on ``name`` (sent or received); reported on /diagnostics."""
        self.traffic[name] = self.traffic.get(name, 0) + 1

    def record_latency(self, stamp: Any) -> None:
        """Record now - ``stamp`` (a builtin_interfaces/Time from the source sample)."""
        self._latency.add(self.get_clock().now().nanoseconds * 1e-9 - stamp_to_s(stamp))

    def _traffic_status(self) -> tuple[bytes, str, dict[str, Any]]:
        values: dict[str, Any] = dict(self.traffic)
        pct = self._latency.percentiles([50.0, 99.0])
        if pct is not None:
            values.update(latency_samples=self._latency.count,
                          latency_p50_ms=f'{1e3 * pct[0]:.3f}',
                          latency_p99_ms=f'{1e3 * pct[1]:.3f}')
        return OK, f'{sum(self.traffic.values())} messages', values

    # ----------------------------------------------------------------- loops, inputs
    def create_loop(self, name: str, rate_hz: float, callback: Callable[[], None]) -> RateLoop:
        return RateLoop(self, name, rate_hz, callback)

    def create_watchdog(self, name: str, timeout_s: float, on_stale: OnStale | str,
                        stale_cb: Callable[[Watchdog], None] | None = None,
                        fresh_cb: Callable[[Watchdog], None] | None = None,
                        action: str | None = None) -> Watchdog:
        """A watchdog on one input. On a stale transition it logs a warning (at most once
        per 10 s, with the count of the quiet ones: a flapping input stays readable), calls
        ``stale_cb`` and, for ``on_stale=fault``, moves the device to FAULT. ``action`` says
        in the log what the node does then (default: the on_stale value)."""

        logged = [False]       # was the last stale transition logged (then log the recovery)

        def stale(wd: Watchdog) -> None:
            logged[0] = self.report(
                f'watchdog {wd.name}',
                f'input {wd.name} silent for more than {wd.timeout_s:g} s: '
                f'{action or wd.on_stale.value}')
            if wd.on_stale is OnStale.FAULT and self.device_state is not None:
                self.fault(f'input {wd.name} timed out')
            if stale_cb:
                stale_cb(wd)

        def fresh(wd: Watchdog) -> None:
            if logged[0]:
                self.get_logger().info(f'input {wd.name} is receiving again')
                logged[0] = False
            if fresh_cb:
                fresh_cb(wd)

        wd = Watchdog(name, timeout_s, on_stale, stale, fresh)
        self._watchdogs.append(wd)
        if len(self._watchdogs) == 1:      # one 20 Hz check for all (a wake-up costs ~0.5 ms)
            self.create_timer(0.05, self.check_watchdogs)

        def status() -> tuple[bytes, str, dict[str, Any]]:
            age = wd.age()
            values = {'age_s': 'never' if age == float('inf') else f'{age:.3f}',
                      'timeout_s': wd.timeout_s, 'trips': wd.trips}
            return (WARN, f'stale ({wd.on_stale.value})', values) if wd.stale else (
                OK, 'fresh', values)

        self.add_status(f'input {name}', status)
        return wd

    def check_watchdogs(self) -> None:
        for wd in self._watchdogs:
            wd.check()

    # ----------------------------------------------------------------- device state
    def setup_operating_state(self, initial: str,
                              on_change: Callable[[str, str], None] | None = None) -> None:
        """CRTK device state: ``state_command`` in (StringStamped), ``operating_state`` out
        (latched). ``on_change(old, new)`` lets the node hold its actuators."""
        self.device_state = OperatingState(initial)
        self._state_change_cb = on_change
        self._state_pub = self.create_publisher(OperatingStateMsg, 'operating_state', qos.STATE)
        self.create_subscription(StringStamped, 'state_command', self._on_state_command,
                                 qos.STATE)
        self.create_timer(1.0, self.publish_operating_state)
        self.add_status('operating state', lambda: (
            ERROR if self.device_state.state == FAULT else OK, self.device_state.state,
            {'reason': self.device_state.reason}))
        self.publish_operating_state()

    def _on_state_command(self, msg: StringStamped) -> None:
        old = self.device_state.state
        ok, why = self.device_state.command(msg.string)
        if not ok:
            self.get_logger().warning(f'state command refused: {why}')
        self._state_changed(old)

    def fault(self, reason: str) -> None:
        old = self.device_state.state
        if self.device_state.fault(reason):
            self.get_logger().error(f'FAULT: {reason}')
        self._state_changed(old)

    def _state_changed(self, old: str) -> None:
        new = self.device_state.state
        if new != old:
            self.get_logger().info(f'operating state {old} -> {new} ({self.device_state.reason})')
            if self._state_change_cb:
                self._state_change_cb(old, new)
        self.publish_operating_state()

    def publish_operating_state(self) -> None:
        msg = OperatingStateMsg(state=self.device_state.state, reason=self.device_state.reason,
                                is_homed=True, is_busy=False)
        msg.header.stamp = self.get_clock().now().to_msg()
        self._state_pub.publish(msg)


def executor_kind() -> str:
    """``LAB_EXECUTOR``, or ``lean`` when it is not set."""
    return os.environ.get('LAB_EXECUTOR', 'lean')


def make_executor() -> Any:
    """The executor every node spins on, chosen by ``LAB_EXECUTOR``: ``lean`` (default,
    nodekit.lean_executor), ``single`` (rclpy's SingleThreadedExecutor) or ``events``
    (rclpy's experimental EventsExecutor, which busy-spins in rclpy 7.1.6: see README)."""
    kind = executor_kind()
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    if kind == 'single':
        return SingleThreadedExecutor()
    from .lean_executor import LeanExecutor
    return LeanExecutor()


def run_node(node_cls: Callable[..., Node], args: Sequence[str] | None = None) -> None:
    """``main()`` of an executable: build the node, spin it, exit cleanly on SIGINT/SIGTERM.

    Exit codes: 0 after a signal or a normal end, 2 for an invalid parameter (the message on
    stderr names parameter, value and allowed range), 1 for any other error, or the code
    the node asked for (``LabNode.request_exit``). A node started by the launcher ends with
    it, however the launcher ends (nodekit.lifeline).
    """
    bind_to_launcher()
    rclpy.init(args=list(sys.argv if args is None else args))
    node = None
    code = 0
    try:
        node = node_cls()
        executor = make_executor()
        executor.add_node(node)
        while rclpy.ok() and getattr(node, 'exit_code', None) is None:
            executor.spin_once(timeout_sec=0.5)
        code = getattr(node, 'exit_code', None) or 0
    except ParameterError as err:
        name = getattr(err, 'node_name', getattr(node_cls, '__name__', 'node'))
        print(f'[{name}] {err}', file=sys.stderr, flush=True)
        code = EXIT_BAD_PARAMETER
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (RCLError, RuntimeError):
        # SIGINT/SIGTERM: rclpy's handler shuts the context down under the executor, and a
        # callback already running then fails to publish. That is the shutdown, not a crash;
        # the same errors while the context is valid are real and propagate.
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            try:
                node.on_shutdown()
            finally:
                node.destroy_node()
        rclpy.try_shutdown()
    sys.exit(code)
