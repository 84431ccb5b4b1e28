"""The optical tracker (an NDI Polaris-class IR camera) as a device model.

Samples the markers at ``rate_hz`` (<= 60 Hz), delivers each frame ``latency_s`` after
capture, with isotropic Gaussian noise ``noise_mm`` on every marker, and drops markers out:
a dropout starts with probability ``dropout_prob`` per frame and lasts ``dropout_s``.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np


@dataclass
class TrackerParams:
    rate_hz: float = 60.0
    latency_s: float = 0.015
    noise_mm: float = 0.05
    dropout_prob: float = 0.002
    dropout_s: float = 0.2


class OpticalTracker:
    def __init__(self, p: TrackerParams, seed: int = 0) -> None:
        if not 0.0 < p.rate_hz <= 60.0:
            raise ValueError(f'tracker rate must be in (0, 60] Hz, got {p.rate_hz}')
        self.p = p
        self.rng = np.random.default_rng(seed)
        self._queue: deque[tuple[float, float, np.ndarray]] = deque()
        self._next_capture = 0.0
        self._dropout_until = -1.0

    def capture_due(self, t: float) -> bool:
        return t >= self._next_capture

    def capture(self, t: float, markers: np.ndarray) -> None:
        """Capture the true marker positions at time t (call when capture_due)."""
        self._next_capture = max(self._next_capture + 1.0 / self.p.rate_hz, t)
        m = markers + self.rng.normal(0.0, self.p.noise_mm, markers.shape)
        if t >= self._dropout_until and self.rng.random() < self.p.dropout_prob:
            self._dropout_until = t + self.p.dropout_s
        if t < self._dropout_until:
            m[self.rng.integers(0, len(m))] = np.nan      # one marker occluded
        self._queue.append((t + self.p.latency_s, t, m))

    def delivered(self, t: float) -> list[tuple[float, np.ndarray]]:
        """Frames whose latency has elapsed by time t: [(capture time, markers)]."""
        out = []
        while self._queue and self._queue[0][0] <= t:
            _, tc, m = self._queue.popleft()
            out.append((tc, m))
        return out
