"""shape: the sea-urchin robot's shape for a 3-D view (urchin_robot.shape), never in the
control path.

In (sampled at ``rate_hz``, nodekit.shape_node): ``measured_js`` and ``setpoint_js`` (the
36 spike joints), ``odom`` (the body's planar pose). Out: ``/tf`` (``odom`` ->
``urchin_body``; ``spike_<name>`` -> ``foot_<name>``, measured, and ``foot_<name>_setpoint``),
``/tf_static`` (``urchin_body`` -> ``spike_<name>``, Table 1.1), ``markers`` (MarkerArray:
the shell, the spikes, the feet, green on the ground; the setpoint's ghost).
"""
from __future__ import annotations

import math

from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from nodekit.conversions import finite_joint_values
from nodekit.runtime import run_node
from nodekit.shape_node import SHAPE_PARAMS, ShapeNode
from urchin_robot import shape
from urchin_robot.parameters import GEOMETRY, JOINTS


class UrchinShape(ShapeNode):
    PARAMS = {**SHAPE_PARAMS, **GEOMETRY}

    def __init__(self) -> None:
        super().__init__('shape')
        p = self.p
        self.geo = (p.contact_offset_m, p.prism_length_m)
        self.q = self.sample(JointState, 'measured_js')
        self.q_sp = self.sample(JointState, 'setpoint_js')
        self.odom = self.sample(Odometry, 'odom')
        self.publish_static(shape.spike_frames(p.shell_radius_m))

    def _joints(self, s):
        m = s.latest()
        q = finite_joint_values(m, JOINTS) if m is not None else None
        return None if q is None else q.reshape(12, 3)

    def compute(self):
        r_s = self.p.shell_radius_m
        frames, measured, setpoint = [], [], []
        o = self.odom.latest()
        x = y = yaw = 0.0
        if o is not None:
            pp, q = o.pose.pose.position, o.pose.pose.orientation
            vals = (pp.x, pp.y, q.z, q.w)
            if all(math.isfinite(v) for v in vals):
                x, y, yaw = pp.x, pp.y, 2.0 * math.atan2(q.z, q.w)
        frames.append(shape.odom_frame(x, y, yaw, r_s))
        q = self._joints(self.q)
        if q is not None:
            frames += shape.foot_frames(q, *self.geo)
            measured += shape.spikes_shape(q, r_s, *self.geo)
        q_sp = self._joints(self.q_sp)
        if q_sp is not None:
            frames += shape.foot_frames(q_sp, *self.geo, '_setpoint')
            setpoint += shape.spikes_shape(q_sp, r_s, *self.geo)[1:]     # no second shell
        return (frames, measured, setpoint) if measured or setpoint else None


def main() -> None:
    run_node(UrchinShape)


if __name__ == '__main__':
    main()
