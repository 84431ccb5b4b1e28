"""The Force Dimension Omega.7 haptic device as a device model.

7 DoF: position (a workspace of about 160 mm diameter x 110 mm), orientation (three
rotations, +/- 60 deg wrist range here), gripper opening (0-30 deg); a clutch pedal and an
operator-presence button. Non-idealities: position noise and resolution (quantisation),
and force rendering saturated at the device's 12 N continuous force.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GRIPPER_MAX_RAD = np.deg2rad(30.0)


@dataclass
class Omega7Params:
    workspace_radius_mm: float = 80.0
    workspace_half_height_mm: float = 55.0
    noise_mm: float = 0.005
    resolution_mm: float = 0.01
    max_force_n: float = 12.0


class Omega7:
    def __init__(self, p: Omega7Params, seed: int = 0) -> None:
        self.p = p
        self.rng = np.random.default_rng(seed)

    def sense(self, pos_mm: np.ndarray) -> np.ndarray:
        """What the encoders report for a hand at pos_mm (clipped to the workspace)."""
        r = np.hypot(pos_mm[0], pos_mm[1])
        pos = np.array(pos_mm, dtype=float)
        if r > self.p.workspace_radius_mm:
            pos[:2] *= self.p.workspace_radius_mm / r
        pos[2] = np.clip(pos[2], -self.p.workspace_half_height_mm,
                         self.p.workspace_half_height_mm)
        pos = pos + self.rng.normal(0.0, self.p.noise_mm, 3)
        q = self.p.resolution_mm
        return np.round(pos / q) * q if q > 0 else pos

    def render_force(self, f: np.ndarray) -> np.ndarray:
        """The force the device would render for a command f (N): saturated, NaN -> 0."""
        f = np.asarray(f, dtype=float)
        if not np.all(np.isfinite(f)):
            return np.zeros(3)
        n = float(np.linalg.norm(f))
        return f if n <= self.p.max_force_n else f * (self.p.max_force_n / n)
