"""A Foxglove WebSocket protocol client (v1, on ``websockets``): what the Foxglove app does
when it connects, for the tests and the bridge benchmark. The SDK ships a server only.

It reads in a thread of its own: the advertised channels, the status messages, the
parameter answers, and for each subscribed channel the message count, the receive times and
the last payloads (raw CDR, with the 4-byte encapsulation header as on the wire).
"""
from __future__ import annotations

import json
import struct
import threading
import time
from collections import deque
from typing import Any

SUBPROTOCOLS = ['foxglove.sdk.v1', 'foxglove.websocket.v1']
OP_MESSAGE_DATA = 0x01          # server -> client: u8 op, u32 subscription, u64 time, payload
OP_TIME = 0x02                  # server -> client: u8 op, u64 time (ns)
OP_CLIENT_MESSAGE = 0x01        # client -> server: u8 op, u32 channel, payload


class FoxgloveClient:
    def __init__(self, url: str, keep: int = 8, open_timeout: float = 10.0) -> None:
        from websockets.sync.client import connect
        self.ws = connect(url, subprotocols=SUBPROTOCOLS,  # type: ignore[arg-type]
                          open_timeout=open_timeout,
                          max_size=None).__enter__()     # closed by close()
        self.lock = threading.Lock()
        self.channels: dict[int, dict] = {}          # id -> the advertisement
        self.statuses: list[dict] = []
        self.parameters: list[dict] = []              # the last answer's
        self.parameter_answers: list[dict] = []       # every parameterValues message
        self.server_info: dict = {}
        self.times_ns: list[int] = []                 # the server's time messages
        self.counts: dict[int, int] = {}              # subscription id -> messages
        self.times: dict[int, deque] = {}             # receive times (monotonic s)
        self.last: dict[int, deque] = {}              # payloads
        self.sub_of: dict[int, int] = {}              # channel id -> subscription id
        self._keep = keep
        self._next_sub = 1
        self._next_chan = 1
        self._run = True
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    # ------------------------------------------------------------------ reading
    def _read(self) -> None:
        from websockets.exceptions import ConnectionClosed
        while self._run:
            try:
                msg = self.ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except ConnectionClosed:
                return
            if isinstance(msg, bytes):
                if msg and msg[0] == OP_MESSAGE_DATA:
                    sid, = struct.unpack_from('<I', msg, 1)
                    with self.lock:
                        self.counts[sid] = self.counts.get(sid, 0) + 1
                        self.times.setdefault(sid, deque(maxlen=100000)).append(
                            time.monotonic())
                        self.last.setdefault(sid, deque(maxlen=self._keep)).append(msg[13:])
                elif msg and msg[0] == OP_TIME and len(msg) >= 9:
                    with self.lock:
                        self.times_ns.append(struct.unpack_from('<Q', msg, 1)[0])
                continue
            m = json.loads(msg)
            op = m.get('op')
            with self.lock:
                if op == 'advertise':
                    for c in m['channels']:
                        self.channels[c['id']] = c
                elif op == 'unadvertise':
                    for i in m['channelIds']:
                        self.channels.pop(i, None)
                elif op == 'status':
                    self.statuses.append(m)
                elif op == 'parameterValues':
                    self.parameters = m['parameters']
                    self.parameter_answers.append(m)
                elif op == 'serverInfo':
                    self.server_info = m

    # ------------------------------------------------------------------ requests
    def channel(self, topic: str) -> dict | None:
        with self.lock:
            return next((c for c in self.channels.values() if c['topic'] == topic), None)

    def wait_channel(self, topic: str, timeout: float = 10.0) -> dict | None:
        t_end = time.monotonic() + timeout
        while time.monotonic() < t_end:
            c = self.channel(topic)
            if c is not None:
                return c
            time.sleep(0.05)
        return None

    def subscribe(self, channel_id: int) -> int:
        sid = self._next_sub
        self._next_sub += 1
        self.sub_of[channel_id] = sid
        self.ws.send(json.dumps({'op': 'subscribe',
                                 'subscriptions': [{'id': sid, 'channelId': channel_id}]}))
        return sid

    def unsubscribe(self, sid: int) -> None:
        self.ws.send(json.dumps({'op': 'unsubscribe', 'subscriptionIds': [sid]}))

    def advertise(self, topic: str, schema_name: str, encoding: str = 'cdr') -> int:
        """A client channel, advertised as Lichtblick's and Foxglove's panels do: a schema
        name and no schema."""
        cid = self._next_chan
        self._next_chan += 1
        self.ws.send(json.dumps({'op': 'advertise', 'channels': [
            {'id': cid, 'topic': topic, 'encoding': encoding, 'schemaName': schema_name}]}))
        return cid

    def unadvertise(self, channel_id: int) -> None:
        self.ws.send(json.dumps({'op': 'unadvertise', 'channelIds': [channel_id]}))

    def send_raw(self, frame: str | bytes) -> None:
        """Any frame, well-formed or not (the fuzz tests)."""
        self.ws.send(frame)

    def publish(self, channel_id: int, payload: bytes) -> None:
        self.ws.send(struct.pack('<BI', OP_CLIENT_MESSAGE, channel_id) + payload)

    def get_parameters(self, names: list[str] | None = None, request_id: str = 'p') -> None:
        self.ws.send(json.dumps({'op': 'getParameters', 'parameterNames': names or [],
                                 'id': request_id}))

    def set_parameters(self, values: dict[str, Any], request_id: str = 's') -> None:
        self.ws.send(json.dumps({'op': 'setParameters', 'id': request_id, 'parameters': [
            {'name': k, 'value': v} for k, v in values.items()]}))

    def subscribe_parameters(self, names: list[str]) -> None:
        self.ws.send(json.dumps({'op': 'subscribeParameterUpdates', 'parameterNames': names}))

    def rate(self, sid: int, window_s: float) -> float:
        """Messages per second on ``sid`` over the last ``window_s``."""
        now = time.monotonic()
        with self.lock:
            n = sum(1 for t in self.times.get(sid, ()) if t >= now - window_s)
        return n / window_s

    def payloads(self, sid: int) -> list[bytes]:
        with self.lock:
            return list(self.last.get(sid, ()))

    def close(self) -> None:
        self._run = False
        try:
            self.ws.close()
        except Exception:
            pass
        self.thread.join(timeout=2.0)


def decode(payload: bytes, schema_name: str, schema_text: str) -> Any:
    """A channel's CDR payload decoded with rosbags against the advertised schema."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    store = get_typestore(Stores.EMPTY)
    store.register(_types_of(schema_name, schema_text, get_types_from_msg))
    return store.deserialize_cdr(payload, schema_name)


def _types_of(name: str, text: str, parse: Any) -> dict:
    """Every type of a concatenated ros2msg schema (the ``MSG: pkg/Type`` sections)."""
    out = {}
    sections = text.split('=' * 80 + '\n')
    out.update(parse(sections[0], name))
    for sec in sections[1:]:
        head, _, body = sec.partition('\n')
        out.update(parse(body, head.removeprefix('MSG: ').strip()))
    return out
