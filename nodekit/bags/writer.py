"""Writing rosbag2 bags (MCAP storage, zstd chunks, cdr, ros2msg schemas) that survive a kill.

A thin layer over ``rosbags.rosbag2.Writer`` (version 9, the Jazzy format): messages are
written as the serialized bytes received, and the open MCAP chunk is closed and flushed to
the OS every ``flush_period_s``, so a writer killed with SIGKILL loses at most that much.
Such a bag has no summary and no metadata.yaml; ``nodekit.bags.recover`` rebuilds both.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Sequence

from rosbags.interfaces import Connection, Qos
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.typesys.store import Typestore


class BagWriter:
    def __init__(self, path: str | Path, typestore: Typestore, flush_period_s: float = 0.5,
                 compress: bool = True, custom_data: dict[str, str] | None = None) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise FileExistsError(f'bag {self.path} exists already')
        self.typestore = typestore
        self.flush_period_s = flush_period_s
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        if compress:
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        for k, v in (custom_data or {}).items():
            self._writer.set_custom_data(k, v)
        self._writer.open()
        self._last_flush = time.monotonic()
        self.count = 0
        self.closed = False

    def add_topic(self, topic: str, msgtype: str, qos: Sequence[Qos] = (),
                  msgdef: str | None = None, rihs01: str | None = None) -> Connection:
        if msgdef is not None and rihs01 is not None:
            return self._writer.add_connection(topic, msgtype, msgdef=msgdef, rihs01=rihs01,
                                               offered_qos_profiles=list(qos))
        return self._writer.add_connection(topic, msgtype, typestore=self.typestore,
                                           offered_qos_profiles=list(qos))

    def write(self, conn: Connection, t_ns: int, data: bytes | memoryview) -> None:
        self._writer.write(conn, t_ns, data)
        self.count += 1

    def maybe_flush(self, now: float | None = None) -> bool:
        """Close the open chunk and hand it to the OS if ``flush_period_s`` has passed."""
        now = time.monotonic() if now is None else now
        if now - self._last_flush < self.flush_period_s:
            return False
        self._last_flush = now
        self.flush()
        return True

    def flush(self) -> None:
        storage: Any = self._writer.storage     # rosbags' McapWriter (pinned version)
        if storage.chunk.msgs:                  # a chunk holding at least one message
            storage.close_chunk()
        storage.bio.flush()

    def close(self) -> None:
        if not self.closed:
            self._writer.close()
            self.closed = True
