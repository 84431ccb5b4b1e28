"""The rolling kick (seed 001, "Spike dynamics for rolling"): one spike extends with the
actuator force F and rolls the body about its contact. With a the roll angle and d the
spike extension:
    a_ddot = (-m g (d + R) cos a - 2 m d_dot a_dot (d + R)) / (I + m (d + R)^2)
    d_ddot = (F + m a_dot^2 (d + R) - m g sin a) / m
integrated with scipy's solve_ivp (RK45)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp


@dataclass(frozen=True)
class RollParams:
    mass: float = 0.06           # the spike's moving mass (prism + cylinder), kg
    inertia: float = 2e-3        # body about the contact, kg m^2
    radius: float = 0.1          # R: shell radius + spike base
    g: float = 9.807
    stroke: float = 0.04         # the kick ends at full extension


def roll_rhs(p: RollParams, force: float):
    def f(_t: float, s: np.ndarray) -> np.ndarray:
        a, ad, d, dd = s
        lever = d + p.radius
        add = (-p.mass * p.g * lever * np.cos(a) - 2 * p.mass * dd * ad * lever) / (
            p.inertia + p.mass * lever ** 2)
        ddd = (force + p.mass * ad ** 2 * lever - p.mass * p.g * np.sin(a)) / p.mass
        return np.array([ad, add, dd, ddd])
    return f


def kick(p: RollParams, force: float, a0: float = np.pi / 2, duration: float = 0.5
         ) -> tuple[np.ndarray, np.ndarray]:
    """(t, state [a, a_dot, d, d_dot]) of a kick from rest at angle a0 until the spike is
    fully extended (or ``duration``)."""
    def extended(_t, s):
        return s[2] - p.stroke
    extended.terminal = True
    sol = solve_ivp(roll_rhs(p, force), (0.0, duration), [a0, 0.0, 0.0, 0.0],
                    events=extended, max_step=1e-3, rtol=1e-8, atol=1e-10)
    return sol.t, sol.y.T
