"""master_console: the operator's walk command ``cmd_vel`` (geometry_msgs/TwistStamped, the
ROS 2 Jazzy convention; body frame: linear.x/y = walking velocity, i.e. speed and heading;
all zero = stop; angular.y > 0 = a rolling kick) at ``rate_hz`` on the node's clock
(simulated under lockstep: the samples on the grid k / rate_hz, stamped with it).

``source: scripted`` plays ``script``: a list of "duration speed heading_deg" segments
(speed in m/s; the word ``roll`` for a kick), then stops (and exits with
``exit_when_done``). ``source: keyboard`` reads a terminal: w/s faster/slower, a/d turn the
heading by 15 deg, space stop, r roll, q quit.
"""
from __future__ import annotations

import math

from geometry_msgs.msg import TwistStamped

from nodekit.keyboard import KeyReader
from nodekit.lockstep import SamplingClock
from nodekit.node import LabNode, stamp_from_ns
from nodekit.runtime import run_node
from nodekit.params import Param, ParameterError


def parse_script(lines: list[str]) -> list[tuple[float, float, float, bool]]:
    out = []
    for line in lines:
        parts = line.split()
        try:
            if len(parts) == 2 and parts[1] == 'roll':
                out.append((float(parts[0]), 0.0, 0.0, True))
            else:
                d, v, h = (float(x) for x in parts)
                out.append((d, v, math.radians(h), False))
        except ValueError as err:
            raise ParameterError('script', line, '"duration speed heading_deg" or '
                                 '"duration roll"') from err
        if out[-1][0] < 0 or not all(math.isfinite(x) for x in out[-1][:3]):
            raise ParameterError('script', line, 'finite values, duration >= 0')
    return out


KEY_HELP = 'w/s faster/slower, a/d turn 15 deg, space stop, r rolling kick, q quit'


class MasterConsole(LabNode):
    PARAMS = {
        'source': Param('scripted', 'scripted or keyboard', choices=('scripted', 'keyboard')),
        'script': Param(['3 0 0', '40 0.004 0', '5 0 0'], 'segments "duration speed heading"'),
        'rate_hz': Param(20.0, 'publication rate', range=(1.0, 1000.0)),
        'max_speed': Param(0.01, 'speed limit, m/s', range=(0.0, 1.0), live=True),
        'exit_when_done': Param(False, 'exit at the end of the script'),
    }

    def __init__(self) -> None:
        super().__init__('master_console')
        self.script = parse_script(self.p.script)
        self.pub = self.create_publisher(TwistStamped, 'cmd_vel', self.qos_stream)
        self.t0: int | None = None
        self.speed, self.heading, self.roll = 0.0, 0.0, False
        self.keyboard: KeyReader | None = None
        if self.p.source == 'keyboard':
            self.keyboard = self.open_keyboard()
            if not self.keyboard.available:
                raise ParameterError('source', 'keyboard', 'a terminal on stdin (start the '
                                     'launch script from a terminal)')
            self.get_logger().info(f'keyboard: {KEY_HELP}')
        self.sampler = SamplingClock(self, 'cmd_vel', self.p.rate_hz, self.tick)

    def scripted(self, t_ns: int) -> bool:
        if self.t0 is None:
            self.t0 = t_ns
        t = (t_ns - self.t0) * 1e-9
        for d, v, h, roll in self.script:
            if t < d:
                self.speed, self.heading, self.roll = v, h, roll
                return True
            t -= d
        self.speed, self.roll = 0.0, False
        return False

    def read_keys(self) -> None:
        self.roll = False
        for c in self.keyboard.keys():
            step = 0.1 * self.p.max_speed
            if c == 'w':
                self.speed += step
            elif c == 's':
                self.speed -= step
            elif c == 'a':
                self.heading += math.radians(15)
            elif c == 'd':
                self.heading -= math.radians(15)
            elif c == ' ':
                self.speed = 0.0
            elif c == 'r':
                self.roll = True
            elif c == 'q':
                self.request_exit(0, 'q pressed: ending the session')
        if self.keyboard.lost:
            self.speed = 0.0                          # the operator is gone: stop walking

    def tick(self, t_ns: int) -> None:
        if self.p.source == 'scripted':
            running = self.scripted(t_ns)
            if not running and self.p.exit_when_done:
                self.publish(t_ns)
                self.request_exit(0, 'script done')
                return
        else:
            self.read_keys()
        self.publish(t_ns)

    def publish(self, t_ns: int) -> None:
        v = min(max(self.speed, 0.0), self.p.max_speed)
        msg = TwistStamped()
        msg.header.stamp = stamp_from_ns(t_ns)
        msg.header.frame_id = 'urchin_body'
        tw = msg.twist
        tw.linear.x, tw.linear.y = v * math.cos(self.heading), v * math.sin(self.heading)
        tw.angular.y = 1.0 if self.roll else 0.0
        self.pub.publish(msg)


def main() -> None:
    run_node(MasterConsole)


if __name__ == '__main__':
    main()
