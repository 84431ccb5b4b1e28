"""force_driver: strain-gauge signals -> ``muscles/measured_force`` (JointState, one entry per
muscle, effort = tension in N), each the mean of the last ``window`` samples (the seed
samples the analog inputs 40 times per control period and averages them against
interference), on receipt of each block and with its stamp. In: ``force_sensors/raw``
(lab_robots_msgs/AnalogBlock, samples x 12 volts). Malformed or non-finite blocks are
rejected.
"""
from __future__ import annotations

import numpy as np
from sensor_msgs.msg import JointState
from lab_robots_msgs.msg import AnalogBlock

from delta_robot.devices.sensors import ForceSensorParams, volts_to_force
from delta_robot.parameters import MUSCLES
from nodekit.conversions import joint_state
from nodekit.diagnostics import WARN
from nodekit.node import LabNode
from nodekit.runtime import run_node
from nodekit.params import Param


class ForceDriver(LabNode):
    PARAMS = {
        'window': Param(40, 'samples averaged per channel', range=(1, 10000)),
        'range_n': Param(2000.0, 'sensor range (+/-)', range=(1.0, 1e6)),
        'range_v': Param(10.0, 'output range (+/-)', range=(0.1, 100.0)),
    }

    def __init__(self) -> None:
        super().__init__('force_driver')
        self.sensor = ForceSensorParams(self.p.range_n, self.p.range_v)
        self.buf = np.zeros((self.p.window, 12))
        self.filled = 0
        self.rejected = 0
        self.pub = self.create_publisher(JointState, 'muscles/measured_force', self.qos_stream)
        self.create_subscription(AnalogBlock, 'force_sensors/raw', self.on_raw, self.qos_stream)
        self.add_status('forces', lambda: (WARN if self.rejected else 0, 'averaging',
                                           {'rejected_blocks': self.rejected}))

    def on_raw(self, msg: AnalogBlock) -> None:
        data = np.asarray(msg.data, dtype=float)
        if msg.channels != 12 or data.size == 0 or data.size % 12 or \
                not np.all(np.isfinite(data)):
            self.rejected += 1
            return
        block = data.reshape(-1, 12)[-self.p.window:]
        n = block.shape[0]
        self.buf = np.roll(self.buf, -n, axis=0)
        self.buf[-n:] = block
        self.filled = min(self.filled + n, self.p.window)
        mean = self.buf[-self.filled:].mean(axis=0)
        self.pub.publish(joint_state(MUSCLES, [], msg.header.stamp,
                                     effort=volts_to_force(self.sensor, mean)))


def main() -> None:
    run_node(ForceDriver)


if __name__ == '__main__':
    main()
