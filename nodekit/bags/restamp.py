"""Shifting the header stamps of serialized messages, without decoding them.

A message whose first field is a ``std_msgs/Header`` starts, in CDR, with the 4-byte
encapsulation header and then ``stamp.sec`` (int32) and ``stamp.nanosec`` (uint32), in the
byte order the encapsulation names. A replay that should look live (a recorded console
session driving a running graph) shifts those 8 bytes by the offset between now and the
recording; the rest of the message is untouched.
"""
from __future__ import annotations

import struct

from rosbags.typesys.store import Typestore

_ORDER = {0x00: '>', 0x01: '<'}        # CDR_BE, CDR_LE (byte 1 of the encapsulation)


def starts_with_header(typestore: Typestore, msgtype: str) -> bool:
    fields = typestore.fielddefs[msgtype][1]
    if not fields:
        return False
    name, (kind, sub) = fields[0]
    return name == 'header' and getattr(kind, 'name', '') == 'NAME' and \
        sub == 'std_msgs/msg/Header'


def shift_stamp(data: bytes, offset_ns: int) -> bytes:
    """``data`` with header.stamp moved by ``offset_ns`` (data must start with a Header)."""
    order = _ORDER.get(data[1])
    if order is None or len(data) < 12:
        return data
    sec, nsec = struct.unpack_from(order + 'iI', data, 4)
    t = sec * 10**9 + nsec + offset_ns
    out = bytearray(data)
    struct.pack_into(order + 'iI', out, 4, t // 10**9, t % 10**9)
    return bytes(out)


def header_stamp_ns(data: bytes) -> int:
    """header.stamp of a serialized message that starts with a Header, in ns."""
    order = _ORDER.get(data[1])
    if order is None or len(data) < 12:
        return 0
    sec, nsec = struct.unpack_from(order + 'iI', data, 4)
    return sec * 10**9 + nsec
