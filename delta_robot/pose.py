"""Platform pose p = [x, y, z (mm), alpha, beta, gamma (rad, XYZ intrinsic)] <-> PoseStamped
(metres and a quaternion, REP 103). Plain math for one pose (the per-sample path: scipy's
Rotation costs ~30 us a call); test_delta_kinematics checks it against scipy."""
from __future__ import annotations

import math

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped

from nodekit.conversions import fill_pose, pose_parts


def quat_from_euler_xyz(a: float, b: float, c: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of Rx(a) Ry(b) Rz(c) (intrinsic XYZ)."""
    ca, sa = math.cos(0.5 * a), math.sin(0.5 * a)
    cb, sb = math.cos(0.5 * b), math.sin(0.5 * b)
    cc, sc = math.cos(0.5 * c), math.sin(0.5 * c)
    return (sa * cb * cc + ca * sb * sc, ca * sb * cc - sa * cb * sc,
            ca * cb * sc + sa * sb * cc, ca * cb * cc - sa * sb * sc)


def euler_xyz_from_quat(q: tuple[float, float, float, float]) -> tuple[float, float, float]:
    """Intrinsic XYZ angles of a unit quaternion (x, y, z, w): R = Rx(a) Ry(b) Rz(c)."""
    x, y, z, w = q
    r02 = 2.0 * (x * z + w * y)
    b = math.asin(max(-1.0, min(1.0, r02)))
    a = math.atan2(2.0 * (w * x - y * z), 1.0 - 2.0 * (x * x + y * y))
    c = math.atan2(2.0 * (w * z - x * y), 1.0 - 2.0 * (y * y + z * z))
    return a, b, c


def pose_msg(p: np.ndarray, stamp: Time, frame_id: str = 'delta_base',
             msg: PoseStamped | None = None) -> PoseStamped:
    """A PoseStamped of p (into ``msg`` when given: no allocation)."""
    if msg is None:
        msg = PoseStamped()
        msg.header.frame_id = frame_id
    return fill_pose(msg, (p[0] * 1e-3, p[1] * 1e-3, p[2] * 1e-3),
                     quat_from_euler_xyz(float(p[3]), float(p[4]), float(p[5])), stamp)


def pose_from_msg(msg: PoseStamped) -> np.ndarray | None:
    """p (mm, rad) of a PoseStamped, None when it is not finite."""
    parsed = pose_parts(msg.pose)
    if parsed is None:
        return None
    pos, q = parsed
    return np.array([pos[0] * 1e3, pos[1] * 1e3, pos[2] * 1e3, *euler_xyz_from_quat(q)])
