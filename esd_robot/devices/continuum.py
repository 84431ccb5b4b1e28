"""The continuum section itself: distal pair displacements -> bending vector.

theta = u_d / d (the manipulator-specific map) plus what the ideal model leaves out: a
static droop ``sag_rad`` (gravity and the tool's weight bend the section about x), and a
coupling ``coupling`` of one bending plane into the other (disk friction, imperfect wire
routing). Limited to the 120 deg bending range.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics import clamp_bend


@dataclass
class ContinuumParams:
    sag_rad: float = 0.02
    coupling: float = 0.03


def bending(u_distal, d_mm: float, p: ContinuumParams) -> np.ndarray:
    """theta from the distal pair displacements u (mm, a pair of floats)."""
    tx, ty = float(u_distal[0]) / d_mm, float(u_distal[1]) / d_mm
    theta = np.array([tx + p.coupling * ty + p.sag_rad, ty + p.coupling * tx])
    return clamp_bend(theta)[0]
