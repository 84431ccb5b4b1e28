"""A lean single-threaded executor: rclpy's wait loop without its per-wake-up rebuilding.

rclpy's SingleThreadedExecutor rebuilds everything on every wake-up: it collects the
nodes' entities through callback-group filters, enters a context manager per handle,
builds a new wait set, and wraps each ready callback in a Task and a coroutine. On this
project's machines that costs about 0.5 ms per wake-up, most of a 500 Hz node's time
(profiled with py-spy: ~70 % of master_console's active samples were in
Executor._wait_for_ready_callbacks). This executor keeps the handles and the wait set
while the nodes' set of entities stays the same (rebuilt when it changes), and calls the
callbacks directly, in the same order rclpy does (waitables, timers, subscriptions,
guard conditions, clients, services).

Scope: plain (non-async) callbacks and the tasks of ``create_task``, one thread, all
callback groups treated alike: what every node of this project uses. It relies on rclpy
7.1 internals (handles, WaitSet, Subscription.CallbackType), which requirements.txt pins;
test_lean_executor checks it.
"""
from __future__ import annotations

import inspect
import itertools
import time
from typing import Any

from rclpy.executors import Executor, ExternalShutdownException, ShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription
from rclpy.utilities import timeout_sec_to_nsec


_KINDS = ('_subscriptions', '_timers', '_services', '_clients', '_guards', '_Node__waitables')


