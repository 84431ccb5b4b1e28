"""Proportional pressure valve (0-10 V -> 0-p_max): its static map, then first order behind a
transport delay.

The static map of a real proportional valve: a dead zone at the bottom of the command range
(below ``dead_zone_v`` the output stays at 0; the rest of the range is stretched over the
pressure range), its own gain (``gain``: output at 10 V over p_max, unit to unit), the supply
pressure's fluctuation passed on (``supply_scale``, devices.supply), and hysteresis: the
output follows the command through a play operator of half-width ``hysteresis_pa`` (a
valve datasheet's "hysteresis 0.5 % FS"). Commands outside 0-10 V are clipped by the valve
electronics (and counted by the plant).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from nodekit.arrays import clip


@dataclass
class ValveParams:
    p_max_pa: float = 6e5
    time_constant_s: float = 0.012     # valve + muscle volume filling
    delay_s: float = 0.002
    u_max_v: float = 10.0
    dead_zone_v: float = 0.1           # 1 % of the range
    gain: float = 1.0                  # pressure at 10 V over p_max
    hysteresis_pa: float = 1000.0      # half-width: 0.17 % of 6 bar


class ValveMap:
    """The static part of N valves (each its own ValveParams): voltages -> commanded pressure."""

    def __init__(self, params: list[ValveParams]) -> None:
        self.u_max = np.array([p.u_max_v for p in params])
        self.dead = np.array([p.dead_zone_v for p in params])
        self.full = np.array([p.p_max_pa * p.gain for p in params])
        self.hyst = np.array([p.hysteresis_pa for p in params])
        self.play: np.ndarray | None = None

    def pressure(self, u_v: np.ndarray, supply_scale: float = 1.0) -> np.ndarray:
        u = clip(u_v, 0.0, self.u_max)
        live = np.maximum(u - self.dead, 0.0) / (self.u_max - self.dead)
        target = live * self.full * supply_scale
        if self.play is None:
            self.play = target.copy()
        self.play = clip(self.play, target - self.hyst, target + self.hyst)
        return self.play

    def voltage_for(self, pressure_pa: np.ndarray) -> np.ndarray:
        """The voltages whose (hysteresis-free) output is ``pressure_pa``."""
        live = np.clip(pressure_pa / self.full, 0.0, 1.0)
        return np.where(live > 0.0, self.dead + live * (self.u_max - self.dead), 0.0)


class ValveBank:
    """The dynamic part: a commanded pressure through the dead time and the first-order lag
    (the numpy reference of the compiled drive step)."""

    def __init__(self, n: int, p: ValveParams, dt: float,
                 time_constants_s: np.ndarray | None = None) -> None:
        self.p, self.dt = p, dt
        self.pressure = np.zeros(n)
        tau = np.full(n, p.time_constant_s) if time_constants_s is None else time_constants_s
        self.a = dt / (tau + dt)
        self._queue: deque[np.ndarray] = deque([np.zeros(n)] * max(int(round(p.delay_s / dt)), 1))

    def step(self, p_cmd: np.ndarray) -> np.ndarray:
        self._queue.append(np.array(p_cmd, dtype=float))
        target = self._queue.popleft()
        self.pressure += self.a * (target - self.pressure)
        return self.pressure
