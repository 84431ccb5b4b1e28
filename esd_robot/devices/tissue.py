"""A tissue surface the arm's tip presses into (the mock's contact; a simulator's ground
truth, as a contact sensor in Gazebo).

The surface is a plane through ``point_mm`` (the arm's base frame) with the outward normal
``normal`` (out of the tissue, towards the arm). Penalty contact, frictionless: a tip
``depth`` mm past the plane is pushed back with F = stiffness * depth * normal (N). The force
loads the drives (esd_robot.statics: J_phi^T F on each motor), so the arm yields as far as
its drives' stiffness and the loops closed around them let it, and the motors' efforts carry
the load (what the force feedback estimates the tip force from). ``stiffness_n_per_mm`` 0:
free space.

The lifter's jaws can hold a fold of tissue (``GraspParams``): once their opening (upper -
lower, rad) is below the fold's ``width_rad``, it pushes them apart with F = stiffness *
(width - opening) at each jaw's tip (N), a torque F * jaw_length on each jaw motor (the
gripper's force feedback estimates F from those motors' efforts).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class TissueParams:
    stiffness_n_per_mm: float = 0.0                     # 0: no tissue
    point_mm: tuple[float, float, float] = (0.0, 0.0, 1e3)
    normal: tuple[float, float, float] = (0.0, 0.0, -1.0)


@dataclass
class GraspParams:
    stiffness_n_per_rad: float = 0.0                    # 0: nothing between the jaws
    width_rad: float = 0.25                             # the opening at which they touch it
    jaw_length_mm: float = 5.0                          # where the fold's force acts


def grasp_force(upper_rad: float, lower_rad: float, p: GraspParams) -> float:
    """The held fold's force on each jaw's tip (N, >= 0: pushing the jaws apart)."""
    squeeze = p.width_rad - (upper_rad - lower_rad)
    return p.stiffness_n_per_rad * squeeze if squeeze > 0.0 and p.stiffness_n_per_rad > 0.0 \
        else 0.0


def grasp_loads(force_n: float, p: GraspParams) -> tuple[float, float]:
    """The torques (N m) the fold's force puts on the upper and lower jaw motors: opening
    each (the upper towards +, the lower towards -)."""
    tau = force_n * p.jaw_length_mm * 1e-3
    return tau, -tau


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
