"""DC motor with its position drive (the mock of a servo amplifier in position mode).

J phi_ddot = tau - b phi_dot - tau_c sign(phi_dot), tau = sat(kp (phi_cmd - phi) +
kd (omega_cmd - phi_dot)); Coulomb friction with stiction (the motor stays put while the
drive torque is below tau_c). Semi-implicit Euler at the simulation step. The encoder
quantises the angle to counts_per_rev.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class MotorParams:
    inertia: float = 2e-6          # kg m^2 (rotor + drum, reflected)
    viscous: float = 1e-6          # N m s/rad
    coulomb: float = 2e-4          # N m
    kp: float = 0.05               # N m/rad   (drive position gain: 25 Hz servo)
    kd: float = 6e-4               # N m s/rad (drive velocity gain: about critical damping)
    torque_limit: float = 0.2      # N m
    counts_per_rev: int = 4096 * 4  # quadrature encoder


class MotorBank:
    """N motors simulated together (vectorised)."""

    def __init__(self, n: int, p: MotorParams) -> None:
        self.p = p
        self.phi = np.zeros(n)
        self.omega = np.zeros(n)
        self.tau = np.zeros(n)

    def step(self, dt: float, phi_cmd: np.ndarray, omega_cmd: np.ndarray,
             enabled: bool = True) -> None:
        p = self.p
        if enabled:
            tau = p.kp * (phi_cmd - self.phi) + p.kd * (omega_cmd - self.omega)
            tau = np.clip(tau, -p.torque_limit, p.torque_limit)
        else:
            tau = -p.kd * self.omega                      # drive off: dynamic braking
        self.tau = tau
        net = tau - p.viscous * self.omega
        moving = np.abs(self.omega) > 1e-6
        stick = ~moving & (np.abs(net) <= p.coulomb)
        net = np.where(moving, net - p.coulomb * np.sign(self.omega),
                       net - p.coulomb * np.sign(net))
        omega_new = self.omega + dt * net / p.inertia
        # friction cannot reverse the motion within a step
        crossed = moving & (np.sign(omega_new) != np.sign(self.omega))
        omega_new = np.where(crossed | stick, 0.0, omega_new)
        self.omega = omega_new
        self.phi = self.phi + dt * self.omega

    def encoder(self) -> np.ndarray:
        q = 2.0 * np.pi / self.p.counts_per_rev
        return np.round(self.phi / q) * q
