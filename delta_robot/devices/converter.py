"""Mock of the converter board: six SSI encoders in, RS232 frames out, into a pseudo-terminal.

The driver opens the pty's slave side (or the symlink ``link`` to it) as a serial port, so
it runs unchanged against the real board given its port name. Transmission faults are
parameters: a corrupted byte (``corrupt_prob``), a truncated frame (``truncate_prob``), a
stuck channel (``stuck_channel``), and ``unplug()`` / ``plug()`` (the slave disappears).
"""
from __future__ import annotations

import os
import termios
import tty
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from delta_robot import serial_frame


@dataclass
class ConverterParams:
    corrupt_prob: float = 0.0
    truncate_prob: float = 0.0
    stuck_channel: int = -1          # -1: none; else that channel repeats its first value


class MockConverter:
    def __init__(self, link: str, p: ConverterParams, rng: np.random.Generator) -> None:
        self.p, self.rng = p, rng
        self.link = Path(link)
        self.seq = 0
        self.sent = self.dropped = self.corrupted = self.truncated = 0
        self._stuck_value: int | None = None
        self.master = self.slave = -1
        self.plug()

    def plug(self) -> None:
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        attrs = termios.tcgetattr(self.slave)
        attrs[4] = attrs[5] = termios.B115200
        termios.tcsetattr(self.slave, termios.TCSANOW, attrs)
        os.set_blocking(self.master, False)
        name = os.ttyname(self.slave)
        self.link.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.link.with_name(self.link.name + '.tmp')
        if tmp.is_symlink() or tmp.exists():
            tmp.unlink()
        tmp.symlink_to(name)
        os.replace(tmp, self.link)

    def unplug(self) -> None:
        if self.link.is_symlink():
            self.link.unlink()
        for fd in (self.master, self.slave):
            if fd >= 0:
                os.close(fd)
        self.master = self.slave = -1

    @property
    def plugged(self) -> bool:
        return self.master >= 0

    def send(self, counts: np.ndarray) -> None:
        if not self.plugged:
            return
        counts = np.array(counts, dtype=np.int64)
        ch = self.p.stuck_channel
        if 0 <= ch < counts.size:
            if self._stuck_value is None:
                self._stuck_value = int(counts[ch])
            counts[ch] = self._stuck_value
        frame = bytearray(serial_frame.encode(self.seq, counts))
        self.seq = (self.seq + 1) & 0xFF
        if self.p.corrupt_prob and self.rng.random() < self.p.corrupt_prob:
            i = int(self.rng.integers(2, len(frame)))
            frame[i] ^= 1 << int(self.rng.integers(0, 8))
            self.corrupted += 1
        if self.p.truncate_prob and self.rng.random() < self.p.truncate_prob:
            frame = frame[:int(self.rng.integers(1, len(frame)))]
            self.truncated += 1
        try:
            os.write(self.master, bytes(frame))
            self.sent += 1
        except (BlockingIOError, OSError):
            self.dropped += 1          # nobody reads: the line buffer is full

    def close(self) -> None:
        self.unplug()
