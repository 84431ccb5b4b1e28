"""shape: the Delta manipulator's shape for a 3-D view (delta_robot.shape), never in the
control path.

In (sampled at ``rate_hz``, nodekit.shape_node): ``actuators/measured_js`` and
``measured_cp`` (the drive angles and the platform pose the FK computed from them),
``actuators/setpoint_js`` and ``setpoint_cp`` (the setpoint). Out: ``/tf``
(``delta_base`` -> ``delta_platform``, measured, and ``delta_platform_setpoint``),
``markers`` (MarkerArray: base, arms, links, platform, measured and the setpoint's ghost).
"""
from __future__ import annotations

from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from delta_robot import shape
from delta_robot.parameters import ACTUATORS, GEOMETRY, geometry
from delta_robot.pose import pose_from_msg
from nodekit.conversions import finite_joint_values
from nodekit.runtime import run_node
from nodekit.shape_node import SHAPE_PARAMS, ShapeNode


class DeltaShape(ShapeNode):
    PARAMS = {**SHAPE_PARAMS, **GEOMETRY}

    def __init__(self) -> None:
        super().__init__('shape')
        self.g = geometry(self.p)
        self.q = self.sample(JointState, 'actuators/measured_js')
        self.pose = self.sample(PoseStamped, 'measured_cp')
        self.q_sp = self.sample(JointState, 'actuators/setpoint_js')
        self.pose_sp = self.sample(PoseStamped, 'setpoint_cp')
        self.base = shape.base_shape(self.g)

    def _state(self, js, ps):
        j, p = js.latest(), ps.latest()
        q = finite_joint_values(j, ACTUATORS) if j is not None else None
        pose = pose_from_msg(p) if p is not None else None
        return None if q is None or pose is None else (q, pose)

    def compute(self):
        frames, measured, setpoint = [], list(self.base), []
        m = self._state(self.q, self.pose)
        if m is not None:
            frames.append(shape.platform_frame(m[1]))
            measured += shape.moving_shape(self.g, *m)
        s = self._state(self.q_sp, self.pose_sp)
        if s is not None:
            frames.append(shape.platform_frame(s[1], '_setpoint'))
            setpoint += shape.moving_shape(self.g, *s)
        return (frames, measured, setpoint) if frames else None


def main() -> None:
    run_node(DeltaShape)


if __name__ == '__main__':
    main()
