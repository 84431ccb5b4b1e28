"""demo_device: a mock 1-DoF joint (first-order lag, encoder noise and quantisation).

Subscribes ``servo_jp`` (JointState, position command), publishes ``measured_js`` at
``rate_hz``; a CRTK device (``~/operating_state``, ``~/state_command``); a silent command
input holds the last position.
"""
import math

import numpy as np
from sensor_msgs.msg import JointState

from nodekit import qos
from nodekit.node import LabNode
from nodekit.runtime import run_node
from nodekit.params import Param


class DemoDevice(LabNode):
    PARAMS = {
        'rate_hz': Param(100.0, 'feedback rate', range=(1.0, 1000.0)),
        'time_constant_s': Param(0.05, 'first-order lag of the joint', range=(1e-3, 10.0),
                                 live=True),
        'position_limit_rad': Param(1.5, 'command clamp', range=(0.0, 3.2), live=True),
        'noise_rad': Param(1e-4, 'encoder noise (1 sigma)', range=(0.0, 0.1), live=True),
        'resolution_rad': Param(2 * math.pi / 4096, 'encoder quantum', range=(0.0, 0.1), live=True),
        'command_timeout_s': Param(0.5, 'servo_jp watchdog timeout', range=(0.01, 10.0)),
        'auto_enable': Param(False, 'start ENABLED instead of DISABLED'),
    }

    def __init__(self) -> None:
        super().__init__('demo_device')
        self.q = 0.0
        self.q_cmd = 0.0
        self.rng = np.random.default_rng(0)
        self.setup_operating_state('ENABLED' if self.p.auto_enable else 'DISABLED')
        self.cmd_wd = self.create_watchdog('servo_jp', self.p.command_timeout_s, 'hold')
        self.pub = self.create_publisher(JointState, 'measured_js', qos.STREAM)
        self.create_subscription(JointState, 'servo_jp', self.on_cmd, qos.STREAM)
        self.loop = self.create_loop('feedback', self.p.rate_hz, self.step)

    def on_cmd(self, msg: JointState) -> None:
        if len(msg.position) != 1 or not math.isfinite(msg.position[0]):
            self.get_logger().warning('servo_jp rejected: need one finite position')
            return
        lim = self.p.position_limit_rad
        self.q_cmd = min(max(msg.position[0], -lim), lim)
        self.cmd_wd.feed()

    def step(self) -> None:
        dt = 1.0 / self.p.rate_hz
        if self._state().enabled and not self.cmd_wd.stale:
            self.q += (self.q_cmd - self.q) * (1.0 - math.exp(-dt / self.p.time_constant_s))
        meas = self.q + self.rng.normal(0.0, self.p.noise_rad)
        if self.p.resolution_rad > 0:
            meas = round(meas / self.p.resolution_rad) * self.p.resolution_rad
        msg = JointState(name=['joint'], position=[meas])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.pub.publish(msg)


def main() -> None:
    run_node(DemoDevice)


if __name__ == '__main__':
    main()
