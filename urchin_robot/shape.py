"""The sea-urchin robot's shape (robot-specific), from its spike kinematics
(urchin_robot.kinematics): the body shell, and per spike the cylinder (spike origin -> its
end, eq. 1.4) and the prism out to the contact point (eq. 1.7), the foot drawn green while
it is on the ground. The ground is the plant's: a plane at y = ``ground_y`` in each lower
spike's frame (y down); a lower foot within ``CONTACT_TOL_M`` of it or below counts as on
the ground. Body frame ``urchin_body`` (z up); ``odom`` -> ``urchin_body`` from the mock's
odometry, at the height that puts the ground at z = 0. Metres.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from nodekit.shape import Frame, Lines, Primitive, Spheres
from urchin_robot import kinematics as kin
from urchin_robot.parameters import SPIKES

BODY = 'urchin_body'
GROUND_Y = 3 * np.sqrt(3) * 1e-2          # the lower feet's stance height (mock_urchin)
CONTACT_TOL_M = 0.001
SHELL_COLOUR = (0.55, 0.35, 0.65, 0.5)
SPIKE_COLOUR = (0.3, 0.3, 0.35, 1.0)
PRISM_COLOUR = (0.15, 0.55, 0.95, 1.0)
FOOT_AIR = np.array([0.95, 0.45, 0.1, 1.0])
FOOT_GROUND = np.array([0.2, 0.8, 0.3, 1.0])


def spike_frames(r_s: float) -> list[Frame]:
    """urchin_body -> spike_<name> (Table 1.1), static."""
    T = kin.spike_frames(r_s)
    return [Frame(BODY, f'spike_{n}', T[i, :3, 3], Rotation.from_matrix(T[i, :3, :3]))
            for i, n in enumerate(SPIKES)]


def body_height(r_s: float) -> float:
    """Height of the body centre above the ground (the lower spikes sit at z = -r_s/2)."""
    return r_s / 2 + GROUND_Y


def feet_on_ground(q: np.ndarray, r: float, k: float) -> np.ndarray:
    """(12,) bool: a lower foot at or below the ground plane (within the tolerance)."""
    y = kin.contact(q, r, k)[:, 1]
    return (np.arange(len(q)) < 6) & (y >= GROUND_Y - CONTACT_TOL_M)


def spikes_shape(q: np.ndarray, r_s: float, r: float, k: float) -> list[Primitive]:
    """The body and the twelve spikes for joints q (12, 3), in ``urchin_body``."""
    T = kin.spike_frames(r_s)
    R, o = T[:, :3, :3], T[:, :3, 3]
    to_body = lambda x: np.einsum('nij,nj->ni', R, x) + o              # noqa: E731
    cyl, foot = to_body(kin.cylinder_tip(q)), to_body(kin.contact(q, r, k))
    pairs = lambda a, b: np.stack([a, b], 1).reshape(-1, 3)            # noqa: E731
    ground = feet_on_ground(q, r, k)
    colours = np.where(ground[:, None], FOOT_GROUND, FOOT_AIR)
    return [Spheres('body', BODY, np.zeros((1, 3)), 2 * r_s * 0.8, SHELL_COLOUR),
            Lines('cylinders', BODY, pairs(o, cyl), SPIKE_COLOUR, 0.008, pairs=True),
            Lines('prisms', BODY, pairs(cyl, foot), PRISM_COLOUR, 0.004, pairs=True),
            Spheres('feet', BODY, foot, 0.012, tuple(FOOT_AIR), colours)]


def foot_frames(q: np.ndarray, r: float, k: float, suffix: str = '') -> list[Frame]:
    x = kin.contact(q, r, k)
    return [Frame(f'spike_{n}', f'foot_{n}{suffix}', x[i]) for i, n in enumerate(SPIKES)]


def odom_frame(x: float, y: float, yaw: float, r_s: float) -> Frame:
    return Frame('odom', BODY, np.array([x, y, body_height(r_s)]),
                 Rotation.from_rotvec([0.0, 0.0, yaw]))
