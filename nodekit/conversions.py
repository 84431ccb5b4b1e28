"""Message <-> numpy conversions shared by every robot's nodes."""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Pose, PoseStamped
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import JointState, Joy


def pressed(msg: Joy) -> bool:
    """The first button of a Joy message: how the master console sends its clutch and
    operator-presence pedals."""
    return bool(msg.buttons and msg.buttons[0])


def pose_to_np(pose: Pose) -> tuple[np.ndarray, Rotation] | None:
    """(position, rotation) of a Pose, or None when any field is not finite or the
    quaternion is degenerate."""
    p, q = pose.position, pose.orientation
    v = (p.x, p.y, p.z, q.x, q.y, q.z, q.w)
    if not all(math.isfinite(x) for x in v):
        return None
    quat = np.array(v[3:])
    n = float(np.linalg.norm(quat))
    if n < 1e-6:
        return None
    return np.array(v[:3]), Rotation.from_quat(quat / n)


def np_to_pose_stamped(p: np.ndarray, rot: Rotation | None, stamp: Time,
                       frame_id: str = '') -> PoseStamped:
    msg = PoseStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(x) for x in p)
    q = (0.0, 0.0, 0.0, 1.0) if rot is None else rot.as_quat()
    (msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z,
     msg.pose.orientation.w) = (float(x) for x in q)
    return msg


def joint_state(names: Sequence[str], position: Sequence[float], stamp: Time,
                velocity: Sequence[float] = (), effort: Sequence[float] = ()) -> JointState:
    msg = JointState(name=list(names), position=[float(x) for x in position],
                     velocity=[float(x) for x in velocity], effort=[float(x) for x in effort])
    msg.header.stamp = stamp
    return msg


def finite_joint_values(msg: JointState, names: Sequence[str]) -> np.ndarray | None:
    """Positions of ``names`` from a JointState (any order), None if missing or not finite."""
    try:
        idx = [msg.name.index(n) for n in names]
    except ValueError:
        return None
    vals = np.array([msg.position[i] for i in idx]) if len(msg.position) >= len(msg.name) \
        else None
    if vals is None or not np.all(np.isfinite(vals)):
        return None
    return vals
