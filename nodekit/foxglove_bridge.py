"""foxglove_bridge: the running graph served to Foxglove over its WebSocket protocol, on the
Foxglove SDK (``foxglove-sdk``: the pip environment has no C++ foxglove_bridge).

Every topic of the graph (``topics_regex``; topics appearing later included, looked up every
``discovery_period_s``) is advertised as a channel with encoding ``cdr`` and its ``ros2msg``
schema (the full definition, as in the bags: nodekit.bags.types). A ROS subscription exists
only while some client subscribes to the channel, and takes the raw CDR, which is sent as
it is: no decode, no encode, and an idle bridge costs the graph nothing but discovery.
Binds to ``address`` (default 127.0.0.1: this host only) and ``port``.

Clients may publish (Foxglove's teleop or publish panels) only when
``client_publish_topics`` lists the topic, in ``cdr``, with a schema name that is a message
type installed here (``pkg/Type`` or ``pkg/msg/Type``) and, for a topic the graph has, its
type; each message must deserialize as that type before it is published. Anything else (an
advertisement refused, a malformed message) is answered with an error status naming why,
and dropped (counted); a client's publishers go with its advertisement or its connection.
No request of a client, however malformed, ends the bridge: what fails is logged and
answered with a status.

A latched topic (every publisher transient local: /tf_static, operating states) is
subscribed anew when another client subscribes to it, so each client gets the latched
messages (the SDK sends to every subscriber; the others get them twice). Parameters of the
graph's nodes are visible (read-only: a set is answered with the current values and a
status saying so), fetched at start and again while clients ask or subscribe, so the first
request is answered in full. The ``time`` capability sends the graph's clock (simulated in
lockstep, as every stamp), and each message is logged at that time.

The SDK calls the listener from its own thread: it only records what was asked and hands
the work (subscribe, unsubscribe, publish) to the executor's thread as a task (the
EventsExecutor has no guard conditions); the discovery timer does it too.
"""
from __future__ import annotations

import re
import threading
import time
from typing import Any

from .bags.recorder import subscription_qos
from .node import LabNode
from .runtime import run_node
from .params import Param

PARAM_TTL_S = 5.0             # parameters fetched again after this long, when asked
PARAM_WAIT_S = 8.0            # a client's request waits at most this long for the graph's
#                               answers (a loaded machine: 3 s was seen to end with none)
PARAM_STRAGGLER_S = 2.0       # and, once some have answered, this long for the others


class _Listener:
    """The SDK's ServerListener: records requests, wakes the executor."""

    def __init__(self, bridge: 'FoxgloveBridge') -> None:
        self.b = bridge

    def on_subscribe(self, client: Any, channel: Any) -> None:
        with self.b.lock:
            self.b.clients_of.setdefault(channel.id, set()).add(client.id)
        self.b.wake()

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        with self.b.lock:
            self.b.clients_of.get(channel.id, set()).discard(client.id)
        self.b.wake()

    def on_client_advertise(self, client: Any, channel: Any) -> None:
        with self.b.lock:
            self.b.advertised[(client.id, channel.id)] = channel
        self.b.wake()

    def on_client_unadvertise(self, client: Any, client_channel_id: int) -> None:
        with self.b.lock:       # also called for each of its channels when a client leaves
            self.b.advertised.pop((client.id, client_channel_id), None)
            self.b.unadvertised.append((client.id, client_channel_id))
        self.b.wake()

    def on_message_data(self, client: Any, client_channel_id: int, data: bytes) -> None:
        with self.b.lock:
            self.b.inbox.append((client.id, client_channel_id, bytes(data)))
        self.b.wake()

    def on_get_parameters(self, client: Any, param_names: list[str],
                          request_id: str | None = None) -> list[Any]:
        return self.b.parameters(param_names, wait=True)

    def on_set_parameters(self, client: Any, parameters: list[Any],
                          request_id: str | None = None) -> list[Any]:
        names = [p.name for p in parameters]
        self.b.refused_parameter_sets += 1
        self.b.status(f'parameters are read-only through the bridge ({", ".join(names)}): '
                      'set them on the node (ros2 param set)', 'Warning')
        return self.b.parameters(names)

    def on_parameters_subscribe(self, param_names: list[str]) -> None:
        with self.b.lock:
            self.b.param_subs.update(param_names)
        self.b.parameters(param_names)             # a fetch now, the values published after

    def on_parameters_unsubscribe(self, param_names: list[str]) -> None:
        with self.b.lock:
            self.b.param_subs.difference_update(param_names)


