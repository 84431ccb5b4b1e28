"""Tendon-sheath transmission between motor side and distal side of a wire pair.

Model: backlash-like hysteresis (the play operator), the form in which Do, Tjahjowidodo,
Lau and Phee (the seed authors' group, 2014-2015) model the tendon-sheath mechanisms of this
family of surgical robots for control: the distal end does
not move until the proximal displacement has taken up the slack and the friction-stretched
tendon, half-width ``backlash_mm``; past it the distal end follows with the transmission
``gain`` (< 1: tendon elongation under the friction-raised tension). A first-order lag
``tau_s`` smooths the distal response (tendon compliance against the section's stiffness).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class TendonSheathParams:
    backlash_mm: float = 0.1
    gain: float = 0.96
    tau_s: float = 0.01


class TendonSheath:
    """Vectorised over pairs: proximal displacement x_p (mm) -> distal x_d (mm)."""

    def __init__(self, n: int, p: TendonSheathParams) -> None:
        self.p = p
        self.play = np.zeros(n)           # output of the play operator
        self.x_d = np.zeros(n)

    def step(self, dt: float, x_p: np.ndarray) -> np.ndarray:
        # two pairs: plain floats (numpy costs more than the arithmetic here)
        p = self.p
        b, g = p.backlash_mm, p.gain
        a = 1.0 if p.tau_s <= 0 else min(1.0, dt / p.tau_s)
        play, xd = self.play.tolist(), self.x_d.tolist()
        for i, x in enumerate(x_p):
            y = play[i]
            y = x - b if y < x - b else (x + b if y > x + b else y)    # the play operator
            play[i] = y
            xd[i] += a * (g * y - xd[i])
        self.play, self.x_d = np.array(play), np.array(xd)
        return self.x_d
