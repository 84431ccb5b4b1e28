"""Platform pose p = [x, y, z (mm), alpha, beta, gamma (rad, XYZ intrinsic)] <-> PoseStamped
(metres and a quaternion, REP 103)."""
from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
from scipy.spatial.transform import Rotation

from nodekit.conversions import np_to_pose_stamped, pose_to_np


def pose_msg(p: np.ndarray, stamp: Time, frame_id: str = 'delta_base') -> PoseStamped:
    return np_to_pose_stamped(np.asarray(p[:3]) * 1e-3,
                              Rotation.from_euler('XYZ', p[3:]), stamp, frame_id)


def pose_from_msg(msg: PoseStamped) -> np.ndarray | None:
    """p (mm, rad) of a PoseStamped, None when it is not finite."""
    parsed = pose_to_np(msg.pose)
    if parsed is None:
        return None
    pos, rot = parsed
    return np.concatenate((pos * 1e3, rot.as_euler('XYZ')))
