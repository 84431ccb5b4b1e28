"""Recurring events reported once per period, with how many happened in between.

A watchdog that trips and recovers many times a second, or a sensor that drops out every few
seconds, would bury everything else in the log; :class:`ReportThrottle` lets the first event
through, counts the ones that follow within ``period_s``, and lets the next one through
after that with the count (``... (7 more since the last report)``).
"""
from __future__ import annotations

import time
from typing import Callable


class ReportThrottle:
    def __init__(self, period_s: float = 10.0,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.period_s, self._clock = period_s, clock
        self._last: dict[str, float] = {}
        self._suppressed: dict[str, int] = {}

    def due(self, key: str) -> int | None:
        """None: keep this event quiet (it is counted); else report it now, the value being
        the number of events of ``key`` kept quiet since the last report."""
        now = self._clock()
        last = self._last.get(key)
        if last is not None and now - last < self.period_s:
            self._suppressed[key] = self._suppressed.get(key, 0) + 1
            return None
        self._last[key] = now
        return self._suppressed.pop(key, 0)

    @staticmethod
    def suffix(suppressed: int) -> str:
        return f' ({suppressed} more since the last report)' if suppressed else ''
