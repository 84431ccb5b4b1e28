"""shape: the ESD platform's shape for a 3-D view (esd_robot.shape), never in the control path.

In (sampled at ``rate_hz``, nodekit.shape_node): ``<arm>/measured_cp`` (the tracked tip),
``<arm>/actuators/measured_js`` (the tool motors: direct-drive tool angles),
``<arm>/configuration/setpoint_js`` and ``<arm>/tool/setpoint_js`` (the setpoint). Out:
``/tf`` (``<arm>_base`` -> ``<arm>_tip``, measured, and ``<arm>_tip_setpoint``),
``/tf_static`` (``esd_base`` -> ``<arm>_base``, the channels), ``markers`` (MarkerArray:
each arm's backbone, tip and tool, measured and the setpoint's ghost; the carrier).
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from esd_robot import shape
from esd_robot.parameters import ARM_LENGTH
from esd_robot.joints import ARMS, CONFIG_NAMES, TOOLS, motor_names
from nodekit.conversions import finite_joint_values, pose_to_np
from nodekit.runtime import run_node
from nodekit.shape_node import SHAPE_PARAMS, ShapeNode

MM = 1e-3


class EsdShape(ShapeNode):
    PARAMS = {**SHAPE_PARAMS, 'arm_length_mm': ARM_LENGTH}

    def __init__(self) -> None:
        super().__init__('shape')
        self.measured = {a: self.sample(PoseStamped, f'{a}/measured_cp') for a in ARMS}
        self.motors = {a: self.sample(JointState, f'{a}/actuators/measured_js') for a in ARMS}
        self.config_sp = {a: self.sample(JointState, f'{a}/configuration/setpoint_js')
                          for a in ARMS}
        self.tool_sp = {a: self.sample(JointState, f'{a}/tool/setpoint_js') for a in ARMS}
        self.tool_names = {a: motor_names(a)[3:] for a in ARMS}
        self.publish_static(shape.static_frames())

    def compute(self):
        s = self.p.arm_length_mm
        frames, measured, setpoint = [], shape.carrier_shape(), []
        for a in ARMS:
            m = self.measured[a].latest()
            parsed = pose_to_np(m.pose) if m is not None else None
            motors = self.motors[a].latest()
            tool = (finite_joint_values(motors, self.tool_names[a]) if motors is not None
                    else None)
            tool = np.zeros(len(TOOLS[a])) if tool is None else tool
            if parsed is not None:
                theta, d_ins = shape.configuration_from_tip(parsed[0] / MM, parsed[1], s)
                frames.append(shape.tip_frame(a, theta, d_ins, s))
                measured += shape.arm_shape(a, theta, d_ins, tool, s)
            c = self.config_sp[a].latest()
            q = finite_joint_values(c, CONFIG_NAMES) if c is not None else None
            if q is not None:
                t = self.tool_sp[a].latest()
                tool_sp = finite_joint_values(t, TOOLS[a]) if t is not None else None
                tool_sp = tool if tool_sp is None else tool_sp
                frames.append(shape.tip_frame(a, q[:2], q[2] / MM, s, '_setpoint'))
                setpoint += shape.arm_shape(a, q[:2], q[2] / MM, tool_sp, s)
        if not frames:
            return None                          # nothing heard yet
        return frames, measured, setpoint


def main() -> None:
    run_node(EsdShape)


if __name__ == '__main__':
    main()
