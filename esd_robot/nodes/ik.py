"""ik: ``<arm>/setpoint_cp`` (tip target) -> ``<arm>/configuration/setpoint_js``.

The 3-D tip target (m) with the insertion free gives the bending vector and the insertion
(esd_robot.kinematics.solve_tip_target); the published JointState carries ``theta_x, theta_y``
(rad) and ``insertion`` (m) with their velocities (finite differences, low-passed) for the
controller's feed-forward, published on receipt and stamped with the source sample's stamp.
Non-finite targets are rejected (the last setpoint holds); unreachable ones are held at the
boundary, both with a diagnostic.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from esd_robot.joints import ARMS, CONFIG_NAMES
from esd_robot import kinematics as kin
from esd_robot.parameters import ARM_LENGTH, INSERTION_MAX, INSERTION_MIN
from nodekit.arrays import clamp
from nodekit.conversions import pose_parts
from nodekit.filters import VelocityEstimator
from nodekit.diagnostics import WARN
from nodekit.node import LabNode, stamp_ns
from nodekit.runtime import run_node
from nodekit.params import Param

MM = 1e-3


class Ik(LabNode):
    PARAMS = {
        'arm_length_mm': ARM_LENGTH,
        'bend_limit_rad': Param(float(kin.BEND_LIMIT_RAD), 'bending limit', range=(0.0, 2.2),
                                live=True),
        'insertion_min_mm': INSERTION_MIN,
        'insertion_max_mm': INSERTION_MAX,
        'velocity_filter': Param(0.2, 'velocity low-pass weight per sample', range=(0.001, 1.0),
                                 live=True),
    }

    def __init__(self) -> None:
        super().__init__('ik')
        self.vel = {a: VelocityEstimator(self.p.velocity_filter) for a in ARMS}
        self.rejected = {a: 0 for a in ARMS}
        self.clamped = {a: 0 for a in ARMS}
        self.pub = {a: self.create_publisher(JointState, f'{a}/configuration/setpoint_js',
                                             self.qos_stream) for a in ARMS}
        self.out = {a: JointState(name=list(CONFIG_NAMES)) for a in ARMS}
        for a in ARMS:
            self.create_subscription(PoseStamped, f'{a}/setpoint_cp',
                                     lambda m, a=a: self.on_setpoint(a, m), self.qos_stream)
        self.add_status('ik', lambda: (WARN if any(self.rejected.values()) else 0, 'solving', {
            **{f'{a}_rejected': n for a, n in self.rejected.items()},
            **{f'{a}_at_boundary': n for a, n in self.clamped.items()}}))

    def on_parameters(self, names: set[str]) -> None:
        for est in self.vel.values():
            est.weight = self.p.velocity_filter

    def on_setpoint(self, arm: str, msg: PoseStamped) -> None:
        self.count(f'{arm}/setpoint_cp')
        self.record_latency(msg.header.stamp, 'from_console')
        parsed = pose_parts(msg.pose)
        if parsed is None:
            self.rejected[arm] += 1
            self.report_recurring(f'{arm} nan', f'{arm}: non-finite setpoint_cp rejected')
            return
        theta, d_ins, ok = kin.solve_tip_target(parsed[0] / MM, self.p.arm_length_mm,
                                                self.p.bend_limit_rad)
        d_c = clamp(d_ins, self.p.insertion_min_mm, self.p.insertion_max_mm)
        if not ok or d_c != d_ins:
            self.clamped[arm] += 1
            self.report_recurring(f'{arm} boundary', f'{arm}: target outside the workspace, '
                                  'held at the boundary')
        q = np.array([theta[0], theta[1], d_c * MM])
        vel = self.vel[arm].update(stamp_ns(msg.header.stamp) * 1e-9, q)
        out = self.out[arm]
        out.header.stamp = msg.header.stamp
        out.position = q.tolist()
        out.velocity = vel.tolist()
        self.pub[arm].publish(out)
        self.count(f'{arm}/configuration/setpoint_js')


def main() -> None:
    run_node(Ik)


if __name__ == '__main__':
    main()
