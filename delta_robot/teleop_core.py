"""One Omega.7 of the ESD master console -> the Delta platform pose (pure logic; the
trajectory node's ``teleop`` mode wires it).

Same engagement rules as the ESD arms (esd_robot.teleop_core): follows only when told to
(``follow``: the teleop state machine, nodekit.safety.teleop_state, says ENABLED); relative, so
engaging or re-engaging never makes the platform jump: p = p_at_engage + scale * R_mb (master -
master_at_engage), and the platform turns by the master's rotation since engaging, its rotation
vector scaled by ``rotation_scale`` and expressed in the base frame. R_mb maps the master frame
(z up) to the base frame U0 (z down to the platform): a half turn about x. The master position
goes through the tremor filter. A pose that IK cannot reach inside the limits of eq. 21 is not
commanded: the platform stays at the last reachable pose (``at_boundary``) until the hand comes
back. Non-finite master samples are rejected (the last one is held).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from delta_robot.kinematics import Geometry, ik
from nodekit.filters import LowPass3

MASTER_TO_BASE = Rotation.from_euler('x', np.pi)


@dataclass
class PlatformTeleopConfig:
    scale: float = 1.0                 # platform mm per master mm
    rotation_scale: float = 0.5        # platform rotation per master rotation
    tremor_cutoff_hz: float = 8.0
    rate_hz: float = 100.0


@dataclass
class PlatformTeleopOutput:
    pose: np.ndarray                   # x, y, z (mm), alpha, beta, gamma (rad, XYZ)
    engaged: bool
    at_boundary: bool


class PlatformTeleop:
    def __init__(self, cfg: PlatformTeleopConfig, g: Geometry, home: np.ndarray) -> None:
        self.cfg, self.g = cfg, g
        self.filter = LowPass3(cfg.tremor_cutoff_hz, cfg.rate_hz)
        self.pose = np.array(home, dtype=float)
        self.engaged = False
        self.rejected = 0
        self.refused = 0
        self._master_at_engage = np.zeros(3)
        self._rot_at_engage = Rotation.identity()
        self._pose_at_engage = self.pose.copy()
        self._last = (np.zeros(3), Rotation.identity())

    def recentre(self) -> None:
        """Take the present master and platform poses as the engagement point (a new scale
        then applies from here: no jump)."""
        self._master_at_engage = self.filter.y.copy()
        self._rot_at_engage = self._last[1]
        self._pose_at_engage = self.pose.copy()

    def hold_at(self, pose: np.ndarray) -> bool:
        """While not engaged: take ``pose`` (the measured one, when the devices stopped driving
        the platform) as the held setpoint, if it is finite and inside the limits; whether it
        was taken. Engaging later starts from it: resuming never jumps back to a stale pose."""
        pose = np.asarray(pose, dtype=float)
        if self.engaged or pose.shape != (6,) or not np.all(np.isfinite(pose)) or \
                not bool(ik(self.g, pose).ok):
            return False
        self.pose = pose.copy()
        return True

    def update(self, master_mm: np.ndarray, master_rot: Rotation,
               follow: bool) -> PlatformTeleopOutput:
        master_mm = np.asarray(master_mm, dtype=float)
        if not np.all(np.isfinite(master_mm)) or not np.all(np.isfinite(master_rot.as_quat())):
            self.rejected += 1
            master_mm, master_rot = self._last
        self._last = (master_mm.copy(), master_rot)
        want = bool(follow)
        if want and not self.engaged:                # (re-)engage: re-centre, no jump
            self.filter.reset(master_mm)
            self._master_at_engage = master_mm.copy()
            self._rot_at_engage = master_rot
            self._pose_at_engage = self.pose.copy()
        self.engaged = want
        filtered = self.filter(master_mm)
        at_boundary = False
        if self.engaged:
            c = self.cfg
            shift = MASTER_TO_BASE.apply(c.scale * (filtered - self._master_at_engage))
            turn = MASTER_TO_BASE * (master_rot * self._rot_at_engage.inv()) * MASTER_TO_BASE.inv()
            turn = Rotation.from_rotvec(c.rotation_scale * turn.as_rotvec())
            rot = turn * Rotation.from_euler('XYZ', self._pose_at_engage[3:])
            target = np.concatenate((self._pose_at_engage[:3] + shift, rot.as_euler('XYZ')))
            if bool(ik(self.g, target).ok):
                self.pose = target
            else:
                self.refused += 1
                at_boundary = True
        return PlatformTeleopOutput(self.pose.copy(), self.engaged, at_boundary)
