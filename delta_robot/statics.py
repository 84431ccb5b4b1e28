"""The weight of the platform and the arms at the six drives (statics, by virtual work).

The generalised gravity force on the drive angles, tau_g = J^-T W for the platform's weight W
(J the actuator Jacobian at the pose, delta_robot.kinematics.actuator_jacobian) plus each
arm's own weight at half its length. The mock's plant takes it with the rig's true masses
(delta_robot.plant); the servo's gravity feed-forward with its own nominal ones
(``GravityFeedForward``): the form is shared, the numbers are not.
"""
from __future__ import annotations

import math

import numpy as np

from delta_robot.kinematics import FKError, ForwardKinematics, Geometry, actuator_jacobian

GRAVITY = 9.81
# gravity in the base frame U0: the base is on top with z pointing down to the platform,
# which hangs from the arms as in Delta robots (the seed shows no frame; see config)
DOWN = (0.0, 0.0, GRAVITY)


def inverse_jacobian(g: Geometry, pose: np.ndarray, q: np.ndarray) -> np.ndarray:
    """J^-1 at ``pose`` (mm, rad) and its angles ``q``: platform velocity (m/s, rad/s) per
    drive rate (rad/s)."""
    jac = actuator_jacobian(g, pose, q)         # rad per mm, rad per rad
    jac[:, :3] *= 1e3                           # rad per m
    return np.linalg.inv(jac)


def gravity_torques(g: Geometry, jinv: np.ndarray, q: np.ndarray, mass_kg: float,
                    arm_mass_kg: float, gravity: tuple[float, float, float] = DOWN
                    ) -> np.ndarray:
    """The generalised gravity force on each drive angle, N m (M q_ddot = tau + this): the
    platform's weight through J^-T, and each arm's at half its length (z_arm = (b cos q -
    l1 sin q) / 2, its horizontal part along the arm's direction zeta)."""
    gvec = np.asarray(gravity, dtype=float)
    weight = np.concatenate((mass_kg * gvec, np.zeros(3)))
    c, s = np.cos(g.zeta), np.sin(g.zeta)
    dr = 0.5e-3 * (-g.l1 * np.sin(q) + g.b * np.cos(q))
    dz = -0.5e-3 * (g.b * np.sin(q) + g.l1 * np.cos(q))
    return jinv.T @ weight + arm_mass_kg * (gvec[0] * dr * c + gvec[1] * dr * s + gvec[2] * dz)


class GravityFeedForward:
    """The drive torques that hold the platform and arms at the present angles: -tau_g at the
    pose the angles reach (a forward kinematics warm-started from the last), refreshed every
    ``period_s`` of control time, as the plant refreshes its own, with the masses given at
    that refresh. A pose the FK cannot reach keeps the last torques (counted in
    ``failures``)."""

    def __init__(self, g: Geometry, p0: np.ndarray, period_s: float = 0.02) -> None:
        self.g, self.period_s = g, period_s
        self.fk = ForwardKinematics(g, p0)
        self.tau = np.zeros(6)
        self.per_kg = np.zeros(6)     # the drive torques of one kilogram on the platform
        self.fresh = False            # refreshed by the last update
        self.since = math.inf
        self.failures = 0

    def reset(self) -> None:
        """From the next call on, computed afresh."""
        self.since = math.inf

    def update(self, dt: float, q: np.ndarray, mass_kg: float, arm_mass_kg: float
               ) -> np.ndarray:
        self.since += dt
        self.fresh = False
        if self.since >= self.period_s:
            self.since = 0.0
            try:
                pose = self.fk.solve(q)
            except FKError:
                self.failures += 1
                return self.tau
            jinv = inverse_jacobian(self.g, pose, q)
            self.per_kg = -gravity_torques(self.g, jinv, q, 1.0, 0.0)
            self.tau = mass_kg * self.per_kg - gravity_torques(self.g, jinv, q, 0.0, arm_mass_kg)
            self.fresh = True
        return self.tau
