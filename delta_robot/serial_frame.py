"""The converter board's frame: six SSI encoder readings on RS232 (seed 002, section 2).

    0xA5 0x5A | seq (u8) | 6 x count (u16, big endian) | checksum (u8) = 16 bytes

The checksum is the two's complement of the byte sum of seq and counts (the sum of those
bytes and the checksum is 0 mod 256). At 115.2 kbit/s with 8N1 framing (10 bits per byte) a
frame takes 1.39 ms, so 500 frames/s use 69 % of the line.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field

import numpy as np

SYNC = b'\xa5\x5a'
BODY = struct.Struct('>B6H')
FRAME_LEN = len(SYNC) + BODY.size + 1
BITS_PER_BYTE = 10


def line_load(rate_hz: float, baud: int) -> float:
    """Fraction of the serial line the frames use."""
    return FRAME_LEN * BITS_PER_BYTE * rate_hz / baud


def encode(seq: int, counts: np.ndarray) -> bytes:
    body = BODY.pack(seq & 0xFF, *(int(c) for c in counts))
    return SYNC + body + bytes([(-sum(body)) & 0xFF])


@dataclass
class FrameParser:
    """Stream parser: feed bytes, get (seq, counts) of every valid frame; counts frames
    with a bad checksum and bytes skipped while resynchronising."""

    buffer: bytearray = field(default_factory=bytearray)
    frames: int = 0
    corrupt: int = 0
    skipped_bytes: int = 0

    def feed(self, data: bytes) -> list[tuple[int, tuple[int, ...]]]:
        self.buffer += data
        out = []
        buf = self.buffer
        while True:
            i = buf.find(SYNC)
            if i < 0:
                keep = 1 if buf[-1:] == SYNC[:1] else 0
                self.skipped_bytes += len(buf) - keep
                del buf[:len(buf) - keep]
                break
            if i:
                self.skipped_bytes += i
                del buf[:i]
            if len(buf) < FRAME_LEN:
                break
            body = bytes(buf[2:2 + BODY.size])
            if (sum(body) + buf[FRAME_LEN - 1]) & 0xFF:
                self.corrupt += 1
                del buf[:2]                 # resynchronise on the next sync word
                continue
            vals = BODY.unpack(body)
            out.append((vals[0], vals[1:]))
            self.frames += 1
            del buf[:FRAME_LEN]
        return out
