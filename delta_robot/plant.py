"""The manipulator as the controller sees it: six muscle drives, arms, platform, payload.

Per drive i: two muscles on a toothed belt over a pulley of pitch diameter d_p = 63.66 mm
(seed 002, section 2). Muscle 1 shortens as the arm angle q grows: eps_1 = eps0 + r_p (q -
q_mid) / L0, eps_2 = eps0 - r_p (q - q_mid) / L0. Belt torque tau = r_p (T_1 - T_2) with the
tensions T = Tondu-Lopez force + Dahl friction (what the strain gauges measure).

Arm dynamics, coupled through the platform: M(q) q_ddot = tau - g(q) - c q_dot, with
M = I_arm + J^-T M_p J^-1 and g = g_arm + J^-T W, J = dq/dp (SI units) of the current pose,
M_p the platform + payload mass and inertia (Euler-angle rates taken as angular velocity,
fine for the +/-15 deg range), W its weight. M and g are refreshed every ``load_update_s``
from the FK of the present angles; the step in between is semi-implicit Euler. Hard stops
just outside the limits of eq. 21.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from delta_robot.devices.drive_step import drive_steps
from delta_robot.devices.muscle import DahlFriction, MuscleParams, pressure_for_force
from delta_robot.devices.valve import ValveBank, ValveParams
from delta_robot.kinematics import FKError, ForwardKinematics, Geometry, actuator_jacobian

GRAVITY = 9.81


@dataclass
class PlantParams:
    muscle: MuscleParams = field(default_factory=MuscleParams)
    valve: ValveParams = field(default_factory=ValveParams)
    pulley_diameter_m: float = 0.06366
    eps0: float = 0.12                 # contraction of both muscles at q_mid
    q_mid: float = -math.pi / 6        # centre of the actuator range of eq. 21
    arm_mass_kg: float = 0.1           # 12 mm aluminium tube (seed)
    arm_inertia: float = 4e-3          # arm + pulley about the drive axis, kg m^2
    viscous: float = 0.6               # N m s/rad per drive (muscle rubber, belt)
    platform_mass_kg: float = 0.8      # platform + passive links
    payload_kg: float = 0.0            # 1.1 kg disc d = 120 mm, h = 12 mm in the seed
    payload_diameter_m: float = 0.120
    payload_height_m: float = 0.012
    stop_margin_rad: float = 0.05      # hard stops beyond the limits of eq. 21
    load_update_s: float = 0.02
    # gravity in the base frame U0: the base is on top with z pointing down to the platform,
    # which hangs from the arms as in Delta robots (the seed shows no frame; see config)
    gravity: tuple[float, float, float] = (0.0, 0.0, GRAVITY)

    @property
    def r_p(self) -> float:
        return 0.5 * self.pulley_diameter_m


class DeltaPlant:
    """State: arm angles q (6), velocities, valve pressures (12), muscle friction (12).
    Muscle order: [drive0 muscle1, drive0 muscle2, drive1 muscle1, ...]."""

    def __init__(self, g: Geometry, p: PlantParams, dt: float, q0: np.ndarray,
                 p0: np.ndarray) -> None:
        self.g, self.p, self.dt = g, p, dt
        self.q = np.array(q0, dtype=float)
        self.qd = np.zeros(6)
        self.valves = ValveBank(12, p.valve, dt)
        self.friction = DahlFriction(12, p.muscle)
        self.tension = np.zeros(12)
        self._fk = ForwardKinematics(g, p0)
        self.pose = np.array(p0, dtype=float)
        self._since_update = math.inf
        self._minv = np.eye(6) / p.arm_inertia
        self._gq = np.zeros(6)
        from delta_robot.kinematics import Q1_LIMITS
        self.stops = (Q1_LIMITS[0] - p.stop_margin_rad, Q1_LIMITS[1] + p.stop_margin_rad)
        self.clipped_commands = 0
        self.fk_failures = 0
        side = np.tile([-1.0, 1.0], 6)                      # muscle 1, muscle 2 of each drive
        self._side = side * p.r_p / p.muscle.rest_length_m
        self._side_rp = side * p.r_p
        self._eps_offset = p.eps0 + self._side * p.q_mid
        # pressures that hold q0 at rest with equal co-contraction: start from equilibrium
        self.valves.pressure[:] = 0.5 * p.valve.p_max_pa
        # the valves' dead time as a ring buffer (ValveBank's queue), for the compiled step
        self._ring = np.array(self.valves._queue)                  # noqa: SLF001
        self._head = 0
        m = p.muscle
        self._consts = np.array([p.valve.u_max_v, p.valve.p_max_pa,
                                 dt / (p.valve.time_constant_s + dt), m.area, m.a, m.b, m.k,
                                 m.friction_n, m.friction_per_bar, m.dahl_stiffness_n_per_m,
                                 p.r_p, p.viscous, self.stops[0], self.stops[1]])
        drive_steps(0, dt, np.zeros(12), self._ring.copy(), 0, self.valves.pressure.copy(),
                    self.q.copy(), self.qd.copy(), self.friction.force.copy(),
                    self.tension.copy(), self._minv, self._gq, self._consts, self._side,
                    self._side_rp, self._eps_offset)        # compiled (or loaded) now

    def holding_voltages(self, cocontraction_n: float = 900.0) -> np.ndarray:
        """Valve voltages that hold the present angles against the load (the state the robot
        is in when it has been standing at this pose under control)."""
        self._update_load()
        t1 = 0.5 * (cocontraction_n - self._gq / self.p.r_p)
        t2 = cocontraction_n - t1
        tension = np.column_stack((t1, t2)).ravel()
        pressure = pressure_for_force(self.p.muscle, tension, self.contraction(self.q))
        self.valves.pressure[:] = pressure
        self._ring[:] = pressure                    # and the commands in the valves' dead time
        return pressure / self.p.valve.p_max_pa * self.p.valve.u_max_v

    def contraction(self, q: np.ndarray) -> np.ndarray:
        d = self.p.r_p * (q - self.p.q_mid) / self.p.muscle.rest_length_m
        return np.column_stack((self.p.eps0 + d, self.p.eps0 - d)).ravel()

    def _update_load(self) -> None:
        p = self.p
        try:
            self.pose = self._fk.solve(self.q)
        except FKError:
            self.fk_failures += 1
            return
        jac = actuator_jacobian(self.g, self.pose)            # rad per mm, rad per rad
        jac[:, :3] *= 1e3                                     # rad per m
        jinv = np.linalg.inv(jac)
        m = p.platform_mass_kg + p.payload_kg
        rad = 0.5 * p.payload_diameter_m
        i_xy = p.payload_kg * (3 * rad ** 2 + p.payload_height_m ** 2) / 12 + 2e-3
        i_z = 0.5 * p.payload_kg * rad ** 2 + 3e-3
        mp = np.diag([m, m, m, i_xy, i_xy, i_z])
        mq = jinv.T @ mp @ jinv + p.arm_inertia * np.eye(6)
        self._minv = np.linalg.inv(mq)
        # generalised gravity forces: tau = J^-T F for the platform's weight, and the arm's
        # own weight at half its length (z_arm = (b cos q - l1 sin q) / 2)
        gvec = np.asarray(p.gravity, dtype=float)
        weight = np.concatenate((m * gvec, np.zeros(3)))
        # arm centre of mass at half the arm: d(z_cm)/dq = -(b sin q + l1 cos q) / 2; its
        # horizontal part along the arm direction
        c, s = np.cos(self.g.zeta), np.sin(self.g.zeta)
        dr = 0.5e-3 * (-self.g.l1 * np.sin(self.q) + self.g.b * np.cos(self.q))
        dz = -0.5e-3 * (self.g.b * np.sin(self.q) + self.g.l1 * np.cos(self.q))
        self._gq = jinv.T @ weight + p.arm_mass_kg * (gvec[0] * dr * c + gvec[1] * dr * s
                                                       + gvec[2] * dz)

    def step(self, u_v: np.ndarray, n: int = 1) -> None:
        """Advance by n steps of dt with the twelve valve voltages (clipped to 0-10 V): the
        compiled drive_steps between the refreshes of M(q) and g(q)."""
        p = self.p
        if u_v.min() < 0.0 or u_v.max() > p.valve.u_max_v:
            self.clipped_commands += 1
        u = np.ascontiguousarray(u_v, dtype=float)
        while n > 0:
            if self._since_update >= p.load_update_s:
                self._update_load()
                self._since_update = 0.0
            k = min(n, max(1, int(math.ceil((p.load_update_s - self._since_update) / self.dt
                                            - 1e-9))))
            self._head = drive_steps(k, self.dt, u, self._ring, self._head,
                                     self.valves.pressure, self.q, self.qd,
                                     self.friction.force, self.tension, self._minv,
                                     self._gq, self._consts, self._side, self._side_rp,
                                     self._eps_offset)
            self._since_update += k * self.dt
            n -= k
