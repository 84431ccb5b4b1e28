"""demo_monitor: enables demo_device, drives it along a sine and reports tracking.

Sends ``enable`` on ``<device>/state_command`` (lab_robots_msgs/StringStamped) until the
device's ``<device>/operating_state`` (lab_robots_msgs/OperatingState) says ENABLED, streams
``servo_jp``, and logs the tracking error once a second. Exits by itself after ``run_s``
seconds.
"""
import math

from lab_robots_msgs.msg import OperatingState, StringStamped
from sensor_msgs.msg import JointState

from nodekit import qos
from nodekit.node import LabNode
from nodekit.runtime import run_node
from nodekit.params import Param


class DemoMonitor(LabNode):
    PARAMS = {
        'rate_hz': Param(50.0, 'command rate', range=(1.0, 1000.0)),
        'amplitude_rad': Param(0.5, 'sine amplitude', range=(0.0, 1.5), live=True),
        'period_s': Param(2.0, 'sine period', range=(0.1, 100.0), live=True),
        'run_s': Param(0.0, 'exit after this many seconds (0: run until stopped)',
                       range=(0.0, 1e6)),
        'device': Param('device', 'the device node (its <device>/operating_state and '
                        '<device>/state_command)'),
    }

    def __init__(self) -> None:
        super().__init__('demo_monitor')
        self.state = ''
        self.q_meas = math.nan
        self.t = 0.0
        self.errors: list[float] = []
        self.cmd_pub = self.create_publisher(JointState, 'servo_jp', qos.STREAM)
        self.state_pub = self.create_publisher(StringStamped, f'{self.p.device}/state_command',
                                               qos.STATE)
        self.create_subscription(OperatingState, f'{self.p.device}/operating_state',
                                 self.on_state, qos.STATE)
        self.create_subscription(JointState, 'measured_js', self.on_js, qos.STREAM)
        self.create_loop('command', self.p.rate_hz, self.step)
        self.create_timer(1.0, self.report)
        if self.p.run_s > 0:
            self.create_timer(self.p.run_s, self.finish)

    def on_state(self, msg: OperatingState) -> None:
        if msg.state != self.state:
            self.get_logger().info(f'device is {msg.state}')
        self.state = msg.state

    def on_js(self, msg: JointState) -> None:
        self.q_meas = msg.position[0]

    def step(self) -> None:
        if self.state != OperatingState.ENABLED:
            cmd = StringStamped(string='enable')
            cmd.header.stamp = self.get_clock().now().to_msg()
            self.state_pub.publish(cmd)
            return
        self.t += 1.0 / self.p.rate_hz
        q_d = self.p.amplitude_rad * math.sin(2 * math.pi * self.t / self.p.period_s)
        msg = JointState(name=['joint'], position=[q_d])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.cmd_pub.publish(msg)
        if math.isfinite(self.q_meas):
            self.errors.append(abs(q_d - self.q_meas))

    def report(self) -> None:
        if self.errors:
            mean = sum(self.errors) / len(self.errors)
            self.get_logger().info(f'tracking: mean |error| {mean:.4f} rad over '
                                   f'{len(self.errors)} samples, max {max(self.errors):.4f}')
            self.errors.clear()

    def finish(self) -> None:
        self.request_exit(0, 'done')


def main() -> None:
    run_node(DemoMonitor)


if __name__ == '__main__':
    main()
