"""The Force Dimension Omega.7 haptic device as a device model.

7 DoF: position (a workspace of about 160 mm diameter x 110 mm), orientation (the wrist's
three rotations, +/- 60 deg each here), gripper opening (0-30 deg); a clutch pedal and an
operator-presence button. Non-idealities: position and wrist noise and resolution
(quantisation: Force Dimension gives 0.01 mm and 0.09 deg), and force rendering saturated at
the device's 12 N continuous force, the gripper's at its 8 N. The wrist's angles are (roll,
pitch, yaw), the extrinsic x-y-z Euler angles of the handle in the device frame (scipy's
``'xyz'``), so ``nodekit.conversions.pitch`` of the reported quaternion is the pitch.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nodekit.arrays import clamp, clip

GRIPPER_MAX_RAD = np.deg2rad(30.0)
WRIST_RANGE_RAD = np.deg2rad(60.0)


@dataclass
class Omega7Params:
    workspace_radius_mm: float = 80.0
    workspace_half_height_mm: float = 55.0
    noise_mm: float = 0.005
    resolution_mm: float = 0.01
    max_force_n: float = 12.0
    max_grip_force_n: float = 8.0
    wrist_noise_rad: float = 0.0005
    wrist_resolution_rad: float = float(np.deg2rad(0.09))


class Omega7:
    def __init__(self, p: Omega7Params, seed: int = 0) -> None:
        self.p = p
        self.rng = np.random.default_rng(seed)
        # the wrist's noise from a stream of its own: the position's draws stay those of
        # a device without a wrist (the experiments' tables do not move with it)
        self.wrist_rng = np.random.default_rng((seed, 7))

    def sense(self, pos_mm: np.ndarray) -> np.ndarray:
        """What the encoders report for a hand at pos_mm (clipped to the workspace)."""
        r = np.hypot(pos_mm[0], pos_mm[1])
        pos = np.array(pos_mm, dtype=float)
        if r > self.p.workspace_radius_mm:
            pos[:2] *= self.p.workspace_radius_mm / r
        h = self.p.workspace_half_height_mm
        pos[2] = clamp(pos[2], -h, h)
        pos = pos + self.rng.normal(0.0, self.p.noise_mm, 3)
        q = self.p.resolution_mm
        return np.round(pos / q) * q if q > 0 else pos

    def sense_wrist(self, rpy_rad: np.ndarray) -> tuple[float, float, float, float]:
        """The handle's orientation (x, y, z, w) the device reports for a wrist at
        (roll, pitch, yaw) rad: each angle clipped to its range, with noise and resolution."""
        p = self.p
        a = clip(np.asarray(rpy_rad, dtype=float), -WRIST_RANGE_RAD, WRIST_RANGE_RAD)
        a = a + self.wrist_rng.normal(0.0, p.wrist_noise_rad, 3)
        q = p.wrist_resolution_rad
        a = np.round(a / q) * q if q > 0 else a
        return quat_from_xyz(a)

    def render_force(self, f: np.ndarray) -> np.ndarray:
        """The force the device would render for a command f (N): saturated, NaN -> 0."""
        f = np.asarray(f, dtype=float)
        if not np.all(np.isfinite(f)):
            return np.zeros(3)
        n = float(np.linalg.norm(f))
        return f if n <= self.p.max_force_n else f * (self.p.max_force_n / n)


    def render_grip_force(self, f: float) -> float:
        """The gripper force the device would render for a command f (N): saturated at its
        +/- max_grip_force_n, NaN -> 0."""
        f = float(f)
        return float(np.clip(f, -self.p.max_grip_force_n, self.p.max_grip_force_n)) \
            if np.isfinite(f) else 0.0


def quat_from_xyz(a: np.ndarray) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of the extrinsic x-y-z Euler angles ``a`` (scipy's
    ``Rotation.from_euler('xyz', a).as_quat()``, without building a Rotation per sample)."""
    cr, cp, cy = np.cos(0.5 * a)
    sr, sp, sy = np.sin(0.5 * a)
    return (float(sr * cp * cy - cr * sp * sy), float(cr * sp * cy + sr * cp * sy),
            float(cr * cp * sy - sr * sp * cy), float(cr * cp * cy + sr * sp * sy))
