"""The payload the servo was not told of, estimated from its own position integral: an
adaptive gravity term (the seed's outlook: "adaptive control ... to compensate").

A mass m on the platform adds m * w(q) to the torque the drives must hold, w the weight of
one kilogram at the drives at the present pose (delta_robot.statics). The integral learns
that torque at one pose and has to learn it again as the pose moves, which lags the moves
in proportion to their speed. So the integral's component along w is moved, at a rate, into
one number, the estimated mass, whose torque m w(q) then follows the pose at once; the sum
of the two torques is unchanged at each transfer, so nothing jumps.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class PayloadEstimate:
    kg: float = 0.0

    def reset(self) -> None:
        self.kg = 0.0

    def transfer(self, dt: float, integral: np.ndarray, per_kg: np.ndarray, scale: float,
                 limit: float, rate_per_s: float, low_kg: float, high_kg: float) -> None:
        """Move ``rate_per_s * dt`` of the component of ``integral`` (N m, in place, at most
        ``limit`` each) along ``scale * per_kg`` (N m per kg at the drives) into ``kg``, kept
        within ``low_kg`` .. ``high_kg``."""
        w = scale * per_kg
        ww = float(w @ w)
        if rate_per_s <= 0.0 or ww <= 1e-12:
            return
        seen = float(w @ integral) / ww
        kg = min(max(self.kg + min(rate_per_s * dt, 1.0) * seen, low_kg), high_kg)
        integral -= (kg - self.kg) * w
        np.clip(integral, -limit, limit, out=integral)
        self.kg = kg
