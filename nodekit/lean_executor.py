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
from typing import Any

from rclpy.executors import Executor, ExternalShutdownException, ShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription
from rclpy.utilities import timeout_sec_to_nsec


class LeanExecutor(Executor):
    def __init__(self, *, context: Any = None) -> None:
        super().__init__(context=context)
        self._key: tuple | None = None
        self._wait_set = None

    # ------------------------------------------------------------------ entities
    @staticmethod
    def _entities(nodes: list) -> tuple[list, ...]:
        """(subscriptions, timers, services, clients, guards, waitables) of the nodes."""
        return tuple([e for n in nodes for e in getattr(n, kind)] for kind in
                     ('subscriptions', 'timers', 'services', 'clients', 'guards', 'waitables'))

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
        entities = self._entities(self.get_nodes())
        key = tuple(map(len, entities)) + tuple(id(e) for group in entities for e in group)
        if key != self._key:
            self._rebuild(entities)
            self._key = key
        ws = self._wait_set
        ws.clear_entities()
        for s in self._subs:
            ws.add_subscription(s.handle)
        for c in self._clients:
            ws.add_client(c.handle)
        for s in self._services:
            ws.add_service(s.handle)
        for t in self._timers:
            ws.add_timer(t.handle)
        for g in self._guards:
            ws.add_guard_condition(g.handle)
        for w in self._waitables:
            w.add_to_wait_set(ws)
        ws.wait(timeout_sec_to_nsec(timeout_sec))
        if self._is_shutdown:
            raise ShutdownException()
        if not self._context.ok():
            raise ExternalShutdownException()
        self._dispatch(ws)

    def _dispatch(self, ws) -> None:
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
