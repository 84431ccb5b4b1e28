"""Reading rosbag2 bags as raw (serialized) messages, with their topics, types and QoS."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

from rosbags.highlevel import AnyReader
from rosbags.interfaces import Connection


@dataclass(frozen=True)
class RawMessage:
    topic: str
    msgtype: str
    t_ns: int
    data: bytes


def open_bag(path: str | Path) -> AnyReader:
    path = Path(path)
    if path.is_dir() and not (path / 'metadata.yaml').exists():
        raise FileNotFoundError(
            f'{path} has no metadata.yaml: the recording was cut; run `bag_recover {path}`')
    return AnyReader([path])


def raw_messages(reader: AnyReader, topics: set[str] | None = None,
                 start_ns: int | None = None, stop_ns: int | None = None
                 ) -> Iterator[tuple[Connection, RawMessage]]:
    """Messages in time order, optionally of some topics and inside [start_ns, stop_ns)."""
    conns = [c for c in reader.connections if topics is None or c.topic in topics]
    for conn, t, data in reader.messages(connections=conns, start=start_ns, stop=stop_ns):
        yield conn, RawMessage(conn.topic, conn.msgtype, t, bytes(data))
