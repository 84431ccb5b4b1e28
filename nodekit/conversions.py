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
    if not 1e-6 <= n < math.inf:     # components near 1e308: the norm overflows (fuzzing)
        return None
    return np.array(v[:3]), Rotation.from_quat(quat / n)


def pose_parts(pose: Pose) -> tuple[np.ndarray, tuple[float, float, float, float]] | None:
    """(position, unit quaternion x y z w) of a Pose without scipy (the per-sample path),
    or None when any field is not finite or the quaternion is degenerate."""
    p, q = pose.position, pose.orientation
    x, y, z, qx, qy, qz, qw = p.x, p.y, p.z, q.x, q.y, q.z, q.w
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z) and math.isfinite(n)) \
            or n < 1e-6:
        return None
    return np.array([x, y, z]), (qx / n, qy / n, qz / n, qw / n)


def z_axis(q: tuple[float, float, float, float]) -> np.ndarray:
    """The rotated z axis (third column of the rotation matrix) of a unit quaternion."""
    x, y, z, w = q
    return np.array([2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)])


def pitch(q: tuple[float, float, float, float]) -> float:
    """The second of the extrinsic x-y-z Euler angles (scipy's as_euler('xyz')[1])."""
    x, y, z, w = q
    return math.asin(max(-1.0, min(1.0, 2.0 * (w * y - x * z))))


def fill_pose(msg: PoseStamped, p: np.ndarray,
              q: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0),
              stamp: Time | None = None) -> PoseStamped:
    """Write a position and quaternion into a preallocated PoseStamped (no allocation)."""
    if stamp is not None:
        msg.header.stamp = stamp
    pos, ori = msg.pose.position, msg.pose.orientation
    pos.x, pos.y, pos.z = float(p[0]), float(p[1]), float(p[2])
    ori.x, ori.y, ori.z, ori.w = q
    return msg


def joint_state(names: Sequence[str], position: Sequence[float], stamp: Time,
                velocity: Sequence[float] = (), effort: Sequence[float] = ()) -> JointState:
    msg = JointState(name=list(names), position=[float(x) for x in position],
                     velocity=[float(x) for x in velocity], effort=[float(x) for x in effort])
    msg.header.stamp = stamp
    return msg


def finite_joint_values(msg: JointState, names: Sequence[str]) -> np.ndarray | None:
    """Positions of ``names`` from a JointState (any order), None if missing or not finite."""
    name, position = msg.name, msg.position
    if len(position) < len(name):
        return None
    try:
        vals = [position[name.index(n)] for n in names]
    except ValueError:
        return None
    # math.isfinite over the floats: a node checks every message, np.isfinite costs 4x more
    return np.array(vals) if all(map(math.isfinite, vals)) else None
