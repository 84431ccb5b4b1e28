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

from esd_robot.arm_model import ARMS
from esd_robot import kinematics as kin
from esd_robot.parameters import ARM_LENGTH
from nodekit.conversions import pose_parts
from nodekit.node import WARN, LabNode, run_node, stamp_ns
from nodekit.params import Param

CONFIG_NAMES = ('theta_x', 'theta_y', 'insertion')
MM = 1e-3


class Ik(LabNode):
    PARAMS = {
        'arm_length_mm': ARM_LENGTH,
        'bend_limit_rad': Param(float(kin.BEND_LIMIT_RAD), 'bending limit', range=(0.0, 2.2),
                                live=True),
        'insertion_min_mm': Param(0.0, 'insertion range start', range=(-100.0, 500.0), live=True),
        'insertion_max_mm': Param(60.0, 'insertion range end', range=(0.0, 500.0), live=True),
        'velocity_filter': Param(0.2, 'velocity low-pass weight per sample', range=(0.001, 1.0),
                                 live=True),
    }

    def __init__(self) -> None:
        super().__init__('ik')
        self.last: dict[str, tuple[float, np.ndarray] | None] = {a: None for a in ARMS}
        self.vel = {a: np.zeros(3) for a in ARMS}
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
        d_c = float(np.clip(d_ins, self.p.insertion_min_mm, self.p.insertion_max_mm))
        if not ok or d_c != d_ins:
            self.clamped[arm] += 1
            self.report_recurring(f'{arm} boundary', f'{arm}: target outside the workspace, '
                                  'held at the boundary')
        q = np.array([theta[0], theta[1], d_c * MM])
        t = stamp_ns(msg.header.stamp) * 1e-9
        last = self.last[arm]
        if last is not None and t > last[0]:
            raw = (q - last[1]) / (t - last[0])
            a = self.p.velocity_filter
            self.vel[arm] = (1 - a) * self.vel[arm] + a * raw
        self.last[arm] = (t, q)
        out = self.out[arm]
        out.header.stamp = msg.header.stamp
        out.position = q.tolist()
        out.velocity = self.vel[arm].tolist()
        self.pub[arm].publish(out)
        self.count(f'{arm}/configuration/setpoint_js')


def main() -> None:
    run_node(Ik)


if __name__ == '__main__':
    main()
