"""Sample windows and the period statistics of a fixed-rate loop (pure numpy,
allocation-free per sample)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PeriodSummary:
    count: int
    rate_hz: float
    p50_s: float
    p99_s: float
    max_s: float
    overruns: int          # ticks whose callback took longer than the nominal period
    late: int              # periods longer than 1.5 x nominal (a missed tick)


class PercentileWindow:
    """The last ``size`` samples of a quantity (a ring buffer), for percentiles."""

    def __init__(self, size: int = 4096) -> None:
        self._buf = np.zeros(size)
        self.count = 0

    def add(self, x: float) -> None:
        self._buf[self.count % self._buf.size] = x
        self.count += 1

    def values(self) -> np.ndarray:
        """The samples held (unordered once the window has wrapped)."""
        return self._buf[:min(self.count, self._buf.size)]

    def percentiles(self, qs: list[float]) -> np.ndarray | None:
        v = self.values()
        return np.percentile(v, qs) if v.size else None


class PeriodStats:
    """Ring buffer of the last ``window`` tick periods and callback durations."""

    def __init__(self, nominal_period_s: float, window: int = 2048) -> None:
        if nominal_period_s <= 0.0:
            raise ValueError('nominal period must be positive')
        self.nominal = nominal_period_s
        self._periods = PercentileWindow(window)
        self._last: float | None = None
        self.count = 0
        self.overruns = 0
        self.late = 0

    def tick(self, now_s: float, callback_duration_s: float = 0.0) -> None:
        if self._last is not None:
            period = now_s - self._last
            self._periods.add(period)
            if period > 1.5 * self.nominal:
                self.late += 1
        self._last = now_s
        self.count += 1
        if callback_duration_s > self.nominal:
            self.overruns += 1

    def summary(self) -> PeriodSummary:
        p = self._periods.values()
        if p.size == 0:
            return PeriodSummary(self.count, 0.0, 0.0, 0.0, 0.0, self.overruns, self.late)
        p50, p99 = np.percentile(p, [50.0, 99.0])
        mean = float(np.mean(p))        # 0 when every sample came with one stamp
        return PeriodSummary(self.count, 1.0 / mean if mean > 0 else 0.0, float(p50), float(p99),
                             float(np.max(p)), self.overruns, self.late)
