"""Input watchdogs: an input older than its timeout triggers the node's safe behaviour."""
from __future__ import annotations

import time
from enum import Enum
from typing import Callable


class OnStale(str, Enum):
    """What a node does when an input goes stale."""

    HOLD = 'hold'     # keep the last valid command, stop integrating new motion
    STOP = 'stop'     # command zero motion / current position
    FAULT = 'fault'   # move the device to FAULT (needs an explicit re-enable)


class Watchdog:
    """Tracks the age of one input. ``check()`` reports the fresh -> stale and stale ->
    fresh transitions once each, through the callbacks; ``stale`` is the current verdict.
    A watchdog that never received anything is stale from the start (``armed_at_start``)."""

    def __init__(self, name: str, timeout_s: float, on_stale: OnStale | str,
                 stale_cb: Callable[['Watchdog'], None] | None = None,
                 fresh_cb: Callable[['Watchdog'], None] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        if not timeout_s > 0.0:
            raise ValueError(f'watchdog {name}: timeout must be positive, got {timeout_s}')
        self.name = name
        self.timeout_s = timeout_s
        self.on_stale = OnStale(on_stale)
        self._stale_cb, self._fresh_cb, self._clock = stale_cb, fresh_cb, clock
        self._last: float | None = None
        self.stale = True
        self.trips = 0

    def feed(self) -> None:
        """The input arrived: fresh from now on (the transition reported at once)."""
        self._last = self._clock()
        if self.stale:
            self.check()

    def age(self) -> float:
        return float('inf') if self._last is None else self._clock() - self._last

    def deadline(self) -> float:
        """When, on its clock, it goes stale if nothing arrives (inf when already stale)."""
        return float('inf') if self.stale or self._last is None else self._last + self.timeout_s

    def check(self) -> bool:
        """Update and return the stale verdict, firing the transition callbacks."""
        stale = self.age() > self.timeout_s
        if stale and not self.stale:
            self.trips += 1
            if self._stale_cb:
                self._stale_cb(self)
        elif not stale and self.stale and self._fresh_cb:
            self._fresh_cb(self)
        self.stale = stale
        return stale
