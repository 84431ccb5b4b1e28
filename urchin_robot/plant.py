"""The twelve spikes as the mock hardware simulates them.

Per spike: D(q) q_ddot + C(q, q_dot) q_dot + g(q) = tau + J^T F_contact - friction, with D, C,
g of dynamics.py plus the actuators' reflected inertia (a geared motor per revolute joint, a
pneumatic cylinder on d_3) and viscous damping: the seed's links alone (1e-15 kg m^2 about
theta_1 at theta_2 = 0) cannot be driven by a sampled controller with the gains of Table 5.1,
so the actuator inertia is what the loop sees. Gravity along the spike frame's +y (down).
Ground: a plane at y = ground_y in each lower spike's frame, moved by the body's sinking:
the body settles until its stance feet carry its weight (massless body, first-order height
response); a foot below the plane gets a spring-damper normal force and Coulomb-limited
tangential
stick at the touchdown point (a stance foot does not slip unless the friction cone is left).
The body is massless and slides on its stance feet: it moves until the net tangential
ground force vanishes, which is the body odometry. Integration: semi-implicit Euler with
the damping implicit, at the physics step (1 kHz or faster).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from urchin_robot.dynamics import coriolis_times_qdot, gravity, inertia
from urchin_robot.kinematics import (D3_LIMITS, K_PRISM, N_SPIKES, R_CONTACT, contact,
                                     contact_jacobian, spike_frames)


@dataclass
class PlantParams:
    actuator_inertia: np.ndarray = field(default_factory=lambda: np.array([0.05, 0.05, 1.0]))
    damping: np.ndarray = field(default_factory=lambda: np.array([0.2, 0.2, 200.0]))
    torque_limit: np.ndarray = field(default_factory=lambda: np.array([5.0, 5.0, 200.0]))
    ground_y: float = 3 * np.sqrt(3) * 1e-2 - 0.0002  # the stance feet press in
    ground_stiffness: float = 5000.0                   # N/m
    ground_damping: float = 20.0                       # N s/m
    friction_coefficient: float = 0.8
    body_weight_n: float = 3.0                         # carried by the stance feet
    settle_rate: float = 50.0                          # 1/s, the body height's response
    r_s: float = 0.1
    r: float = R_CONTACT
    k: float = K_PRISM
    g: float = 9.807


class SpikePlant:
    def __init__(self, p: PlantParams, q0: np.ndarray, dt: float) -> None:
        self.p, self.dt = p, dt
        self.q = np.array(q0, dtype=float).reshape(N_SPIKES, 3)
        self.qd = np.zeros((N_SPIKES, 3))
        self.tau = np.zeros((N_SPIKES, 3))
        self.force = np.zeros((N_SPIKES, 3))
        self.frames = spike_frames(p.r_s)
        self.lower = np.arange(N_SPIKES) < 6
        self.anchor = np.full((N_SPIKES, 3), np.nan)   # where a stance foot stuck
        self.odometry = np.zeros(2)                    # body x, y in the start frame (m)
        self.sink = 0.0                                # body height change (m, down > 0)
        self.body_velocity = np.zeros(2)
        self.clipped = 0

    def contact_forces(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        p = self.p
        f = np.zeros_like(x)
        depth = x[:, 1] - (p.ground_y - self.sink)
        touching = self.lower & (depth > 0)
        self.anchor[~touching] = np.nan
        new = touching & np.isnan(self.anchor[:, 0])
        self.anchor[new] = x[new]
        fn = np.where(touching, p.ground_stiffness * depth + p.ground_damping * v[:, 1], 0.0)
        fn = np.maximum(fn, 0.0)
        f[:, 1] = -fn                                   # pushes the foot up (-y)
        # tangential stick: a spring to the touchdown point, limited by friction
        for axis_ in (0, 2):
            ft = -p.ground_stiffness * np.nan_to_num(x[:, axis_] - self.anchor[:, axis_]) \
                - p.ground_damping * v[:, axis_]
            f[:, axis_] = np.where(touching, ft, 0.0)
        tang = np.hypot(f[:, 0], f[:, 2])
        scale = np.where(tang > p.friction_coefficient * fn,
                         p.friction_coefficient * fn / np.maximum(tang, 1e-12), 1.0)
        slipping = touching & (scale < 1.0)
        self.anchor[slipping] = x[slipping]             # a slipping foot re-anchors
        f[:, 0] *= scale
        f[:, 2] *= scale
        # the body sinks until its stance feet carry its weight (massless, first order)
        self.sink += self.dt * p.settle_rate * (p.body_weight_n - fn.sum()) / p.ground_stiffness
        self.sink = min(max(self.sink, -0.02), 0.02)
        return f

    def step(self, tau: np.ndarray, body_velocity: np.ndarray | None = None) -> None:
        """Advance by dt with joint torques/forces tau (12, 3). ``body_velocity`` (m/s, body
        frame): the ground moves under the body (the anchors of the stance feet move)."""
        p = self.p
        lim = p.torque_limit
        if np.any(np.abs(tau) > lim):
            self.clipped += 1
        self.tau = np.clip(tau, -lim, lim)
        x = contact(self.q, p.r, p.k)
        jac = contact_jacobian(self.q, p.r, p.k)
        v = np.einsum('nij,nj->ni', jac, self.qd)
        self.force = self.contact_forces(x, v)
        ext = np.einsum('nji,nj->ni', jac, self.force)        # J^T F
        m = inertia(self.q) + p.actuator_inertia
        rhs = self.tau + ext - coriolis_times_qdot(self.q, self.qd) - gravity(self.q, -p.g)
        # implicit in the damping: (m + dt c) qd+ = m qd + dt rhs
        self.qd = (m * self.qd + self.dt * rhs) / (m + self.dt * p.damping)
        self.q += self.dt * self.qd
        lo, hi = D3_LIMITS
        hit = (self.q[:, 2] < lo) | (self.q[:, 2] > hi)
        if hit.any():
            self.q[:, 2] = np.clip(self.q[:, 2], lo, hi)
            self.qd[hit, 2] = 0.0
        self._odometry(x + self.dt * v)

    def _odometry(self, x: np.ndarray) -> None:
        """The body (massless, free to slide on its stance feet) moves until the net
        tangential ground force vanishes: the stance anchors shift by the feet's mean
        deflection (body frame, horizontal), and the body by the opposite. What remains of
        each foot's deflection is its own compliance or slip."""
        stance = self.lower & ~np.isnan(self.anchor[:, 0])
        shift = np.zeros(3)
        if stance.any():
            rot = self.frames[:, :3, :3]
            defl = np.einsum('nij,nj->ni', rot[stance], x[stance] - self.anchor[stance])
            shift[:2] = defl[:, :2].mean(axis=0)
            self.anchor[stance] += np.einsum('nji,j->ni', rot[stance], shift)
        self.body_velocity = -shift[:2] / self.dt
        self.odometry -= shift[:2]
