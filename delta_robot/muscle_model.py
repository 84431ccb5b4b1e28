"""The McKibben muscle as a model: the forms the device and the servo's identified model share.

Static force, the Tondu-Lopez law (Tondu & Lopez, IEEE Control Systems 2000) expanded in the
contraction ratio eps (0 at rest length):

    F = pi r0^2 P [a (1 - k eps)^2 - b] = P (c0 + c1 eps + c2 eps^2),   F >= 0

(a = 3 / tan^2 alpha0, b = 1 / sin^2 alpha0, k the end-effect correction): linear in
(c0, c1, c2), so a recorded run identifies them by least squares (delta_robot.identification).
The braid rubbing on the bladder adds a friction force with pre-sliding hysteresis, the Dahl
model dF_f/dt = sigma (v - |v| F_f / F_c) (Dahl 1968), F_c growing with the pressure (Tondu
and Lopez observe friction proportional to P). The fields may be arrays: one value per muscle.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nodekit.arrays import clip


@dataclass(frozen=True)
class MuscleModel:
    c0: float                          # m^2: F / P at eps = 0
    c1: float                          # m^2
    c2: float                          # m^2
    friction_n: float                  # Coulomb level at zero pressure, N
    friction_per_bar: float            # + per bar of muscle pressure, N
    dahl_stiffness_n_per_m: float      # sigma: pre-sliding stiffness


def static_force(m: MuscleModel, pressure_pa: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """F (N, >= 0: a muscle only pulls)."""
    return np.maximum(pressure_pa * (m.c0 + eps * (m.c1 + eps * m.c2)), 0.0)


def pressure_for_force(m: MuscleModel, force_n: np.ndarray, eps: np.ndarray,
                       p_max_pa: float) -> np.ndarray:
    """Inverse of :func:`static_force` in the pressure (Pa), clipped to [0, p_max]."""
    gain = m.c0 + eps * (m.c1 + eps * m.c2)
    return clip(force_n / np.maximum(gain, 1e-9), 0.0, p_max_pa)


class DahlFriction:
    """Friction force of N muscles (N), opposing the muscle's lengthening velocity."""

    def __init__(self, n: int, m: MuscleModel) -> None:
        self.m = m
        self.force = np.zeros(n)

    def step(self, dt: float, velocity_m_s: np.ndarray, pressure_pa: np.ndarray) -> np.ndarray:
        m = self.m
        fc = np.maximum(m.friction_n + m.friction_per_bar * pressure_pa * 1e-5, 1e-6)
        # exact for constant v over the step: F -> F_ss + (F - F_ss) exp(-sigma |v| dt / Fc)
        v = velocity_m_s
        f_ss = fc * np.sign(v)
        decay = np.exp(-m.dahl_stiffness_n_per_m * np.abs(v) * dt / fc)
        self.force = f_ss + (self.force - f_ss) * decay
        return self.force
