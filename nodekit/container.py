"""Nodes composed in one process, delivering to each other without DDS.

As rclcpp's intra-process communication does: each node keeps its own name, parameters and
topics, but a message one of them publishes on a topic another one subscribes to is handed
to that subscriber's callback directly, in the publish call, without serialization or a
wake-up (a DDS hop costs ~0.3 ms of CPU here: bench/bench_node_cost.py). A topic is still
published on DDS whenever a subscriber outside the process listens (a recorder, a viewer,
another node), so the graph looks the same from outside. Within the process the delivery is
synchronous and in a fixed order, so it adds nothing nondeterministic to a lockstep graph.

The contract for a composed node: a message handed to a subscriber is the publisher's object
itself; a publisher never changes a message after publishing it in place (the nodes
reassign fields or build new messages), and a subscriber keeps values, not the message.

    python -m nodekit.container '<json: [{"module": ..., "args": [ros args]}, ...]>'

(the launcher builds that line from a NodeSpec with ``members``). A node's exit request, a
signal, or the launcher's end ends the process; an exception in any node ends it too (the
launcher reports the container and its nodes).
"""
from __future__ import annotations

import collections
import importlib
import inspect
import json
import sys
import threading
import time
from typing import Any, Callable, Iterator, Sequence

from rclpy.qos import DurabilityPolicy

from . import node as nodekit_node
from .runtime import default_executor, run_nodes


class IntraPublisher:
    """A publisher whose in-process subscribers are called directly; DDS only when someone
    outside the process subscribes."""

    def __init__(self, pub: Any, routes: list[Callable[[Any], None]],
                 comp: 'Composition | None' = None) -> None:
        self._pub, self._routes, self._comp = pub, routes, comp
        self.topic_name = pub.topic_name
        self.qos_profile = pub.qos_profile
        self.msg_type = pub.msg_type
        self.handle = pub.handle
        # a latched topic is always written: a late joiner must find the last value; its
        # in-process subscribers routed later get it too (Composition.finalize)
        self._always = pub.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
        self.last: Any = None
        self._next_query, self._listeners = 0.0, 0

    def publish(self, msg: Any) -> None:
        obj = msg
        if isinstance(msg, (bytes, bytearray, memoryview)) and (self._routes or self._always):
            # serialized (a bag player's CDR): the members get the message, as DDS hands it
            from rclpy.serialization import deserialize_message
            obj = deserialize_message(bytes(msg), self.msg_type)
        if self._always:
            self.last = obj
        comp = self._comp
        if comp is not None:
            comp.messages += 1
            comp.deliveries += len(self._routes)
        if comp is not None and comp.executor is not None and \
                threading.get_ident() != comp.owner:
            comp.post(self._routes, obj)          # a thread of a member's own: as DDS would
        else:
            for cb in self._routes:
                cb(obj)
        if self._always or self._outside():
            self._pub.publish(msg)

    def _outside(self) -> bool:
        """Whether a subscriber outside the process listens, asked of the middleware at
        most every 0.2 s (a new one hears from then on; the query costs ~20 us)."""
        now = time.monotonic()
        if now >= self._next_query:
            self._next_query = now + 0.2
            self._listeners = self._pub.get_subscription_count()
        return self._listeners > 0

    def get_subscription_count(self) -> int:
        return len(self._routes) + self._pub.get_subscription_count()

    def destroy(self) -> None:
        self._pub.destroy()


