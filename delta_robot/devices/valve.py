"""Proportional pressure valve (0-10 V -> 0-p_max), first order with a transport delay.

Commands outside 0-10 V are clipped by the valve electronics (and counted by the plant).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np


@dataclass
class ValveParams:
    p_max_pa: float = 6e5
    time_constant_s: float = 0.012     # valve + muscle volume filling
    delay_s: float = 0.002
    u_max_v: float = 10.0


class ValveBank:
    def __init__(self, n: int, p: ValveParams, dt: float) -> None:
        self.p, self.dt = p, dt
        self.pressure = np.zeros(n)
        self._queue: deque[np.ndarray] = deque([np.zeros(n)] * max(int(round(p.delay_s / dt)), 1))

    def step(self, u_v: np.ndarray) -> np.ndarray:
        u = np.clip(u_v, 0.0, self.p.u_max_v)
        self._queue.append(u / self.p.u_max_v * self.p.p_max_pa)
        target = self._queue.popleft()
        a = self.dt / (self.p.time_constant_s + self.dt)
        self.pressure += a * (target - self.pressure)
        return self.pressure
