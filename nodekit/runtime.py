"""The runtime of a process of LabNodes: its executor, its spin loop and its ``main()``.

``run_node(cls)`` is the ``main()`` of every node's executable and ``run_nodes`` that of a
container (nodekit.container): one body for both. It builds the nodes, applies their
real-time settings, announces readiness under sim time (nodekit.lockstep.ReadyAnnouncer),
spins them on rclpy's EventsExecutor with finite waits (the cheapest executor here:
bench/bench_node_cost.py; a process holding a lockstep clock master takes the lean one),
checks the watchdogs after every callback and at their deadlines, turns a ParameterError
into a message and exit code 2, and SIGINT/SIGTERM into a clean exit 0 without traceback;
``on_shutdown`` runs while each node can still publish (to leave its hardware safe). A
process started by the launcher ends with it, however the launcher ends (nodekit.lifeline).
"""
from __future__ import annotations

import gc
import os
import signal
import sys
from typing import Any, Callable, Iterable, Sequence

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from .lifeline import bind_to_launcher, bound_shutdown
from .lockstep import ReadyAnnouncer
from .node import MAX_WAIT_S, LabNode
from .params import ParameterError
from .realtime import apply_realtime
from .transport import close_by_default

EXIT_BAD_PARAMETER = 2


def executor_kind(default: str = 'events') -> str:
    """``LAB_EXECUTOR``, or ``default`` when it is not set."""
    return os.environ.get('LAB_EXECUTOR', default)


def make_executor(default: str = 'events', *, from_env: bool = True) -> Any:
    """The executor every node spins on, chosen by ``LAB_EXECUTOR`` (else ``default``; only
    ``default`` when not ``from_env``: a process that needs that one): ``events`` (rclpy's
    EventsExecutor, always spun with a finite timeout, since an infinite wait busy-spins in
    these wheels), ``lean`` (nodekit.lean_executor) or ``single`` (rclpy's
    SingleThreadedExecutor). bench/bench_node_cost.py measures them side by side."""
    kind = executor_kind(default) if from_env else default
    if kind == 'single':
        return SingleThreadedExecutor()
    if kind == 'lean':
        from .lean_executor import LeanExecutor
        return LeanExecutor()
    if kind != 'events':
        raise ValueError(f"LAB_EXECUTOR={kind!r}: expected 'events', 'lean' or 'single'")
    from rclpy.experimental import EventsExecutor
    return EventsExecutor()


def spin_all(nodes: Sequence[LabNode], executor: Any) -> int | None:
    """Spin the nodes of one process until the context shuts down or one asks to exit: one
    callback at a time, the watchdogs checked after each and woken for at their
    deadlines."""
    for n in nodes:
        n.take_over_watchdogs()
    wall = not any(n.sim_time for n in nodes)
    if len(nodes) == 1:                         # the common case, without the loops
        node = nodes[0]
        while rclpy.ok() and node.exit_code is None:
            nxt = node.check_watchdogs()
            # a deadline on the wall clock can be waited for; a simulated one comes with /clock
            executor.spin_once(timeout_sec=max(min(nxt, MAX_WAIT_S) if wall else MAX_WAIT_S,
                                               1e-4))
        return node.exit_code
    watched = [n for n in nodes if n._watchdogs]      # noqa: SLF001
    clock = nodes[0]._clock_handle                    # noqa: SLF001 (one clock per process)
    while rclpy.ok():
        for n in nodes:
            if n.exit_code is not None:
                return n.exit_code
        now = clock.get_now().nanoseconds * 1e-9
        nxt = MAX_WAIT_S
        for n in watched:
            d = n.check_watchdogs(now)
            if d < nxt:
                nxt = d
        executor.spin_once(timeout_sec=max(nxt if wall else MAX_WAIT_S, 1e-4))
    return None


def default_executor(nodes: Sequence[LabNode]) -> Any:
    """The executor of a process of ``nodes``: ``LAB_EXECUTOR`` (events unless set), but the
    lean one in a process that holds a lockstep clock master: rclpy 7.1.6's EventsExecutor
    fires ROS-time timers wrongly when /clock moves inside a callback (the nodes' 1 Hz
    diagnostics came ~35 times a simulated second, then stopped, and the teleop's
    heartbeat watchdogs with them)."""
    master = any(n.lockstep and not n.sim_time for n in nodes)
    return make_executor('lean' if master else 'events', from_env=not master)


def run_nodes(build: Callable[[], Iterable[LabNode]], args: Sequence[str],
              executor_for: Callable[[Sequence[LabNode]], Any] = default_executor,
              name: str = 'container') -> None:
    """Build the process's nodes (``build``, which may yield them one by one: those built
    before one failed are shut down too), spin them until a signal, the context's end or
    a node's ``request_exit``; exit with 0, 2 for an invalid parameter (the message on
    stderr names parameter, value and allowed range), 1 for any other error, or the code a
    node asked for. ``name`` says who refused a parameter when the error does not."""
    bind_to_launcher()
    close_by_default()
    stop: list[int] = []
    nodes: list[LabNode] = []

    def on_signal(signum: int, _frame: object) -> None:
        stop.append(signum)
        bound_shutdown()
        for n in nodes:
            if getattr(n, 'exit_code', None) is None:
                n.exit_code = 0

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    rclpy.init(args=list(args), signal_handler_options=SignalHandlerOptions.NO)
    code = 0
    try:
        for n in build():
            nodes.append(n)
        for n in nodes:
            apply_realtime(n)
            if n.sim_time:
                n.ready_announcer = ReadyAnnouncer(n)
        executor = executor_for(nodes)
        for n in nodes:
            executor.add_node(n)
        gc.collect()
        gc.freeze()            # start-up objects out of the collector's way
        if stop:
            for n in nodes:
                n.exit_code = 0
        code = spin_all(nodes, executor) or 0
    except ParameterError as err:
        print(f'[{err.node_name or name}] {err}', file=sys.stderr, flush=True)
        code = EXIT_BAD_PARAMETER
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (RCLError, RuntimeError):
        # the context shut down under a callback already running (it then fails to
        # publish): the shutdown, not a crash; the same errors while it is valid propagate
        if rclpy.ok():
            raise
    finally:
        for n in nodes:
            try:
                n.on_shutdown()
            finally:
                n.destroy_node()
        rclpy.try_shutdown()
    sys.exit(code)


def run_node(node_cls: Callable[[], LabNode], args: Sequence[str] | None = None) -> None:
    """``main()`` of a node's executable: ``node_cls()`` alone in its process."""
    run_nodes(lambda: [node_cls()], sys.argv if args is None else args,
              lambda nodes: make_executor(), getattr(node_cls, '__name__', 'node'))
