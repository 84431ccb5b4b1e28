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
the damping implicit, at the physics step (1 kHz or faster). A robot as built: each spike
its own link masses and actuator inertia and damping (``units``: drawn around the nominal
ones, TOLERANCE); the controller's gravity model keeps the nominal links.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from nodekit.tolerance import drawn
from urchin_robot import dynamics
from urchin_robot.kinematics import D3_LIMITS, K_PRISM, N_SPIKES, R_CONTACT, spike_frames
from urchin_robot.spike_step import UNIT_COLUMNS, spike_step


@dataclass
class SpikeUnit:
    """One spike as built: its links (the script's: urchin_robot.dynamics) and the
    scale of its actuators' inertia and damping (1: the plant's nominal)."""
    m_prism: float = dynamics.M_PRISM
    m_cylinder: float = dynamics.M_CYL
    c_prism: float = dynamics.C_PRISM
    inertia_scale: float = 1.0
    damping_scale: float = 1.0


# the unit-to-unit spread (1 sigma, relative) of the spikes, drawn per run
TOLERANCE = {'m_prism': 0.05, 'm_cylinder': 0.05, 'c_prism': 0.03, 'inertia_scale': 0.10,
             'damping_scale': 0.20}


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
    spikes: tuple[SpikeUnit, ...] = ()      # the 12 as built; empty: every one nominal

    def units(self, rng: np.random.Generator, scale: float = 1.0) -> PlantParams:
        """The robot as built: each spike drawn around the nominal one."""
        return dataclasses.replace(self, spikes=tuple(
            drawn(SpikeUnit(), TOLERANCE, rng, scale) for _ in range(N_SPIKES)))


class SpikePlant:
    """The twelve spikes, stepped together. ``q``, ``qd`` are (12, 3) per spike and joint
    (views of joint-major arrays)."""

    def __init__(self, p: PlantParams, q0: np.ndarray, dt: float) -> None:
        self.p, self.dt = p, dt
        self._q = np.ascontiguousarray(np.array(q0, dtype=float).reshape(N_SPIKES, 3).T)
        self._qd = np.zeros((3, N_SPIKES))
        self.tau = np.zeros((N_SPIKES, 3))
        self.force = np.zeros((N_SPIKES, 3))
        self.frames = spike_frames(p.r_s)
        self.lower = np.arange(N_SPIKES) < 6
        # the stance feet: in contact, and the point where each stuck (x, z in its frame)
        self.in_contact = np.zeros(N_SPIKES, dtype=bool)
        self.anchor_x = np.zeros(N_SPIKES)
        self.anchor_z = np.zeros(N_SPIKES)
        rot = self.frames[:, :3, :3]          # spike frame -> body frame, per spike
        self._rot = np.ascontiguousarray(rot)
        lo, hi = D3_LIMITS
        ai, c = np.asarray(p.actuator_inertia, float), np.asarray(p.damping, float)
        self._consts = np.array([p.r, p.k, p.ground_y, p.ground_stiffness, p.ground_damping,
                                 p.friction_coefficient, p.settle_rate, p.body_weight_n, p.g,
                                 lo, hi])
        self._units = np.zeros((N_SPIKES, UNIT_COLUMNS))
        for i, u in enumerate(p.spikes or [SpikeUnit()] * N_SPIKES):
            self._units[i] = [*(ai * u.inertia_scale), *(c * u.damping_scale), u.m_prism,
                              u.m_cylinder, u.c_prism]
        self.odometry = np.zeros(2)                    # body x, y in the start frame (m)
        self.sink = 0.0                                # body height change (m, down > 0)
        self.body_velocity = np.zeros(2)
        self.clipped = 0
        # compile (or load the compiled) step now, on copies: not in the first physics step
        spike_step(self._q.copy(), self._qd.copy(), np.zeros((3, N_SPIKES)),
                   self.anchor_x.copy(), self.anchor_z.copy(), self.in_contact.copy(),
                   self.force.copy(), self.lower, self._rot, dt, 0.0, self._consts,
                   self._units)

    @property
    def q(self) -> np.ndarray:
        return self._q.T

    @property
    def qd(self) -> np.ndarray:
        return self._qd.T

    @property
    def anchor(self) -> np.ndarray:
        """Where each stance foot stuck (12, 3; NaN for a foot in the air)."""
        a = np.full((N_SPIKES, 3), np.nan)
        c = self.in_contact
        a[c, 0], a[c, 2] = self.anchor_x[c], self.anchor_z[c]
        a[c, 1] = self.p.ground_y - self.sink
        return a

    def step(self, tau: np.ndarray, body_velocity: np.ndarray | None = None) -> None:
        """Advance by dt with joint torques/forces tau (12, 3): urchin_robot.spike_step, the
        dynamics of dynamics.py and the contact of kinematics.py written out per spike and
        compiled (numba); test/test_urchin_spike_step.py checks it against those modules'
        functions."""
        p = self.p
        lim = p.torque_limit
        clipped = np.minimum(np.maximum(tau, -lim), lim)
        if not np.array_equal(clipped, tau):
            self.clipped += 1
        self.tau = clipped
        self.sink, sx, sy = spike_step(
            self._q, self._qd, np.ascontiguousarray(clipped.T), self.anchor_x, self.anchor_z,
            self.in_contact, self.force, self.lower, self._rot, self.dt, self.sink,
            self._consts, self._units)
        self.body_velocity = np.array([-sx, -sy]) / self.dt
        self.odometry -= (sx, sy)
