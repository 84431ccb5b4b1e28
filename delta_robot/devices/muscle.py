"""McKibben pneumatic muscle, the device: its physical parameters (braid, radius, friction).

The forms (Tondu-Lopez static force, Dahl braid friction) are delta_robot.muscle_model's;
this is one muscle as built, ``model()`` its coefficients. The braid friction is what makes
the largest errors come at direction reversals (seed 002, section 4.1).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from delta_robot.muscle_model import MuscleModel


@dataclass
class MuscleParams:
    rest_length_m: float = 0.40
    radius_m: float = 0.010           # initial (braid) radius r0
    braid_angle_deg: float = 23.0     # alpha0
    k: float = 1.25                   # end-effect correction
    p_max_pa: float = 6e5             # supply pressure
    friction_n: float = 3.0           # Coulomb level at zero pressure, N
    friction_per_bar: float = 3.0     # + per bar of muscle pressure, N
    dahl_stiffness_n_per_m: float = 3e5   # sigma: pre-sliding stiffness

    def model(self) -> MuscleModel:
        """F = pi r0^2 P [a (1 - k eps)^2 - b] as P (c0 + c1 eps + c2 eps^2)."""
        a = 3.0 / math.tan(math.radians(self.braid_angle_deg)) ** 2
        b = 1.0 / math.sin(math.radians(self.braid_angle_deg)) ** 2
        area = math.pi * self.radius_m ** 2
        return MuscleModel(area * (a - b), -2.0 * area * a * self.k, area * a * self.k ** 2,
                           self.friction_n, self.friction_per_bar, self.dahl_stiffness_n_per_m)
