"""The player's clock: maps bag time to wall (monotonic) time, with rate, pause and step.

Deadlines are computed from one anchor, ``wall = anchor_wall + (t_bag - anchor_bag) / rate``,
never by accumulating sleeps, so a long replay does not drift. Changing the rate or resuming
re-anchors at the current bag time, so playback continues without a jump.
"""
from __future__ import annotations

import time
from typing import Callable


class PlaybackClock:
    def __init__(self, start_bag_ns: int, rate: float = 1.0,
                 now: Callable[[], float] = time.monotonic) -> None:
        if not rate > 0.0:
            raise ValueError(f'rate must be positive, got {rate}')
        self._now = now
        self.rate = rate
        self._anchor_bag = start_bag_ns
        self._anchor_wall = now()
        self.paused = False
        self._paused_bag = start_bag_ns

    def bag_now(self) -> int:
        """Bag time (ns) that corresponds to now."""
        if self.paused:
            return self._paused_bag
        return self._anchor_bag + int((self._now() - self._anchor_wall) * self.rate * 1e9)

    def deadline(self, t_bag_ns: int) -> float:
        """Wall time (monotonic s) at which a message stamped ``t_bag_ns`` is due."""
        return self._anchor_wall + (t_bag_ns - self._anchor_bag) / (self.rate * 1e9)

    def reanchor(self, t_bag_ns: int) -> None:
        """Make ``t_bag_ns`` correspond to now (after a step, a seek or a loop restart)."""
        self._anchor_bag, self._anchor_wall = t_bag_ns, self._now()
        self._paused_bag = t_bag_ns

    def set_rate(self, rate: float) -> None:
        if not rate > 0.0:
            raise ValueError(f'rate must be positive, got {rate}')
        self.reanchor(self.bag_now())
        self.rate = rate

    def pause(self) -> None:
        if not self.paused:
            self._paused_bag = self.bag_now()
            self.paused = True

    def resume(self) -> None:
        if self.paused:
            self.paused = False
            self.reanchor(self._paused_bag)


def sleep_until(deadline: float, now: Callable[[], float] = time.monotonic,
                spin_s: float = 3e-4) -> None:
    """Sleep to ``spin_s`` before the deadline, then spin: sub-millisecond accuracy without
    busy-waiting for the whole gap."""
    dt = deadline - now()
    if dt > spin_s:
        time.sleep(dt - spin_s)
    while now() < deadline:
        pass