class LeanExecutor(Executor):
    # services and clients (parameter requests, mostly: ~7 services a node) are in the wait
    # set of one spin per SLOW_PERIOD_S only: each entity in a wait set costs every spin
    # (~1.7 us in rcl_wait alone, more to add), and a 200 Hz process of nine nodes spins
    # ~600 times a second; a request is still answered within SLOW_PERIOD_S
    SLOW_PERIOD_S = 0.02

    def __init__(self, *, context: Any = None) -> None:
        super().__init__(context=context)
        self._key: tuple | None = None
        self._wait_set: Any = None
        self._fast_set: Any = None
        self._next_slow = 0.0

    # ------------------------------------------------------------------ entities
    @staticmethod
    def _lists(nodes: list) -> list[list]:
        """The nodes' own lists of entities (rclpy 7.1 keeps them as lists it appends to
        and removes from; its properties are generators, ~10x slower to walk), by kind:
        subscriptions, timers, services, clients, guards, waitables of each node."""
        return [getattr(n, attr) for attr in _KINDS for n in nodes]

    @staticmethod
    def _entities(lists: list[list], n_nodes: int) -> tuple[list, ...]:
        """(subscriptions, timers, services, clients, guards, waitables) of the nodes."""
        return tuple([e for lst in lists[k * n_nodes:(k + 1) * n_nodes] for e in lst]
                     for k in range(len(_KINDS)))

    def _rebuild(self, entities: tuple[list, ...]) -> None:
        (self._subs, self._timers, self._services, self._clients, guards,
         self._waitables) = entities
        self._guards = guards + [self._guard, self._sigint_gc]
        n_events = 0
        n_subs, n_guards, n_timers = len(self._subs), len(self._guards), len(self._timers)
        n_clients, n_services = len(self._clients), len(self._services)
        for w in self._waitables:
            e = w.get_num_entities()
            n_subs += e.num_subscriptions
            n_guards += e.num_guard_conditions
            n_timers += e.num_timers
            n_clients += e.num_clients
            n_services += e.num_services
            n_events += e.num_events
        self._wait_set = _rclpy.WaitSet(n_subs, n_guards, n_timers, n_clients, n_services,
                                        n_events, self._context.handle)
        self._fast_set = _rclpy.WaitSet(n_subs, n_guards, n_timers, n_clients - len(
            self._clients), n_services - len(self._services), n_events, self._context.handle)
        self._with_info = {id(s): s._callback_type is Subscription.CallbackType.WithMessageInfo
                           for s in self._subs}

    # ------------------------------------------------------------------ spinning
    def spin(self) -> None:
        while self._context.ok() and not self._is_shutdown:
            self.spin_once()

    def _run_tasks(self) -> bool:
        """The tasks handed over with ``create_task`` (from another thread, e.g. a serial
        reader, or a future's done callback), oldest first, as rclpy's executor runs them;
        an unfinished coroutine is resumed on a later spin. Whether any ran."""
        with self._tasks_lock:
            tasks = [t for t, _, _ in self._tasks]
        if not tasks:
            return False
        for task in tasks:
            if not task.executing() and not task.done():
                task()
        with self._tasks_lock:
            self._tasks = [e for e in self._tasks if not (e[0].done() or e[0].cancelled())]
        return True

    def spin_once(self, timeout_sec: float | None = None) -> None:
        if self._run_tasks():
            timeout_sec = 0.0          # then look at what is ready, without waiting
        nodes = self.get_nodes()
        lists = self._lists(nodes)
        key = tuple(map(id, itertools.chain.from_iterable(lists))) + tuple(map(len, lists))
        if key != self._key:
            self._rebuild(self._entities(lists, len(nodes)))
            self._key = key
        now = time.monotonic()
        slow = now >= self._next_slow
        if slow:
            self._next_slow = now + self.SLOW_PERIOD_S
            ws = self._wait_set
        else:                          # wait no longer than the next look at the services
            ws = self._fast_set
            left = self._next_slow - now
            if timeout_sec is None or timeout_sec < 0 or timeout_sec > left:
                timeout_sec = left
        ws.clear_entities()
        for s in self._subs:
            ws.add_subscription(s.handle)
        for t in self._timers:
            ws.add_timer(t.handle)
        for g in self._guards:
            ws.add_guard_condition(g.handle)
        for w in self._waitables:
            w.add_to_wait_set(ws)
        if slow:
            for c in self._clients:
                ws.add_client(c.handle)
            for s in self._services:
                ws.add_service(s.handle)
        ws.wait(timeout_sec_to_nsec(timeout_sec))
        if self._is_shutdown:
            raise ShutdownException()
        if not self._context.ok():
            raise ExternalShutdownException()
        self._dispatch(ws, slow)

    def _dispatch(self, ws: Any, slow: bool = True) -> None:
        for w in self._waitables:
            if w.is_ready(ws):
                _run(w.execute(w.take_data()))
        ready = ws.get_ready_entities('timer')
        for t in self._timers:
            h = t.handle
            if h.pointer in ready and h.is_timer_ready():
                h.call_timer()
                t.callback()
        ready = ws.get_ready_entities('subscription')
        for s in self._subs:
            if s.handle.pointer in ready:
                got = s.handle.take_message(s.msg_type, s.raw)
                if got is not None:
                    if self._with_info[id(s)]:
                        s.callback(*got)
                    else:
                        s.callback(got[0])
        ready = ws.get_ready_entities('guard_condition')
        for g in self._guards:
            if g.handle.pointer in ready and g.callback is not None:
                g._executor_triggered = False
                g.callback()
        if not slow:
            return
        ready = ws.get_ready_entities('client')
        for c in self._clients:
            if c.handle.pointer in ready:
                header, response = c.handle.take_response(c.srv_type.Response)
                if header is not None:
                    try:
                        future = c.get_pending_request(header.request_id.sequence_number)
                    except KeyError:
                        continue
                    future._set_executor(self)
                    future.set_result(response)
        ready = ws.get_ready_entities('service')
        for s in self._services:
            if s.handle.pointer in ready:
                request, header = s.handle.service_take_request(s.srv_type.Request)
                if header is not None:
                    s.send_response(s.callback(request, s.srv_type.Response()), header)


def _run(coro: Any) -> None:
    """Run a waitable's execute() coroutine (they do not await anything) to completion."""
    if not inspect.iscoroutine(coro):
        return
    try:
        while True:
            coro.send(None)
    except StopIteration:
        pass
