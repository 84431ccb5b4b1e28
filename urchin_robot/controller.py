"""Joint controllers of the spikes (seed 001, section 5), vectorised over spikes (..., 3).

- PID with the gains of Table 5.1 (theta_1, theta_2: P = I = D = 10; d_3: P = 10000,
  I = 1000, D = 100), the derivative on the error rate (desired minus measured velocity),
  anti-windup by clamping the integral and by not integrating while the output saturates.
- Salisbury stiffness control (eq. 5.2): tau = J^T K_px J (q_d - q) + K_v (q_d_dot - q_dot),
  J the contact-point Jacobian, K_px a diagonal Cartesian stiffness in the spike frame, low
  along y so the stance feet comply with the ground; optional gravity compensation.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from nodekit.arrays import clip
from urchin_robot.dynamics import gravity
from urchin_robot.kinematics import contact_jacobian


@dataclass
class PidGains:
    kp: np.ndarray = field(default_factory=lambda: np.array([10.0, 10.0, 10000.0]))
    ki: np.ndarray = field(default_factory=lambda: np.array([10.0, 10.0, 1000.0]))
    kd: np.ndarray = field(default_factory=lambda: np.array([10.0, 10.0, 100.0]))
    integral_limit: np.ndarray = field(default_factory=lambda: np.array([0.2, 0.2, 0.005]))


class Pid:
    def __init__(self, gains: PidGains, limit: np.ndarray, n: int = 12) -> None:
        self.g, self.limit = gains, np.asarray(limit, dtype=float)
        self.integral = np.zeros((n, 3))

    def reset(self) -> None:
        self.integral[:] = 0.0

    def __call__(self, dt: float, q_d: np.ndarray, qd_d: np.ndarray, q: np.ndarray,
                 qd: np.ndarray) -> np.ndarray:
        e = q_d - q
        trial = self.integral + e * dt
        trial = clip(trial, -self.g.integral_limit, self.g.integral_limit)
        tau = self.g.kp * e + self.g.ki * trial + self.g.kd * (qd_d - qd)
        saturated = np.abs(tau) > self.limit
        # conditional integration: keep the old integral where the output saturates and
        # the error would drive it further
        keep = saturated & (np.sign(e) == np.sign(tau))
        self.integral = np.where(keep, self.integral, trial)
        return clip(tau, -self.limit, self.limit)


@dataclass
class StiffnessGains:
    k_px: np.ndarray = field(default_factory=lambda: np.array([2000.0, 200.0, 2000.0]))  # N/m
    k_v: np.ndarray = field(default_factory=lambda: np.array([10.0, 10.0, 100.0]))
    gravity_compensation: bool = False
    g: float = -9.807        # along the spike frame's y (down): see dynamics.gravity


class Stiffness:
    def __init__(self, gains: StiffnessGains, limit: np.ndarray, r: float, k: float) -> None:
        self.g, self.limit, self.r, self.k = gains, np.asarray(limit, dtype=float), r, k

    def reset(self) -> None:
        pass

    def joint_stiffness(self, q: np.ndarray) -> np.ndarray:
        jac = contact_jacobian(q, self.r, self.k)
        return np.swapaxes(jac, -1, -2) @ (self.g.k_px[:, None] * jac)   # J^T K J (eq. 5.1)

    def __call__(self, dt: float, q_d: np.ndarray, qd_d: np.ndarray, q: np.ndarray,
                 qd: np.ndarray) -> np.ndarray:
        tau = np.einsum('...ij,...j->...i', self.joint_stiffness(q), q_d - q) + \
            self.g.k_v * (qd_d - qd)                                       # eq. 5.2
        if self.g.gravity_compensation:
            tau = tau + gravity(q, self.g.g, self.k)
        return clip(tau, -self.limit, self.limit)
