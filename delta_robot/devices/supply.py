"""The compressed-air supply as the valves see it: a slow drift and a ripple.

The relative deviation of the supply pressure that reaches the muscles, 1 + drift(t) +
ripple sin(2 pi f t + phase): the drift an Ornstein-Uhlenbeck process (SD ``drift_sd``,
correlation time ``drift_tau_s``: the compressor's pressure band and the line's load), the
ripple the compressor's and regulator's pulsation. The regulators' rejection is folded into
the amplitudes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nodekit.tolerance import Wander


@dataclass
class SupplyParams:
    drift_sd: float = 0.02             # relative, 1 sigma
    drift_tau_s: float = 20.0
    ripple: float = 0.003              # relative amplitude
    ripple_hz: float = 1.7


class Supply:
    def __init__(self, p: SupplyParams, rng: np.random.Generator) -> None:
        self.p = p
        self.drift = Wander(p.drift_sd, p.drift_tau_s, rng)
        self.phase = float(rng.uniform(0.0, 2.0 * math.pi))
        self.t = 0.0

    def step(self, dt: float) -> float:
        """The supply scale after dt (s)."""
        self.t += dt
        return 1.0 + float(self.drift.step(dt)[0]) + self.p.ripple * math.sin(
            2.0 * math.pi * self.p.ripple_hz * self.t + self.phase)
