"""Time stamps (builtin_interfaces/Time) as seconds: one definition, no heavy imports."""
from __future__ import annotations

from builtin_interfaces.msg import Time


def stamp_to_s(stamp: Time) -> float:
    return stamp.sec + 1e-9 * stamp.nanosec
