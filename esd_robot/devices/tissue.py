"""A tissue surface the arm's tip presses into (the mock's contact; a simulator's ground
truth, as a contact sensor in Gazebo).

The surface is a plane through ``point_mm`` (the arm's base frame) with the outward normal
``normal`` (out of the tissue, towards the arm). Penalty contact, frictionless: a tip
``depth`` mm past the plane is pushed back with F = stiffness * depth * normal (N). The force
loads the drives (esd_robot.statics: J_phi^T F on each motor), so the arm yields as far as
its drives' stiffness and the loops closed around them let it, and the motors' efforts carry
the load (what the force feedback estimates the tip force from). ``stiffness_n_per_mm`` 0:
free space.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class TissueParams:
    stiffness_n_per_mm: float = 0.0                     # 0: no tissue
    point_mm: tuple[float, float, float] = (0.0, 0.0, 1e3)
    normal: tuple[float, float, float] = (0.0, 0.0, -1.0)


def contact_force(tip_mm: np.ndarray, p: TissueParams) -> np.ndarray:
    """The tissue's force on the tip (N, base frame): zero outside the tissue."""
    if p.stiffness_n_per_mm <= 0.0:
        return np.zeros(3)
    # plain floats: this runs at every physics substep (no arrays made from the tuples)
    (nx, ny, nz), (px, py, pz) = p.normal, p.point_mm
    depth = -(nx * (tip_mm[0] - px) + ny * (tip_mm[1] - py) + nz * (tip_mm[2] - pz))
    if depth <= 0.0:
        return np.zeros(3)
    k = p.stiffness_n_per_mm * depth
    return np.array([k * nx, k * ny, k * nz])
