"""The Delta manipulator's shape (robot-specific), from its kinematics (delta_robot.kinematics):
the base with the six actuator axes, the active arms (axis -> elbow, eq. 5), the passive
links (elbow -> platform joint, eqs. 2-3, |link| = l2 when the pose and the drive angles
agree: eq. 6) and the platform. Lengths in mm here; the markers in m (nodekit.shape).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from delta_robot import kinematics as kin
from nodekit.shape import Frame, Lines, Primitive, Spheres

MM = 1e-3
BASE_COLOUR = (0.45, 0.45, 0.5, 1.0)
ARM_COLOUR = (0.15, 0.55, 0.95, 1.0)
LINK_COLOUR = (0.3, 0.75, 0.35, 1.0)
PLATFORM_COLOUR = (0.95, 0.45, 0.1, 1.0)
FRAME = 'delta_base'


def _closed(pts: np.ndarray) -> np.ndarray:
    return np.vstack([pts, pts[:1]])


def base_shape(g: kin.Geometry) -> list[Primitive]:
    """The base: the ring through the six actuator axes, and the axes."""
    b = g.base_points
    return [Lines('base/ring', FRAME, _closed(b) * MM, BASE_COLOUR, 4.0 * MM),
            Spheres('base/axes', FRAME, b * MM, 20.0 * MM, BASE_COLOUR)]


def moving_shape(g: kin.Geometry, q1: np.ndarray, p: np.ndarray) -> list[Primitive]:
    """Arms, links and platform for drive angles q1 (6,) rad and pose p (mm, rad)."""
    b, e = g.base_points, kin.elbows(g, q1)
    j = kin.platform_joints(g, p)
    pairs = lambda a, c: np.stack([a, c], 1).reshape(-1, 3) * MM      # noqa: E731
    return [Lines('arms', FRAME, pairs(b, e), ARM_COLOUR, 8.0 * MM, pairs=True),
            Spheres('elbows', FRAME, e * MM, 14.0 * MM, ARM_COLOUR),
            Lines('links', FRAME, pairs(e, j), LINK_COLOUR, 4.0 * MM, pairs=True),
            Lines('platform', FRAME, _closed(j) * MM, PLATFORM_COLOUR, 6.0 * MM),
            Spheres('platform/centre', FRAME, p[None, :3] * MM, 16.0 * MM, PLATFORM_COLOUR)]


def platform_frame(p: np.ndarray, suffix: str = '') -> Frame:
    return Frame(FRAME, f'delta_platform{suffix}', p[:3] * MM,
                 Rotation.from_matrix(kin.rotation(p[3:6])))
