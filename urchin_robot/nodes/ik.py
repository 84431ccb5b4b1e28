"""ik: ``foot_targets`` (PoseArray in ``urchin_body``: spike i's contact point) ->
``setpoint_js`` (one JointState, 36 joints ``<spike>_theta_1``,
``_theta_2``, ``_d_3``; rad and m; velocities by finite difference, low-passed), on receipt,
with the targets' stamp.

Eqs. 1.8-1.10 with the limits of d_3. A spike whose target is unreachable or not finite
keeps its last setpoint (counted on /diagnostics); the others are solved.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseArray
from sensor_msgs.msg import JointState

from nodekit.filters import VelocityEstimator
from nodekit.diagnostics import WARN
from nodekit.node import LabNode
from nodekit.runtime import run_node
from nodekit.params import Param
from nodekit.stamps import stamp_to_s
from urchin_robot.kinematics import body_to_spike, ik, spike_frames
from urchin_robot.parameters import GEOMETRY, JOINTS


class Ik(LabNode):
    PARAMS = {**GEOMETRY,
              'velocity_filter': Param(0.5, 'velocity low-pass weight', range=(0.001, 1.0),
                                       live=True)}

    def __init__(self) -> None:
        super().__init__('ik')
        self.q: np.ndarray | None = None
        self.vel = VelocityEstimator(self.p.velocity_filter)
        self.refused = 0
        self.frames = spike_frames(self.p.shell_radius_m)
        self.pub = self.create_publisher(JointState, 'setpoint_js', self.qos_stream)
        self.out = JointState(name=list(JOINTS))
        self.create_subscription(PoseArray, 'foot_targets', self.on_targets, self.qos_stream)
        self.add_status('ik', lambda: (WARN if self.refused else 0, 'solving',
                                       {'refused_targets': self.refused}))

    def on_parameters(self, names: set[str]) -> None:
        for est in (self.vel,):
            est.weight = self.p.velocity_filter

    def on_targets(self, msg: PoseArray) -> None:
        if len(msg.poses) != 12:
            self.refused += 12
            return
        x = body_to_spike(np.array([(p.position.x, p.position.y, p.position.z)
                                    for p in msg.poses]), self.frames)
        q, ok = ik(x, self.p.contact_offset_m, self.p.prism_length_m)
        ok &= np.all(np.isfinite(x), axis=1)
        if not ok.all():
            self.refused += int((~ok).sum())
            self.report_recurring('unreachable', f'unreachable foot targets for spikes '
                                  f'{np.flatnonzero(~ok).tolist()}: holding them')
            if self.q is None:
                q = np.where(ok[:, None], q, 0.0)   # none held yet: answer all the same
            q = np.where(ok[:, None], q, self.q)
        vel = self.vel.update(stamp_to_s(msg.header.stamp), q)
        self.q = q
        out = self.out
        out.header.stamp = msg.header.stamp
        out.position, out.velocity = q.ravel().tolist(), vel.ravel().tolist()
        self.pub.publish(out)


def main() -> None:
    run_node(Ik)


if __name__ == '__main__':
    main()