class Composition:
    """The routing table of one process's nodes, filled while they are constructed."""

    def __init__(self) -> None:
        self.routes: dict[str, list[Callable[[Any], None]]] = {}
        self.published: set[str] = set()
        self.publisher_counts: dict[str, int] = {}
        self._warned: set[str] = set()
        self.deferred: list[tuple[Any, tuple, dict]] = []    # (node, args, kwargs)
        self.latched: dict[str, list[IntraPublisher]] = {}
        self.finalized = False
        self.clock_master: Any = None                # a lockstep master among the members
        self.after_tick: list[Callable[[int], None]] = []   # run after each of its ticks
        self._serializer: Callable[[Any], bytes] | None = None
        # a member's own thread (a real-time hardware loop) does not call the others'
        # callbacks: its messages wait here for the executor's thread (post, _deliver)
        self.owner: int | None = None
        self.executor: Any = None
        self._posted: collections.deque = collections.deque()
        self._scheduled = False
        # what the members published, and to how many in-process subscribers (the clock
        # master reports both per tick: bench/bench_tick_floor.py)
        self.messages = self.deliveries = 0

    def publisher(self, node: Any, pub: Any) -> IntraPublisher:
        topic = pub.topic_name
        self.published.add(topic)
        self.publisher_counts[topic] = self.publisher_counts.get(topic, 0) + 1
        intra = IntraPublisher(pub, self.routes.setdefault(topic, []), self)
        if intra._always:
            self.latched.setdefault(topic, []).append(intra)
        return intra

    def subscription(self, node: Any, args: tuple, kwargs: dict) -> None:
        """A member's subscription: kept until :meth:`finalize` (while the members are
        constructed, the publishers are not all known yet), routed at once after it (a
        recorder that finds a topic later)."""
        if self.finalized:
            self._route(node, args, kwargs)
        else:
            self.deferred.append((node, args, kwargs))

    def serializer(self) -> Callable[[Any], bytes]:
        """The exact CDR of a message (nodekit.bags.types.CdrSerializer), one per process."""
        if self._serializer is None:
            from .bags.types import CdrSerializer
            self._serializer = CdrSerializer()
        return self._serializer

    def route(self, topic: str, callback: Callable[[Any], None]) -> bool:
        """Hand ``topic``'s in-process messages to ``callback`` too (False: no member
        publishes it)."""
        if topic not in self.published:
            return False
        self.routes[topic].append(callback)
        return True

    def unroute(self, topic: str, callback: Callable[[Any], None]) -> None:
        subs = self.routes.get(topic, [])
        if callback in subs:
            subs.remove(callback)

    def _route(self, node: Any, args: tuple, kwargs: dict) -> str | None:
        """One subscription: in-process when a member publishes its topic (a ``raw`` one
        gets the message serialized, as DDS would hand it over; returns the topic), else on
        DDS (None)."""
        from rclpy.node import Node
        topic, callback = args[1], args[2]
        resolved = node.resolve_topic_name(topic)
        if resolved not in self.published:
            Node.create_subscription(node, *args, **kwargs)
            return None
        if kwargs.get('raw'):
            serialize = self.serializer()
            raw_cb = callback

            def callback(msg: Any, _cb: Callable[[bytes], None] = raw_cb) -> None:
                _cb(serialize(msg))
        self.routes[resolved].append(callback)
        for pub in self.latched.get(resolved, []):
            if pub.last is not None:
                callback(pub.last)
        return resolved

    def audit(self, node: Any) -> None:
        """Warn (once per topic) of a publisher outside the process on an in-process topic:
        the composed subscribers do not hear it."""
        for topic, subs in self.routes.items():
            if not subs or topic in self._warned:
                continue
            inside = self.publisher_counts.get(topic, 0)
            if node.count_publishers(topic) > inside:
                self._warned.add(topic)
                node.get_logger().warning(
                    f'{topic} has a publisher outside this process: its composed subscribers '
                    'hear only the in-process one (run the graph with --no-compose to mix)')

    def post(self, routes: list[Callable[[Any], None]], msg: Any) -> None:
        """A message published from another thread than the executor's: delivered to
        ``routes`` on the executor's thread, in order (a member's callbacks never run in two
        threads at once, as on DDS)."""
        self._posted.append((routes, msg))
        if not self._scheduled:                   # one task drains all that came before it
            self._scheduled = True
            self.executor.create_task(self._deliver)

    def _deliver(self) -> None:
        self._scheduled = False
        while self._posted:
            routes, msg = self._posted.popleft()
            for cb in routes:
                cb(msg)

    def finalize(self) -> dict[str, int]:
        """Route every deferred subscription in-process when a member publishes its topic,
        else create it on DDS. Returns topic -> in-process subscribers. A latched topic's
        last message, published while the nodes were constructed, is handed to its
        in-process subscribers here, as transient-local durability hands it to a late
        joiner on DDS. The calling thread is the executor's (messages from other threads
        wait for it: post)."""
        self.owner = threading.get_ident()
        routed: dict[str, int] = {}
        for node, args, kwargs in self.deferred:
            resolved = self._route(node, args, kwargs)
            if resolved is not None:
                routed[resolved] = routed.get(resolved, 0) + 1
        self.deferred.clear()
        self.finalized = True
        return routed


def node_class(module: str) -> type:
    """The LabNode subclass a node module defines (the one its main() runs)."""
    mod = importlib.import_module(module)
    found = [c for _, c in inspect.getmembers(mod, inspect.isclass)
             if issubclass(c, nodekit_node.LabNode) and c.__module__ == mod.__name__]
    if len(found) != 1:
        raise LookupError(f'{module} defines {len(found)} LabNode classes, expected one')
    return found[0]


def build_member(comp: Composition, make: Callable[[], Any], cli_args: Sequence[str]) -> Any:
    """One node of ``comp``: ``make()`` (a LabNode class, or a function building one) run
    while the composition and the node's own arguments are what LabNode's constructor
    finds (nodekit.node.COMPOSE)."""
    nodekit_node.COMPOSE.update(composition=comp, cli_args=list(cli_args))
    try:
        return make()
    finally:
        nodekit_node.COMPOSE.clear()


def run_container(members: list[dict]) -> None:
    """main() of a container process (see the module's docstring)."""
    comp = Composition()

    def build() -> Iterator[Any]:
        nodes = []
        for m in members:
            nodes.append(build_member(comp, node_class(m['module']), m['args']))
            yield nodes[-1]
        routed = comp.finalize()
        nodes[0].create_timer(5.0, lambda: comp.audit(nodes[0]))
        names = ', '.join(n.get_fully_qualified_name() for n in nodes)
        nodes[0].get_logger().info(f'composed {names}; in-process topics: '
                                   + (', '.join(sorted(routed)) or 'none'))

    def executor_for(nodes: Sequence[Any]) -> Any:
        comp.executor = default_executor(nodes)
        return comp.executor

    run_nodes(build, [sys.argv[0]], executor_for)


def main() -> None:
    run_container(json.loads(sys.argv[1]))


if __name__ == '__main__':
    main()
