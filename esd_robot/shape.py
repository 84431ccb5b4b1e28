"""The ESD platform's shape (robot-specific): both continuum arms as their backbone curves,
with their tools, from the kinematics the graph uses (esd_robot.kinematics).

An arm's backbone: straight along the channel for the insertion d_ins, then the constant-
curvature section of length s, whose point at arc length u is P(theta u / s, u) + d_ins z
(A7-A8 with the bending angle growing linearly along the section). Tools at the tip frame
R(theta) (A5): the lifter's two jaws at their angles about the tip x axis, the dissector's
knife on its hinge. The arms leave the carrier's east and west channels
(seed 000 section 2.2: lifter east, dissector west); the channel spacing is not in the
seed: ``CHANNEL_OFFSET_MM`` is the project's choice. Lengths in mm here; the markers are in
m (nodekit.shape).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from esd_robot import kinematics as kin
from esd_robot.joints import TOOLS
from nodekit.shape import Frame, Lines, Primitive, Spheres

CHANNEL_OFFSET_MM = {'lifter': (6.0, 0.0, 0.0), 'dissector': (-6.0, 0.0, 0.0)}   # east, west
CAMERA_MM = (0.0, 6.0, 0.0)                   # the north channel
JAW_MM = 6.0                                  # tool lengths (drawing only)
KNIFE_MM = 5.0
COLOURS = {'lifter': (0.15, 0.55, 0.95, 1.0), 'dissector': (0.95, 0.45, 0.1, 1.0)}
TOOL_COLOUR = (0.35, 0.35, 0.35, 1.0)
MM = 1e-3


def _f12(th: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """f1 = sin(th)/th and f2 = (1 - cos th)/th^2, vectorised, by their series near 0
    (as kinematics._f)."""
    small = th < 1e-4
    t = np.where(small, 1.0, th)
    t2 = th * th
    f1 = np.where(small, 1.0 - t2 / 6.0, np.sin(t) / t)
    f2 = np.where(small, 0.5 - t2 / 24.0, (1.0 - np.cos(t)) / (t * t))
    return f1, f2


def backbone(theta: np.ndarray, s: float, d_ins: float, n: int = 16) -> np.ndarray:
    """(n + 2, 3) points, mm, in the arm base frame: the channel exit, the section's start
    (insertion along z), then n points of the bent section, the last one the tip: the point
    at arc length u is P(theta u / s, u) + d_ins z (A7-A8), all n at once."""
    u = np.linspace(0.0, s, n + 1)[1:]
    f1, f2 = _f12(np.hypot(*theta) * u / s)
    k = u * u / s                                # u f2(th u/s) (theta u/s) = k f2 theta
    arc = np.column_stack([k * f2 * theta[1], -k * f2 * theta[0], u * f1 + d_ins])
    return np.vstack([[0.0, 0.0, 0.0], [0.0, 0.0, d_ins], arc])


def configuration_from_tip(p_mm: np.ndarray, rot: Rotation, s: float
                           ) -> tuple[np.ndarray, float]:
    """(theta, d_ins) of a measured tip pose: theta from the pointing direction (A6 inverted),
    the insertion from the tip's height above the section's own (A7-A8)."""
    theta = kin.theta_from_pointing(rot.apply([0.0, 0.0, 1.0]))
    return theta, float(p_mm[2] - kin.tip_position(theta, s)[2])


def _rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def tool_lines(arm: str, theta: np.ndarray, tip_mm: np.ndarray, angles: np.ndarray
               ) -> np.ndarray:
    """Segments (2k, 3), mm: each jaw / the knife from the tip along the tip z, rotated
    about the tip x axis by its angle (the jaws' angles in one sense: pitch +/- opening / 2,
    esd_robot.teleop_core)."""
    R = kin.rotation(theta).as_matrix()
    length = JAW_MM if arm == 'lifter' else KNIFE_MM
    dirs = [R @ _rx(a)[:, 2] * length for a in angles[:len(TOOLS[arm])]]
    return np.array([pt for d in dirs for pt in (tip_mm, tip_mm + d)])


def arm_shape(arm: str, theta: np.ndarray, d_ins: float, tool: np.ndarray, s: float
              ) -> list[Primitive]:
    """One arm's primitives in ``<arm>_base`` (m)."""
    pts = backbone(theta, s, d_ins)
    c = COLOURS[arm]
    return [Lines(f'{arm}/backbone', f'{arm}_base', pts * MM, c, 1.0 * MM),
            Spheres(f'{arm}/tip', f'{arm}_base', pts[-1:] * MM, 1.6 * MM, c),
            Lines(f'{arm}/tool', f'{arm}_base', tool_lines(arm, theta, pts[-1], tool) * MM,
                  TOOL_COLOUR, 0.6 * MM, pairs=True)]


def carrier_shape() -> list[Primitive]:
    """The carrier's channel exits and the camera, in ``esd_base``."""
    exits = np.array([*CHANNEL_OFFSET_MM.values(), CAMERA_MM]) * MM
    return [Spheres('carrier/channels', 'esd_base', exits, 3.0 * MM, (0.5, 0.5, 0.5, 0.6)),
            Spheres('carrier/camera', 'esd_base', exits[-1:], 2.0 * MM, (0.1, 0.1, 0.1, 1.0))]


def static_frames() -> list[Frame]:
    """esd_base -> each arm's base frame (its channel exit)."""
    return [Frame('esd_base', f'{a}_base', np.array(o) * MM) for a, o in
            CHANNEL_OFFSET_MM.items()]


def tip_frame(arm: str, theta: np.ndarray, d_ins: float, s: float, suffix: str = '') -> Frame:
    return Frame(f'{arm}_base', f'{arm}_tip{suffix}', kin.tip_position(theta, s, d_ins) * MM,
                 kin.rotation(theta))
