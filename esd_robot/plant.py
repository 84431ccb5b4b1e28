"""One ESD arm as the mock hardware simulates it: motors -> tendon-sheath -> continuum, its
tip against a tissue surface (devices.tissue: the contact force loads the motors, statics),
the lifter's jaws on a fold of tissue (devices.tissue: the fold's force loads the jaw motors).

Motors in the order of esd_robot.joints (insertion, bend_x pair, bend_y pair, tools).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from . import kinematics as kin
from .actuation import Transmission, WireGeometry
from .devices.continuum import ContinuumParams, bending
from .devices.motor import MotorBank, MotorParams
from .devices.tendon_sheath import TendonSheath, TendonSheathParams
from .devices.tissue import GraspParams, TissueParams, contact_force, grasp_force, grasp_loads
from .joints import JAWS, TOOLS, motor_names
from .statics import motor_loads
from nodekit.tolerance import drawn


@dataclass
class ArmParams:
    geometry: WireGeometry = field(default_factory=WireGeometry)
    transmission: Transmission = field(default_factory=Transmission)
    motor: MotorParams = field(default_factory=MotorParams)
    # one per wire pair (bend_x, bend_y): each transmission its own (nominal: the same)
    tendon: tuple[TendonSheathParams, TendonSheathParams] = field(
        default_factory=lambda: (TendonSheathParams(), TendonSheathParams()))
    continuum: ContinuumParams = field(default_factory=ContinuumParams)
    tissue: TissueParams = field(default_factory=TissueParams)
    grasp: GraspParams = field(default_factory=GraspParams)   # the lifter's jaws only


# the unit-to-unit spread (1 sigma, relative) of each arm's parts, drawn per run from ``seed``:
# each wire pair its own transmission, each arm its own motors and section
TOLERANCE = {
    'tendon': {'compliance_mm_per_n': 0.15, 'friction': 0.15, 'pretension_n': 0.10,
               'sheath_bend_rad': 0.05, 'gain': 0.01},
    'motor': {'coulomb': 0.20, 'viscous': 0.20},
    'continuum': {'sag_rad': 0.30, 'coupling': 0.30},
}


def arm_unit(nominal: ArmParams, rng: np.random.Generator, scale: float = 1.0) -> ArmParams:
    """One arm as built: its parts drawn around ``nominal`` (TOLERANCE x ``scale``)."""
    return dataclasses.replace(
        nominal, motor=drawn(nominal.motor, TOLERANCE['motor'], rng, scale),
        tendon=tuple(drawn(t, TOLERANCE['tendon'], rng, scale) for t in nominal.tendon),
        continuum=drawn(nominal.continuum, TOLERANCE['continuum'], rng, scale))


class ArmModel:
    def __init__(self, arm: str, p: ArmParams, rng: np.random.Generator | None = None) -> None:
        self.arm, self.p = arm, p
        self.names = motor_names(arm)
        self.motors = MotorBank(len(self.names), p.motor)
        self.tendon = TendonSheath(list(p.tendon), p.geometry.d_mm, rng)
        self.theta = bending(np.zeros(2), p.geometry.d_mm, p.continuum)
        self.insertion = 0.0
        self.contact = np.zeros(3)          # the tissue's force on the tip, N (base frame)
        self.grasp_n = 0.0                  # the held fold's force on each jaw's tip, N
        # motors 3 and 4: the lifter's upper and lower jaw (esd_robot.joints)
        self._grasps = p.grasp.stiffness_n_per_rad > 0.0 and TOOLS[arm] == JAWS
        self._free = [0.0] * len(self.names)

    def step(self, dt: float, phi_cmd: np.ndarray, omega_cmd: np.ndarray,
             enabled: bool) -> None:
        self.substeps(dt, 1, phi_cmd, omega_cmd, enabled)

    def substeps(self, dt: float, n: int, phi_cmd: np.ndarray, omega_cmd: np.ndarray,
                 enabled: bool) -> np.ndarray:
        """``n`` steps of ``dt`` toward the same commands; returns the drives' mean torque
        over them (their current over the bus cycle). The motors' state stays in lists
        across the steps (MotorBank.advance), written back once."""
        m, tr, p = self.motors, self.p.transmission, self.p
        phi, om = m.phi.tolist(), m.omega.tolist()
        cmd, ocmd = list(phi_cmd), list(omega_cmd)
        total = [0.0] * len(phi)
        taus = total
        for _ in range(n):
            load = None
            if p.tissue.stiffness_n_per_mm > 0.0:           # the tip as the last step left it
                self.contact = contact_force(self.tip_mm(), p.tissue)
                if self.contact.any():
                    load = self._free.copy()
                    load[:3] = motor_loads(self.theta, p.geometry, tr, self.contact).tolist()
            if self._grasps:                               # the jaws as the last step left them
                self.grasp_n = grasp_force(phi[3], phi[4], p.grasp)
                if self.grasp_n:
                    load = load if load is not None else self._free.copy()
                    load[3], load[4] = grasp_loads(self.grasp_n, p.grasp)
            taus = m.advance(dt, phi, om, cmd, ocmd, enabled, load)
            total = [a + b for a, b in zip(total, taus)]
            self.tendon.advance(dt, (tr.pair_from_motor(phi[1]), tr.pair_from_motor(phi[2])))
            self.theta = bending(self.tendon.xd, p.geometry.d_mm, p.continuum)
            self.insertion = tr.insertion_from_motor(phi[0])
        m.phi, m.omega, m.tau = np.array(phi), np.array(om), np.array(taus)
        return np.array(total) / n

    def tip_pose(self) -> tuple[Rotation, np.ndarray]:
        return (kin.rotation(self.theta), self.tip_mm())

    def tip_mm(self) -> np.ndarray:
        return kin.tip_position(self.theta, self.p.geometry.s_mm, self.insertion)