class FoxgloveBridge(LabNode):
    PARAMS = {
        'address': Param('127.0.0.1', 'address to bind (0.0.0.0: every interface; the '
                         'protocol has no authentication)'),
        'port': Param(8765, 'WebSocket port (0: any free port, said in the log)',
                      range=(0, 65535)),
        'topics_regex': Param('.*', 'serve the topics matching this'),
        'client_publish_topics': Param([''], 'topics clients may publish to (empty: none)'),
        'discovery_period_s': Param(1.0, 'how often new and gone topics are looked up',
                                    range=(0.1, 60.0)),
        'message_backlog': Param(256, 'messages queued per client before the oldest are '
                                 'dropped', range=(1, 100000)),
    }

    def __init__(self) -> None:
        super().__init__('foxglove_bridge')
        import foxglove
        from foxglove.websocket import Capability
        self._fg = foxglove
        p = self.p
        self.allowed = {t for t in p.client_publish_topics if t}
        self.regex = re.compile(p.topics_regex)
        self.lock = threading.Lock()
        self.clients_of: dict[int, set[int]] = {}          # channel id -> client ids
        self.advertised: dict[tuple[int, int], Any] = {}   # (client, channel) -> ClientChannel
        self.inbox: list[tuple[int, int, bytes]] = []
        self.unadvertised: list[tuple[int, int]] = []      # (client, channel) gone
        self.served: dict[str, set[int]] = {}              # topic -> clients it was sent to
        self.channels: dict[str, Any] = {}                 # topic -> foxglove Channel
        self.types: dict[str, str] = {}                    # topic -> ROS type
        self.by_id: dict[int, str] = {}                    # channel id -> topic
        self.subs: dict[str, Any] = {}                     # topic -> ROS subscription
        self.client_pubs: dict[tuple[int, int], tuple[Any, Any]] = {}  # accepted: pub, class
        self.refused: set[tuple[int, int]] = set()
        self.sent = self.dropped_client_messages = self.published = 0
        self.refused_parameter_sets = self.work_errors = 0
        self._params: dict[str, Any] = {}
        self._params_at = -PARAM_TTL_S
        self._fetch_cv = threading.Condition()              # an answer came
        self._param_clients: dict[str, Any] = {}
        self._asked: dict[str, float] = {}                  # node asked, not answered: when
        self.param_subs: set[str] = set()
        self._published_params: dict[str, Any] = {}
        self._pending = False
        caps = [Capability.Parameters, Capability.Time] + (
            [Capability.ClientPublish] if self.allowed else [])
        self.ctx = foxglove.Context()
        self.server = foxglove.start_server(
            name=f'lab_robots {self.get_namespace()}', host=p.address, port=p.port,
            # (the SDK's Protocol types the callbacks' arguments; _Listener takes them as Any)
            capabilities=caps, server_listener=_Listener(self),  # type: ignore[arg-type]
            supported_encodings=['cdr'],
            context=self.ctx, message_backlog_size=p.message_backlog)
        self.get_logger().info(f'Foxglove WebSocket on ws://{p.address}:{self.server.port} '
                               f'(client publishing: {sorted(self.allowed) or "none"})')
        self.discover()
        self.create_timer(p.discovery_period_s, self._periodic)
        from rclpy.clock import Clock, ClockType
        # the graph's time, to the clients (the SDK keeps no clock): 20 Hz on the wall clock,
        # so it also goes out while a lockstep graph waits for its start
        self.create_timer(0.05, lambda: self.server.broadcast_time(max(self.now_ns(), 0)),
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.add_status('bridge', lambda: (0, f'{len(self.channels)} channels', {
            'port': self.server.port, 'channels': len(self.channels),
            'subscribed_topics': len(self.subs), 'messages_sent': self.sent,
            'client_messages_published': self.published,
            'client_messages_refused': self.dropped_client_messages,
            'parameter_sets_refused': self.refused_parameter_sets,
            'work_errors': self.work_errors}))
        self.parameters([])                                # fetched once the executor runs

    def status(self, message: str, level: str = 'Error') -> None:
        """A status message to the clients (the protocol's ``status``)."""
        self.server.publish_status(message, getattr(self._fg.websocket.StatusLevel, level))

    def _periodic(self) -> None:
        self._guarded('discovery', self.discover)
        self._work()
        with self.lock:
            subscribed = bool(self.param_subs)
        if subscribed:
            self.parameters([])

    # ------------------------------------------------------------------ channels
    def discover(self) -> None:
        from .bags.types import typestore_for
        seen = {}
        for topic, types in self.get_topic_names_and_types():
            if not types or not self.regex.fullmatch(topic):
                continue
            seen[topic] = types[0]
        for topic in [t for t in self.channels if t not in seen]:
            self._close(topic)                             # gone from the graph
        for topic, msgtype in seen.items():
            if topic in self.channels:
                continue
            try:
                text = typestore_for([msgtype]).generate_msgdef(msgtype, ros_version=2)[0]
            except Exception as err:                       # a type neither installed nor known
                self.report_recurring(f'schema {msgtype}', f'{topic}: no schema for '
                                      f'{msgtype} ({err}); not served')
                continue
            ch = self._fg.Channel(topic, message_encoding='cdr', context=self.ctx,
                                  schema=self._fg.Schema(name=msgtype, encoding='ros2msg',
                                                         data=text.encode()))
            self.channels[topic], self.types[topic] = ch, msgtype
            self.by_id[ch.id()] = topic

    def _close(self, topic: str) -> None:
        ch = self.channels.pop(topic)
        self.by_id.pop(ch.id(), None)
        self.types.pop(topic, None)
        self.served.pop(topic, None)
        sub = self.subs.pop(topic, None)
        if sub is not None:
            self.destroy_subscription(sub)
        ch.close()

    def _forward(self, ch: Any, data: bytes) -> None:
        ch.log(data, log_time=max(self._clock_handle.get_now().nanoseconds, 0))
        self.sent += 1

    # ------------------------------------------------------------------ executor work
    def wake(self) -> None:
        """From any thread: run ``_work`` in the executor's thread soon (once)."""
        with self.lock:
            if self._pending:
                return
            self._pending = True
        ex = self.executor
        if ex is not None:
            ex.create_task(self._work)

    def _guarded(self, what: str, fn: Any, *args: Any) -> Any:
        """``fn(*args)``; an exception is logged, counted and said to the clients, never
        raised into the executor (a task that raises there ends the process)."""
        try:
            return fn(*args)
        except Exception as err:                           # noqa: BLE001 (anything a client sent)
            self.work_errors += 1
            self.report_recurring(f'bridge {what}', f'{what} failed: {err!r}', 'error')
            try:
                self.status(f'{what} failed: {err}')
            except Exception:                              # noqa: BLE001 (the server is gone)
                pass
            return None

    def _work(self) -> None:
        with self.lock:
            self._pending = False
            wanted = {}
            for c, who in self.clients_of.items():
                if who and c in self.by_id:
                    wanted[self.by_id[c]] = set(who)
            advertised = dict(self.advertised)
            inbox, self.inbox = self.inbox, []
            gone, self.unadvertised = self.unadvertised, []
        for topic, who in wanted.items():
            if topic not in self.subs or (self._latched(topic) and
                                          who - self.served.get(topic, set())):
                self._guarded(f'subscribing to {topic}', self._subscribe, topic)
            self.served[topic] = who
        for topic in set(self.subs) - set(wanted):
            self._guarded(f'unsubscribing from {topic}', self._unsubscribe, topic)
        for key in gone:
            entry = self.client_pubs.pop(key, None)
            self.refused.discard(key)
            if entry is not None:
                self._guarded('removing a client publisher', self.destroy_publisher, entry[0])
        for key, cc in advertised.items():
            if key not in self.client_pubs and key not in self.refused:
                self._guarded('a client advertisement', self._accept, key, cc)
        for client, channel, data in inbox:
            self._guarded('a client message', self._publish, client, channel, data)

    def _latched(self, topic: str) -> bool:
        """Whether the topic's subscription is transient local (every publisher latched)."""
        from rclpy.qos import DurabilityPolicy
        return self.subs[topic].qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL

    def _subscribe(self, topic: str) -> None:
        from .bags.types import message_class
        old = self.subs.pop(topic, None)
        if old is not None:                 # latched: anew, so the new client gets the last
            self.destroy_subscription(old)  # messages of every publisher
        offered = [i.qos_profile for i in self.get_publishers_info_by_topic(topic)]
        ch = self.channels[topic]
        self.subs[topic] = self.create_subscription(
            message_class(self.types[topic]), topic,
            lambda data, ch=ch: self._forward(ch, data), subscription_qos(offered, 10),
            raw=True)

    def _unsubscribe(self, topic: str) -> None:
        self.served.pop(topic, None)
        self.destroy_subscription(self.subs.pop(topic))

    def _accept(self, key: tuple[int, int], cc: Any) -> None:
        """A client's advertisement: a publisher if it may publish there, else refused with
        a status saying why."""
        from .bags.types import message_class
        msgtype = ros_type_name(cc.schema_name or '')
        why = None
        if cc.topic not in self.allowed:
            why = 'not in client_publish_topics'
        elif cc.encoding != 'cdr':
            why = f'encoding {cc.encoding!r}, not cdr'
        elif msgtype is None:
            why = f'schema name {cc.schema_name!r} is not a ROS message type'
        elif cc.topic in self.types and self.types[cc.topic] != msgtype:
            why = f'the graph carries {self.types[cc.topic]} there, not {msgtype}'
        cls = None
        if why is None and msgtype is not None:
            try:
                cls = message_class(msgtype)
            except (ImportError, AttributeError, ValueError) as err:
                why = f'no message type {msgtype} here ({err.__class__.__name__})'
        if why is not None:
            self.refused.add(key)
            self.get_logger().warning(f'client {key[0]} may not publish to {cc.topic} ({why})')
            self.status(f'publishing to {cc.topic} refused: {why}')
            return
        self.client_pubs[key] = (self.create_publisher(cls, cc.topic, 10), cls)

    def _publish(self, client: int, channel: int, data: bytes) -> None:
        from rclpy.serialization import deserialize_message
        entry = self.client_pubs.get((client, channel))
        if entry is None:
            self.dropped_client_messages += 1
            return
        pub, cls = entry
        try:                                   # well-formed, or no node of the graph sees it
            deserialize_message(data, cls)
        except Exception as err:               # noqa: BLE001 (whatever the middleware raises)
            self.dropped_client_messages += 1
            self.report_recurring(f'bad message {pub.topic_name}', f'a client message on '
                                  f'{pub.topic_name} is not a {cls.__name__}: dropped')
            self.status(f'a message on {pub.topic_name} dropped: not a valid '
                        f'{cls.__name__} ({err.__class__.__name__})')
            return
        pub.publish(data)                      # the client's CDR, as it is
        self.published += 1

    # ------------------------------------------------------------------ parameters
    def parameters(self, names: list[str], wait: bool = False) -> list[Any]:
        """``/ns/node.param`` -> value, as foxglove_bridge names them (all when ``names`` is
        empty); asked of the nodes again in the executor when older than PARAM_TTL_S, or
        while none is known. ``wait``: until the nodes have answered (at most PARAM_WAIT_S;
        asked again every 0.5 s while none has: a node's parameter services are discovered
        after its topics, and a request sent before a service matched is lost), so a
        client's first request is answered in full: by every node asked, not only the
        first to answer (the others are waited for PARAM_STRAGGLER_S more: a node that
        never answers delays the answer by that much, no longer)."""
        t_end = time.monotonic() + PARAM_WAIT_S
        while self.executor is not None:
            with self.lock:
                now = time.monotonic()
                empty = not self._params
                pending = any(now - t < PARAM_STRAGGLER_S for t in self._asked.values())
            if empty or time.monotonic() - self._params_at > PARAM_TTL_S:
                self._params_at = time.monotonic()
                self.executor.create_task(self._fetch_parameters)
            if not (wait and (empty or pending)) or time.monotonic() >= t_end:
                break
            with self._fetch_cv:
                self._fetch_cv.wait(timeout=min(0.5, max(t_end - time.monotonic(), 0.0)))
        with self.lock:
            got = dict(self._params)
        return [v for k, v in got.items() if not names or k in names]

    def _fetch_parameters(self) -> None:
        """Ask every node of the graph for its parameters; the answers come as futures'
        callbacks (a node that never answers holds up nobody)."""
        from rclpy.parameter_client import AsyncParameterClient
        me = self.get_fully_qualified_name()
        for name, ns in self.get_node_names_and_namespaces():
            fqn = f"{ns.rstrip('/')}/{name}"
            if fqn == me or name.endswith('_sampler'):
                continue
            client = self._param_clients.get(fqn)
            if client is None:
                client = self._param_clients[fqn] = AsyncParameterClient(self, fqn)
            if client.wait_for_services(timeout_sec=0.0):
                with self.lock:
                    self._asked.setdefault(fqn, time.monotonic())
                client.list_parameters().add_done_callback(
                    lambda f, fqn=fqn, c=client: self._guarded(
                        f'listing the parameters of {fqn}', self._got_names, fqn, c, f))

    def _got_names(self, fqn: str, client: Any, fut: Any) -> None:
        names = list(fut.result().result.names)
        client.get_parameters(names).add_done_callback(
            lambda f: self._guarded(f'the parameters of {fqn}', self._got_values, fqn, names,
                                    f))

    def _got_values(self, fqn: str, names: list[str], fut: Any) -> None:
        out = {}
        for n, v in zip(names, fut.result().values):
            native = _native(v)
            if native is not None:
                out[f'{fqn}.{n}'] = self._fg.Parameter(f'{fqn}.{n}', value=native)
        with self.lock:
            self._params.update(out)
            self._asked.pop(fqn, None)
            changed = [v for k, v in self._params.items() if k in self.param_subs
                       and self._published_params.get(k) != v.get_value()]
            self._published_params.update({v.name: v.get_value() for v in changed})
        with self._fetch_cv:
            self._fetch_cv.notify_all()
        if changed:
            self.server.publish_parameter_values(changed)

    def on_shutdown(self) -> None:
        self.server.stop()


def ros_type_name(name: str) -> str | None:
    """``pkg/Type`` or ``pkg/msg/Type`` -> ``pkg/msg/Type``; None for anything else."""
    parts = name.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    ok = len(parts) == 3 and parts[1] == 'msg' and all(
        p and p.replace('_', 'a').isalnum() and p.isascii() for p in parts)
    return '/'.join(parts) if ok else None


def _native(v: Any) -> Any:
    """rcl_interfaces/ParameterValue -> a Python value (None: not set)."""
    t = v.type
    return {1: lambda: v.bool_value, 2: lambda: v.integer_value, 3: lambda: v.double_value,
            4: lambda: v.string_value, 6: lambda: list(v.bool_array_value),
            7: lambda: list(v.integer_array_value), 8: lambda: list(v.double_array_value),
            9: lambda: list(v.string_array_value)}.get(t, lambda: None)()


def main() -> None:
    run_node(FoxgloveBridge)


if __name__ == '__main__':
    main()
