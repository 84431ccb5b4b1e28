"""trajectory: the prescribed platform pose on ``setpoint_cp`` (PoseStamped, m; orientation
from the XYZ Euler angles) at ``rate_hz``.

Sources (``mode``): ``tracking`` plays the named trajectories of Tables 2-4 in turn (a move
to each start pose, a settle, ``periods`` periods); ``repeatability`` the five points of
eq. 24 (5 s linear moves, 5 s holds, ``cycles`` times); ``hold`` the nominal pose. The
current segment is published on ``trajectory/segment`` (StringStamped, latched: the
trajectory's name, or ``move``/``settle``) so that a bag can be cut into the experiment's
parts. With ``exit_when_done`` the node exits when the program ends.
"""
from __future__ import annotations

import time

from geometry_msgs.msg import PoseStamped
from lab_robots_msgs.msg import StringStamped

from delta_robot import trajectories as tj
from delta_robot.pose import pose_msg
from nodekit import qos
from nodekit.node import LabNode, run_node
from nodekit.params import Param, ParameterError


class Trajectory(LabNode):
    PARAMS = {
        'mode': Param('tracking', 'program', choices=('tracking', 'repeatability', 'hold')),
        'trajectories': Param(list(tj.TRAJECTORIES), 'tracking: names, in order'),
        'periods': Param(2.0, 'tracking: periods of each trajectory', range=(0.1, 100.0)),
        'move_s': Param(3.0, 'tracking: move to each start pose', range=(0.1, 60.0)),
        'settle_s': Param(2.0, 'tracking: hold at the start pose', range=(0.0, 60.0)),
        'cycles': Param(117, 'repeatability: cycles through P1..P5', range=(1, 10000)),
        'rate_hz': Param(100.0, 'setpoint rate', range=(1.0, 2000.0)),
        'start_s': Param(3.0, 'hold the nominal pose this long first', range=(0.0, 600.0)),
        'exit_when_done': Param(False, 'exit when the program has been played'),
    }

    def __init__(self) -> None:
        super().__init__('trajectory')
        p = self.p
        unknown = [n for n in p.trajectories if n not in tj.TRAJECTORIES]
        if unknown:
            raise ParameterError('trajectories', unknown, 'names of ' + ', '.join(tj.TRAJECTORIES))
        if p.mode == 'tracking':
            self.program = tj.tracking_program(p.trajectories, p.periods, p.move_s, p.settle_s)
        elif p.mode == 'repeatability':
            self.program = tj.repeatability_program(p.cycles)
        else:
            self.program = tj.Program([tj.Segment('hold', 1e9, tj.linear(tj.NOMINAL,
                                                                          tj.NOMINAL, 0), False)])
        self.pub = self.create_publisher(PoseStamped, 'setpoint_cp', qos.STREAM)
        self.seg_pub = self.create_publisher(StringStamped, 'trajectory/segment', qos.STATE)
        self.segment = -1
        self.t0 = time.monotonic() + p.start_s
        self.done = False
        self.create_loop('setpoint', p.rate_hz, self.tick)
        self.add_status('program', lambda: (0, self._segment_name(), {
            'duration_s': f'{self.program.duration:.1f}', 'segment': self.segment}))

    def _segment_name(self) -> str:
        if self.segment < 0:
            return 'start'
        return self.program.segments[self.segment].name

    def tick(self) -> None:
        t = time.monotonic() - self.t0
        stamp = self.get_clock().now().to_msg()
        if t < 0:
            self.pub.publish(pose_msg(tj.NOMINAL, stamp))
            return
        if t > self.program.duration:
            if not self.done:
                self.done = True
                self._publish_segment('done', stamp)
                self.get_logger().info('program done')
                if self.p.exit_when_done:
                    raise SystemExit(0)
        p, i, _ = self.program.at(min(t, self.program.duration))
        if i != self.segment and not self.done:
            self.segment = i
            self._publish_segment(self.program.segments[i].name, stamp)
        self.pub.publish(pose_msg(p, stamp))

    def _publish_segment(self, name: str, stamp) -> None:
        msg = StringStamped(string=name)
        msg.header.stamp = stamp
        self.seg_pub.publish(msg)


def main() -> None:
    run_node(Trajectory)


if __name__ == '__main__':
    main()
