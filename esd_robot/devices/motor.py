"""DC motor with its position drive (the mock of a servo amplifier in position mode).

J phi_ddot = tau + tau_ext - b phi_dot - tau_c sign(phi_dot), tau = sat(kp (phi_cmd - phi) +
kd (omega_cmd - phi_dot)), tau_ext the load from outside (a tip pressed into tissue);
``tau`` is the drive's torque (its current: the effort it reports); Coulomb friction with
stiction (the motor stays put while the drive torque is below tau_c). Semi-implicit Euler at
the simulation step. The encoder quantises the angle to counts_per_rev.
"""
from __future__ import annotations

import math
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

    def advance(self, dt: float, phi: list[float], om: list[float], cmd: list[float],
                ocmd: list[float], enabled: bool, load: list[float] | None) -> list[float]:
        """One step on the angles ``phi`` and speeds ``om`` as lists, in place; returns the
        drive torques. A handful of motors: plain floats, ten times cheaper than numpy on
        5-vectors (ArmModel.substeps keeps the lists across its substeps)."""
        p = self.p
        k = dt / p.inertia
        kp, kd, lim, visc, coul = p.kp, p.kd, p.torque_limit, p.viscous, p.coulomb
        taus = [0.0] * len(phi)
        ext = load if load is not None else [0.0] * len(phi)
        for i in range(len(phi)):
            o = om[i]
            if enabled:
                tau = kp * (cmd[i] - phi[i]) + kd * (ocmd[i] - o)
                tau = lim if tau > lim else (-lim if tau < -lim else tau)
            else:
                tau = -kd * o                              # drive off: dynamic braking
            taus[i] = tau
            net = tau + ext[i] - visc * o
            if abs(o) > 1e-6:                              # Coulomb against the motion,
                new = o + k * (net - (coul if o > 0.0 else -coul))
                if new * o < 0.0:                          # which it cannot reverse
                    new = 0.0
            elif abs(net) <= coul:                         # stiction: stays put
                new = 0.0
            else:
                new = o + k * (net - math.copysign(coul, net))
            om[i] = new
            phi[i] += dt * new
        return taus

    def encoder(self) -> np.ndarray:
        q = 2.0 * np.pi / self.p.counts_per_rev
        return np.round(self.phi / q) * q
