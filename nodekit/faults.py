"""What a kill or hang of one process did to a robot, from what the graph published (pure
functions of time series; tools/fault_injection.py records them from a running graph).

Times are ns on the graph's clock (real time: the stamps are the wall clock's).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass
class Held:
    """The device's watchdog held the actuators: the first ``is_busy: false`` after the
    fault, stamped with the device cycle it happened at."""

    at_ns: int
    last_command_ns: int | None        # the stamp of the last command before it

    @property
    def after_last_command_ms(self) -> float | None:
        return None if self.last_command_ns is None else \
            (self.at_ns - self.last_command_ns) * 1e-6


def first_hold(busy: Sequence[tuple[int, bool]], command_stamps: Sequence[int],
               fault_ns: int, window_ns: int) -> Held | None:
    """The hold in force at the end of the window after the fault: of ``busy`` ((stamp,
    is_busy), heartbeats included), the first not-busy after the last busy up to
    ``fault_ns + window_ns`` (it may precede the fault when the commands had already
    stopped), with the latest command stamp at or before it; None when the device was busy
    at the end of the window or held before it ever moved."""
    end = fault_ns + window_ns
    seen = sorted((t, b) for t, b in busy if t <= end)
    last_busy = max((t for t, b in seen if b), default=None)
    if last_busy is None:
        return None
    for t, b in seen:
        if not b and t >= last_busy:
            before = [c for c in command_stamps if c <= t]
            return Held(t, max(before) if before else None)
    return None


def still_after(samples: Sequence[tuple[int, np.ndarray]], fault_ns: int, window_ns: int,
                tol: float) -> float | None:
    """ms from the fault to the last change above ``tol`` of a setpoint stream ((stamp ns,
    values)) in the window after the fault: the instant the motion it commands stopped (0
    when it did not change after the fault, or stopped coming: nothing moves the drives
    then; None without any sample up to the window's end)."""
    prev, last_move, seen = None, fault_ns, False
    for t, v in samples:
        if t > fault_ns + window_ns:
            break
        seen = True
        if prev is not None and t >= fault_ns and np.max(np.abs(v - prev)) > tol:
            last_move = t
        prev = v
    return (last_move - fault_ns) * 1e-6 if seen else None


def fastest_move(samples: Sequence[tuple[int, np.ndarray]], t0_ns: int, t1_ns: int,
                 span_ns: int = 100_000_000) -> float:
    """The largest change of any joint within ``span_ns`` among the samples stamped in
    [t0_ns, t1_ns]: how fast the robot moved there."""
    pts = [(t, v) for t, v in samples if t0_ns <= t <= t1_ns]
    if len(pts) < 2:
        return 0.0
    ts = np.array([t for t, _ in pts])
    vs = np.array([v for _, v in pts])
    j = np.searchsorted(ts, ts + span_ns, side='right') - 1
    return float(np.max(np.abs(vs[j] - vs)))


def jump_ratio(samples: Sequence[tuple[int, np.ndarray]], fault_ns: int, resume_ns: int,
               span_s: float = 3.0) -> float | None:
    """The fastest 0.1 s move in ``span_s`` after the resume over the fastest in ``span_s``
    before the fault: about 1 or less when the robot resumed as it moved before, large
    when it jumped (None without motion before the fault)."""
    span = int(span_s * 1e9)
    before = fastest_move(samples, fault_ns - span, fault_ns)
    if before <= 0.0:
        return None
    return fastest_move(samples, resume_ns, resume_ns + span) / before


def out_of_limits(values: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> bool:
    """A command outside [lo, hi] anywhere, or not finite."""
    return bool(not np.all(np.isfinite(values)) or np.any(values < lo) or np.any(values > hi))
