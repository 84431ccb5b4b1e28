"""McKibben pneumatic muscle: the Tondu-Lopez static force model with Dahl friction.

Static force (Tondu & Lopez, IEEE Control Systems 2000):
    F = pi r0^2 P [a (1 - k eps)^2 - b],  a = 3 / tan^2(alpha0),  b = 1 / sin^2(alpha0)
with eps the contraction ratio (0 at rest length) and k the end-effect correction. The braid
rubbing on the bladder adds a friction force with pre-sliding hysteresis, modelled with the
Dahl model dF_f/dt = sigma (v - |v| F_f / F_c) (Dahl 1968), F_c growing with the pressure
(Tondu-Lopez observe friction proportional to P). It is what makes the largest errors come at
direction reversals (seed 002, section 4.1).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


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

    def __post_init__(self) -> None:
        self.a = 3.0 / math.tan(math.radians(self.braid_angle_deg)) ** 2
        self.b = 1.0 / math.sin(math.radians(self.braid_angle_deg)) ** 2
        self.area = math.pi * self.radius_m ** 2


def static_force(p: MuscleParams, pressure_pa: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """Tondu-Lopez force (N, >= 0: a muscle only pulls)."""
    x = 1.0 - p.k * eps
    return np.maximum(p.area * pressure_pa * (p.a * x * x - p.b), 0.0)


def pressure_for_force(p: MuscleParams, force_n: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """Inverse of :func:`static_force` in the pressure (Pa), clipped to [0, p_max]."""
    gain = p.area * (p.a * (1.0 - p.k * eps) ** 2 - p.b)
    return np.clip(force_n / np.maximum(gain, 1e-9), 0.0, p.p_max_pa)


class DahlFriction:
    """Friction force of N muscles (N), opposing the muscle's lengthening velocity."""

    def __init__(self, n: int, p: MuscleParams) -> None:
        self.p = p
        self.force = np.zeros(n)

    def step(self, dt: float, velocity_m_s: np.ndarray, pressure_pa: np.ndarray) -> np.ndarray:
        fc = np.maximum(self.p.friction_n + self.p.friction_per_bar * pressure_pa * 1e-5, 1e-6)
        sigma = self.p.dahl_stiffness_n_per_m
        # exact for constant v over the step: F -> F_ss + (F - F_ss) exp(-sigma |v| dt / Fc)
        v = velocity_m_s
        f_ss = fc * np.sign(v)
        decay = np.exp(-sigma * np.abs(v) * dt / fc)
        self.force = f_ss + (self.force - f_ss) * decay
        return self.force
