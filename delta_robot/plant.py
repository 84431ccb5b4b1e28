"""The manipulator as the mock simulates it: six muscle drives, arms, platform, payload.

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

A rig as built: each of the 12 muscles and valves its own parameters (``units``: drawn
around the nominal ones, TOLERANCE), and in service the supply pressure drifts and ripples
and each muscle's friction wanders (``scatter``), from the rig's own random stream.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from delta_robot.devices.drive_step import A_V, C0, F_BAR, F_N, MUSCLE_COLUMNS, drive_steps
from delta_robot.devices.muscle import MuscleParams
from delta_robot.devices.supply import Supply, SupplyParams
from delta_robot.devices.valve import ValveBank, ValveMap, ValveParams
from delta_robot.muscle_model import DahlFriction, pressure_for_force
from nodekit.tolerance import Wander, drawn
from delta_robot.kinematics import FKError, ForwardKinematics, Geometry
from delta_robot.statics import DOWN, gravity_torques, inverse_jacobian


# the unit-to-unit spread (1 sigma, relative) of the rig's parts, drawn per run: each of
# the 12 muscles and valves its own
TOLERANCE = {
    'muscle': {'radius_m': 0.02, 'braid_angle_deg': 0.02, 'k': 0.03, 'friction_n': 0.25,
               'friction_per_bar': 0.25, 'dahl_stiffness_n_per_m': 0.20},
    'valve': {'time_constant_s': 0.15, 'gain': 0.01, 'dead_zone_v': 0.30,
              'hysteresis_pa': 0.30},
}


@dataclass
class ScatterParams:
    """What varies while the rig runs: the supply, and each muscle's friction from one cycle
    to the next (temperature, the braid's wear): a relative wander of SD ``friction_sd`` and
    correlation time ``friction_tau_s``."""
    supply: SupplyParams = field(default_factory=SupplyParams)
    friction_sd: float = 0.3
    friction_tau_s: float = 5.0


@dataclass
class PlantParams:
    muscle: MuscleParams = field(default_factory=MuscleParams)
    valve: ValveParams = field(default_factory=ValveParams)
    # the 12 units as built (muscle 1 of drive 0, muscle 2 of drive 0, ...): empty, every one
    # nominal (``muscle``, ``valve``); ``units`` draws them
    muscles: tuple[MuscleParams, ...] = ()
    valves: tuple[ValveParams, ...] = ()
    scatter: ScatterParams | None = None        # None: a rig that never varies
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
    gravity: tuple[float, float, float] = DOWN     # in the base frame U0 (delta_robot.statics)

    @property
    def r_p(self) -> float:
        return 0.5 * self.pulley_diameter_m

    def units(self, rng: np.random.Generator, scale: float = 1.0) -> PlantParams:
        """The rig as built: each muscle and valve drawn around the nominal ones."""
        return dataclasses.replace(
            self, muscles=tuple(drawn(self.muscle, TOLERANCE['muscle'], rng, scale)
                                for _ in range(12)),
            valves=tuple(drawn(self.valve, TOLERANCE['valve'], rng, scale) for _ in range(12)))


class DeltaPlant:
    """State: arm angles q (6), velocities, valve pressures (12), muscle friction (12).
    Muscle order: [drive0 muscle1, drive0 muscle2, drive1 muscle1, ...]."""

    def __init__(self, g: Geometry, p: PlantParams, dt: float, q0: np.ndarray,
                 p0: np.ndarray, rng: np.random.Generator | None = None) -> None:
        self.g, self.p, self.dt = g, p, dt
        self.q = np.array(q0, dtype=float)
        self.qd = np.zeros(6)
        self.muscles = list(p.muscles) or [p.muscle] * 12
        valves = list(p.valves) or [p.valve] * 12
        self.valve_map = ValveMap(valves)
        self.valves = ValveBank(12, p.valve, dt, np.array([v.time_constant_s for v in valves]))
        self.models = [m.model() for m in self.muscles]
        # the braid friction's state; the kernel steps it with each muscle's own model
        self.friction = DahlFriction(12, self.models[0])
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
        self._side = side * p.r_p / np.array([m.rest_length_m for m in self.muscles])
        self._side_rp = side * p.r_p
        self._eps_offset = p.eps0 + self._side * p.q_mid
        # pressures that hold q0 at rest with equal co-contraction: start from equilibrium
        self.valves.pressure[:] = 0.5 * p.valve.p_max_pa
        # the valves' dead time as a ring buffer (ValveBank's queue), for the compiled step
        self._ring = np.array(self.valves._queue)                  # noqa: SLF001
        self._head = 0
        self._consts = np.array([p.r_p, p.viscous, self.stops[0], self.stops[1]])
        self._mus = np.zeros((12, MUSCLE_COLUMNS))
        self._mus[:, A_V] = self.valves.a
        for i, m in enumerate(self.models):
            self._mus[i, C0:] = [m.c0, m.c1, m.c2, m.friction_n, m.friction_per_bar,
                                 m.dahl_stiffness_n_per_m]
        self._friction_nominal = self._mus[:, F_N:F_BAR + 1].copy()
        # what varies in service, from the rig's own random stream
        sc, rng = p.scatter, rng if rng is not None else np.random.default_rng(0)
        self.supply = Supply(sc.supply, rng) if sc is not None else None
        self.friction_wander = Wander(sc.friction_sd, sc.friction_tau_s, rng, 12) \
            if sc is not None else None
        self.supply_scale = 1.0
        drive_steps(0, dt, np.zeros(12), self._ring.copy(), 0, self.valves.pressure.copy(),
                    self.q.copy(), self.qd.copy(), self.friction.force.copy(),
                    self.tension.copy(), self._minv, self._gq, self._consts, self._mus,
                    self._side, self._side_rp, self._eps_offset)   # compiled (or loaded) now

    def holding_voltages(self, cocontraction_n: float = 900.0) -> np.ndarray:
        """Valve voltages that hold the present angles against the load (the state the robot
        is in when it has been standing at this pose under control)."""
        self._update_load()
        t1 = 0.5 * (cocontraction_n - self._gq / self.p.r_p)
        t2 = cocontraction_n - t1
        tension = np.column_stack((t1, t2)).ravel()
        eps = self._eps_offset - self._side * np.repeat(self.q, 2)
        pressure = np.array([pressure_for_force(model, tension[i], eps[i], m.p_max_pa)
                             for i, (model, m) in enumerate(zip(self.models, self.muscles))])
        self.valves.pressure[:] = pressure
        self._ring[:] = pressure                    # and the commands in the valves' dead time
        u = self.valve_map.voltage_for(pressure)
        self.valve_map.play = pressure.copy()
        return u

    def _update_load(self) -> None:
        p = self.p
        try:
            self.pose = self._fk.solve(self.q)
        except FKError:
            self.fk_failures += 1
            return
        jinv = inverse_jacobian(self.g, self.pose, self.q)
        m = p.platform_mass_kg + p.payload_kg
        rad = 0.5 * p.payload_diameter_m
        i_xy = p.payload_kg * (3 * rad ** 2 + p.payload_height_m ** 2) / 12 + 2e-3
        i_z = 0.5 * p.payload_kg * rad ** 2 + 3e-3
        mp = np.diag([m, m, m, i_xy, i_xy, i_z])
        mq = jinv.T @ mp @ jinv + p.arm_inertia * np.eye(6)
        self._minv = np.linalg.inv(mq)
        # the generalised gravity forces (delta_robot.statics), with the rig's true masses
        self._gq = gravity_torques(self.g, jinv, self.q, m, p.arm_mass_kg, p.gravity)

    def step(self, u_v: np.ndarray, n: int = 1) -> None:
        """Advance by n steps of dt with the twelve valve voltages (clipped to 0-10 V)."""
        self.step_sequence([(u_v, n)])

    def step_sequence(self, commands: list[tuple[np.ndarray, int]]) -> None:
        """Advance through ``commands`` in order, (the twelve valve voltages, clipped to 0-10
        V; n steps of dt) each: the compiled drive_steps between the refreshes of M(q) and
        g(q); what wanders (the supply, the muscles' friction) moves once for the whole."""
        p = self.p
        if self.supply is not None:              # what wandered since the last command
            total = sum(n for _, n in commands) * self.dt
            self.supply_scale = self.supply.step(total)
            self._mus[:, F_N:F_BAR + 1] = self._friction_nominal * np.maximum(
                1.0 + self.friction_wander.step(total), 0.0)[:, None]
        for u_v, n in commands:
            if u_v.min() < 0.0 or u_v.max() > p.valve.u_max_v:
                self.clipped_commands += 1
            p_cmd = np.ascontiguousarray(self.valve_map.pressure(u_v, self.supply_scale))
            while n > 0:
                if self._since_update >= p.load_update_s:
                    self._update_load()
                    self._since_update = 0.0
                k = min(n, max(1, int(math.ceil((p.load_update_s - self._since_update)
                                                / self.dt - 1e-9))))
                self._head = drive_steps(k, self.dt, p_cmd, self._ring, self._head,
                                         self.valves.pressure, self.q, self.qd,
                                         self.friction.force, self.tension, self._minv,
                                         self._gq, self._consts, self._mus, self._side,
                                         self._side_rp, self._eps_offset)
                self._since_update += k * self.dt
                n -= k
