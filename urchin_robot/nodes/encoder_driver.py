"""encoder_driver: raw joint sensor readings (``joint_sensors/raw``) -> ``measured_js`` (rad,
m, with velocities from a low-passed difference), stamped with the reading's stamp.

Calibration parameters match the sensors (counts per revolution, zero offset, potentiometer
resolution). Readings that are not finite, or jump further than ``max_step`` in one sample
than ``max_step`` from the previous reading (a glitch) are dropped for that joint (its last
value holds for that sample, counted on /diagnostics).
"""
from __future__ import annotations

import numpy as np
from sensor_msgs.msg import JointState

from nodekit.filters import VelocityEstimator
from nodekit.diagnostics import WARN
from nodekit.node import LabNode
from nodekit.runtime import run_node
from nodekit.params import Param
from nodekit.stamps import stamp_to_s
from urchin_robot.parameters import JOINTS


class EncoderDriver(LabNode):
    PARAMS = {
        'counts_per_rev': Param(65536, 'revolute encoder resolution', range=(16, 1 << 24)),
        'zero_counts': Param(32768, 'count at 0 rad', range=(0, 1 << 24)),
        'linear_resolution_m': Param(1e-5, 'd_3 potentiometer resolution', range=(1e-9, 0.01)),
        'velocity_filter': Param(0.8, 'velocity low-pass weight (its lag is in the '
                                 'controller\'s D loop: keep it near 1)', range=(0.001, 1.0)),
        'max_step': Param([0.2, 0.2, 0.01], 'largest plausible change per sample',
                          range=(1e-6, 10.0), length=3),
    }

    def __init__(self) -> None:
        super().__init__('encoder_driver')
        self.q: np.ndarray | None = None
        self.raw_last: np.ndarray | None = None
        self.vel = VelocityEstimator(self.p.velocity_filter)
        self.glitches = 0
        self.max_step = np.tile(self.p.max_step, 12)
        self.pub = self.create_publisher(JointState, 'measured_js', self.qos_stream)
        self.out = JointState(name=list(JOINTS))
        self.create_subscription(JointState, 'joint_sensors/raw', self.on_raw, self.qos_stream)
        self.add_status('sensors', lambda: (WARN if self.glitches else 0, 'reading',
                                            {'dropped_readings': self.glitches}))

    def on_raw(self, msg: JointState) -> None:
        self.count('joint_sensors/raw')
        if list(msg.name) != JOINTS or len(msg.position) != 36:
            self.glitches += 36
            return
        raw = np.array(msg.position).reshape(12, 3)
        q = np.empty((12, 3))
        q[:, :2] = (raw[:, :2] - self.p.zero_counts) * (2 * np.pi / self.p.counts_per_rev)
        q[:, 2] = raw[:, 2] * self.p.linear_resolution_m
        q = q.ravel()
        t = stamp_to_s(msg.header.stamp)
        if self.q is not None:
            # a glitch is a single reading far from both neighbours: compared with the last
            # raw reading, so a real fast motion is accepted one sample later
            last_raw = self.raw_last if self.raw_last is not None else self.q
            self.raw_last = q.copy()
            bad = ~np.isfinite(q) | (np.abs(q - last_raw) > self.max_step)
            if bad.any():
                self.glitches += int(bad.sum())
                q = np.where(bad, self.q, q)
        elif not np.all(np.isfinite(q)):
            return
        vel = self.vel.update(t, q)
        self.q = q
        out = self.out
        out.header.stamp = msg.header.stamp
        out.position, out.velocity = q.tolist(), vel.tolist()
        self.pub.publish(out)
        self.count('measured_js')


def main() -> None:
    run_node(EncoderDriver)


if __name__ == '__main__':
    main()
