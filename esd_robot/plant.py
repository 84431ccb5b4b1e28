"""One ESD arm as the mock hardware simulates it: motors -> tendon-sheath -> continuum.

Motor order per arm: insertion, bend_x pair, bend_y pair, then the tool motors (lifter:
upper and lower jaw; dissector: knife hinge). Tools are direct-drive angles.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from . import kinematics as kin
from .actuation import Transmission, WireGeometry
from .devices.continuum import ContinuumParams, bending
from .devices.motor import MotorBank, MotorParams
from .devices.tendon_sheath import TendonSheath, TendonSheathParams

TOOLS = {'lifter': ('jaw_upper', 'jaw_lower'), 'dissector': ('knife_hinge',)}
ARMS = tuple(TOOLS)                 # ('lifter', 'dissector')


# joint names of the chain's JointStates: the configuration (ik -> controller) and the
# actuator space (controller -> servo drive)
CONFIG_NAMES = ('theta_x', 'theta_y', 'insertion')
ACTUATOR_NAMES = ('insertion', 'bend_x', 'bend_y')


def motor_names(arm: str) -> list[str]:
    return [f'{arm}_insertion', f'{arm}_bend_x', f'{arm}_bend_y',
            *(f'{arm}_{t}' for t in TOOLS[arm])]


@dataclass
class ArmParams:
    geometry: WireGeometry = field(default_factory=WireGeometry)
    transmission: Transmission = field(default_factory=Transmission)
    motor: MotorParams = field(default_factory=MotorParams)
    tendon: TendonSheathParams = field(default_factory=TendonSheathParams)
    continuum: ContinuumParams = field(default_factory=ContinuumParams)


class ArmModel:
    def __init__(self, arm: str, p: ArmParams) -> None:
        self.arm, self.p = arm, p
        self.names = motor_names(arm)
        self.motors = MotorBank(len(self.names), p.motor)
        self.tendon = TendonSheath(2, p.tendon)
        self.theta = bending(np.zeros(2), p.geometry.d_mm, p.continuum)
        self.insertion = 0.0

    def step(self, dt: float, phi_cmd: np.ndarray, omega_cmd: np.ndarray,
             enabled: bool) -> None:
        self.motors.step(dt, phi_cmd, omega_cmd, enabled)
        tr = self.p.transmission
        x_d = self.tendon.step(dt, tr.pair_from_motor(self.motors.phi[1:3]))
        self.theta = bending(x_d, self.p.geometry.d_mm, self.p.continuum)
        self.insertion = tr.insertion_from_motor(self.motors.phi[0])

    def tip_pose(self) -> tuple[Rotation, np.ndarray]:
        return (kin.rotation(self.theta),
                kin.tip_position(self.theta, self.p.geometry.s_mm, self.insertion))
