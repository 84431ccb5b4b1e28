"""foxglove_bridge: the running graph served to Foxglove over its WebSocket protocol, on the
Foxglove SDK (``foxglove-sdk``: the pip environment has no C++ foxglove_bridge).

Every topic of the graph (``topics_regex``; topics appearing later included, looked up every
``discovery_period_s``) is advertised as a channel with encoding ``cdr`` and its ``ros2msg``
schema (the full definition, as in the bags: nodekit.bags.types). A ROS subscription exists
only while some client subscribes to the channel, and takes the raw CDR, which is sent as
it is: no decode, no encode, and an idle bridge costs the graph nothing but discovery.
Binds to ``address`` (default 127.0.0.1: this host only) and ``port``.

Clients may publish (Foxglove's teleop or publish panels) only when
``client_publish_topics`` lists the topic, in ``cdr``; any other advertisement is refused
with an error status to the client and its messages dropped (counted). Parameters of the
graph's nodes are visible (read-only: a set is answered with the current values), fetched
from their parameter services when a client asks. /diagnostics is a topic like any other.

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
from .node import LabNode, run_node
from .params import Param

PARAM_TTL_S = 5.0             # parameters fetched again after this long, when asked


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
        with self.b.lock:
            self.b.advertised.pop((client.id, client_channel_id), None)

    def on_message_data(self, client: Any, client_channel_id: int, data: bytes) -> None:
        with self.b.lock:
            self.b.inbox.append((client.id, client_channel_id, bytes(data)))
        self.b.wake()

    def on_get_parameters(self, client: Any, param_names: list[str],
                          request_id: str | None = None) -> list[Any]:
        return self.b.parameters(param_names)

    def on_set_parameters(self, client: Any, parameters: list[Any],
                          request_id: str | None = None) -> list[Any]:
        self.b.refused_parameter_sets += 1
        return self.b.parameters([p.name for p in parameters])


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
        self.channels: dict[str, Any] = {}                 # topic -> foxglove Channel
        self.types: dict[str, str] = {}                    # topic -> ROS type
        self.by_id: dict[int, str] = {}                    # channel id -> topic
        self.subs: dict[str, Any] = {}                     # topic -> ROS subscription
        self.client_pubs: dict[tuple[int, int], Any] = {}  # accepted client channels
        self.refused: set[tuple[int, int]] = set()
        self.sent = self.dropped_client_messages = self.published = 0
        self.refused_parameter_sets = 0
        self._params: dict[str, Any] = {}
        self._params_at = 0.0
        self._param_clients: dict[str, Any] = {}
        self._pending = False
        caps = [Capability.Parameters] + ([Capability.ClientPublish] if self.allowed else [])
        self.ctx = foxglove.Context()
        self.server = foxglove.start_server(
            name=f'lab_robots {self.get_namespace()}', host=p.address, port=p.port,
            capabilities=caps, server_listener=_Listener(self), supported_encodings=['cdr'],
            context=self.ctx, message_backlog_size=p.message_backlog)
        self.get_logger().info(f'Foxglove WebSocket on ws://{p.address}:{self.server.port} '
                               f'(client publishing: {sorted(self.allowed) or "none"})')
        self.discover()
        self.create_timer(p.discovery_period_s, lambda: (self.discover(), self._work()))
        self.add_status('bridge', lambda: (0, f'{len(self.channels)} channels', {
            'port': self.server.port, 'channels': len(self.channels),
            'subscribed_topics': len(self.subs), 'messages_sent': self.sent,
            'client_messages_published': self.published,
            'client_messages_refused': self.dropped_client_messages,
            'parameter_sets_refused': self.refused_parameter_sets}))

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
        sub = self.subs.pop(topic, None)
        if sub is not None:
            self.destroy_subscription(sub)
        ch.close()

    def _forward(self, ch: Any, data: bytes) -> None:
        ch.log(data, log_time=time.time_ns())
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

    def _work(self) -> None:
        from .bags.types import message_class
        with self.lock:
            self._pending = False
            wanted = {self.by_id[c] for c, who in self.clients_of.items()
                      if who and c in self.by_id}
            advertised = dict(self.advertised)
            inbox, self.inbox = self.inbox, []
        for topic in wanted - set(self.subs):
            offered = [i.qos_profile for i in self.get_publishers_info_by_topic(topic)]
            ch = self.channels[topic]
            self.subs[topic] = self.create_subscription(
                message_class(self.types[topic]), topic,
                lambda data, ch=ch: self._forward(ch, data), subscription_qos(offered, 10),
                raw=True)
        for topic in set(self.subs) - wanted:
            self.destroy_subscription(self.subs.pop(topic))
        for key, cc in advertised.items():
            if key in self.client_pubs or key in self.refused:
                continue
            if cc.topic not in self.allowed or cc.encoding != 'cdr':
                self.refused.add(key)
                why = ('not in client_publish_topics' if cc.topic not in self.allowed
                       else f'encoding {cc.encoding!r}, not cdr')
                self.get_logger().warning(f'client {key[0]} may not publish to {cc.topic} '
                                          f'({why})')
                self.server.publish_status(f'publishing to {cc.topic} refused: {why}',
                                           self._fg.websocket.StatusLevel.Error)
                continue
            self.client_pubs[key] = self.create_publisher(message_class(cc.schema_name),
                                                          cc.topic, 10)
        for client, channel, data in inbox:
            pub = self.client_pubs.get((client, channel))
            if pub is None:
                self.dropped_client_messages += 1
                continue
            pub.publish(data)                              # the client's CDR, as it is
            self.published += 1

    # ------------------------------------------------------------------ parameters
    def parameters(self, names: list[str]) -> list[Any]:
        """``/ns/node.param`` -> value, as foxglove_bridge names them (all when ``names`` is
        empty); fetched again in the executor when older than PARAM_TTL_S."""
        if time.monotonic() - self._params_at > PARAM_TTL_S and self.executor is not None:
            self._params_at = time.monotonic()
            self.executor.create_task(self._fetch_parameters)
        with self.lock:
            got = dict(self._params)
        return [v for k, v in got.items() if not names or k in names]

    async def _fetch_parameters(self) -> None:
        from rclpy.parameter_client import AsyncParameterClient
        me = self.get_fully_qualified_name()
        for name, ns in self.get_node_names_and_namespaces():
            fqn = f"{ns.rstrip('/')}/{name}"
            if fqn == me or name.endswith('_sampler'):
                continue
            client = self._param_clients.get(fqn)
            if client is None:
                client = self._param_clients[fqn] = AsyncParameterClient(self, fqn)
            if not client.services_are_ready():
                continue
            listed = await client.list_parameters()
            names = list(listed.result.names)
            values = (await client.get_parameters(names)).values
            out = {}
            for n, v in zip(names, values):
                native = _native(v)
                if native is not None:
                    out[f'{fqn}.{n}'] = self._fg.Parameter(f'{fqn}.{n}', value=native)
            with self.lock:
                self._params.update(out)

    def on_shutdown(self) -> None:
        self.server.stop()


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
