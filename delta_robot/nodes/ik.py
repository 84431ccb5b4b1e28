"""ik: ``setpoint_cp`` (platform pose) -> ``actuators/setpoint_js`` (six actuator angles, rad,
with their velocities by finite difference for the servo's feed-forward).

The seed's IK (eqs. 6-12): both roots, the smaller |q| kept, the secondary coordinates and the
limits of eq. 21. Unreachable or non-finite poses are refused with a diagnostic and the last
reachable setpoint is held (republished, so the servo's input stays fresh).
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from delta_robot.kinematics import ik
from delta_robot.parameters import ACTUATORS, GEOMETRY, geometry
from delta_robot.pose import pose_from_msg
from nodekit.conversions import joint_state
from nodekit.filters import VelocityEstimator
from nodekit.diagnostics import WARN
from nodekit.node import LabNode
from nodekit.runtime import run_node
from nodekit.params import Param
from nodekit.stamps import stamp_to_s


class Ik(LabNode):
    PARAMS = {
        **GEOMETRY,
        'velocity_filter': Param(0.5, 'velocity low-pass weight per sample', range=(0.001, 1.0),
                                 live=True),
    }

    def __init__(self) -> None:
        super().__init__('ik')
        self.g = geometry(self.p)
        self.last_q: np.ndarray | None = None
        self.vel = VelocityEstimator(self.p.velocity_filter)
        self.refused = {'non_finite': 0, 'unreachable': 0, 'limits': 0}
        self.pub = self.create_publisher(JointState, 'actuators/setpoint_js', self.qos_stream)
        self.create_subscription(PoseStamped, 'setpoint_cp', self.on_setpoint, self.qos_stream)
        self.add_status('ik', lambda: (WARN if any(self.refused.values()) else 0, 'solving',
                                       dict(self.refused)))

    def on_parameters(self, names: set[str]) -> None:
        for est in (self.vel,):
            est.weight = self.p.velocity_filter

    def refuse(self, why: str, msg: PoseStamped) -> None:
        self.refused[why] += 1
        self.report_recurring(why, f'setpoint_cp refused ({why}); holding the last reachable '
                              'setpoint')
        if self.last_q is not None:
            self.vel.zero()
            self.pub.publish(joint_state(ACTUATORS, self.last_q, msg.header.stamp, np.zeros(6)))

    def on_setpoint(self, msg: PoseStamped) -> None:
        p = pose_from_msg(msg)
        if p is None:
            return self.refuse('non_finite', msg)
        res = ik(self.g, p)
        if not res.reachable:
            return self.refuse('unreachable', msg)
        if not res.within_limits:
            return self.refuse('limits', msg)
        q = res.q1
        vel = self.vel.update(stamp_to_s(msg.header.stamp), q)
        self.last_q = q
        self.pub.publish(joint_state(ACTUATORS, q, msg.header.stamp, vel))


def main() -> None:
    run_node(Ik)


if __name__ == '__main__':
    main()
