"""gait: ``cmd_vel`` (TwistStamped) -> ``foot_targets`` (geometry_msgs/PoseArray, frame
``urchin_body``: pose i is spike i's contact-point target, m;
spikes 0-5 lower, 6-11 upper) at ``rate_hz`` on the node's clock (a source: simulated under
lockstep, the samples on the grid k / rate_hz; the sample at t then uses the walk command
stamped at or before ``t - cmd_delay_s``, and waits for the console to reach it).

urchin_robot.gait: quintic transfer phases, constant-velocity stance, a wave gait with at
least three lower spikes in stance at every instant. Non-finite commands are rejected; a
silent console (``cmd_timeout_s``) stops the walk: transfers under way land, then every
lower spike stands in stance. A roll command (angular.y > 0) extends the rear lower spike
in a kick (``kick_s``) while standing. While the controller (``devices``) is not ENABLED
(it paused for a quick-stopped mock, or after a hang) the walk's phase is frozen, and a step
is at most ``max_dt_s``: after a hang the feet go on from where they were (test_faults,
docs/safety.md), not from where the walk would be by then.
"""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Pose, PoseArray, TwistStamped
from lab_robots_msgs.msg import OperatingState

from nodekit import qos
from nodekit.lockstep import Gate, Join, SamplingClock
from nodekit.node import LabNode, stamp_from_ns, stamp_ns
from nodekit.runtime import run_node
from nodekit.params import Param, ParameterError
from urchin_robot.gait import FootCycle, GaitScheduler
from urchin_robot.kinematics import spike_to_body
from urchin_robot.parameters import GEOMETRY


class Gait(LabNode):
    PARAMS = {
        **GEOMETRY,
        'rate_hz': Param(50.0, 'foot target rate', range=(1.0, 1000.0)),
        'stroke_m': Param(0.026, 'R (the script: 0.03; 0.026 keeps d_3 in its stroke in '
                          'every heading)',
                          range=(0.001, 0.1)),
        't_stance_s': Param(6.5, 'stance time at the nominal speed', range=(0.1, 100.0)),
        't_transfer_s': Param(6.5, 'transfer time (<= t_stance: duty factor >= 0.5)',
                              range=(0.1, 100.0)),
        'foot_x_m': Param(0.10, 'x_e of the stroke centre (the seed: 0.09 for one spike)',
                          range=(0.0, 0.3)),
        'foot_y_m': Param(3 * math.sqrt(3) * 1e-2, 'y_e during stance', range=(0.0, 0.3)),
        'lift_y_m': Param(0.042, 'y_e at the top of the transfer', range=(0.0, 0.3)),
        'lift_velocity_m_s': Param(0.0, 'y velocity at the top (the script: 0.02, which makes '
                                   'the foot overshoot into the ground before touchdown)',
                                   range=(-1.0, 1.0)),
        'max_speed': Param(0.01, 'walking speed limit, m/s', range=(0.0, 1.0), live=True),
        'cmd_timeout_s': Param(0.15, 'stop when cmd_vel (20 Hz) is older', range=(0.01, 60.0),
                               live=True),
        'kick_s': Param(0.5, 'duration of a rolling kick', range=(0.05, 10.0), live=True),
        'cmd_delay_s': Param(0.05, 'lockstep: the sample at t uses the walk command of t - '
                             'this, at least one console period', range=(0.0, 10.0)),
        'max_dt_s': Param(0.1, 'longest step of the walk between two samples (after a hang '
                          'the walk goes on from where it was, it does not leap)',
                          range=(0.001, 10.0), live=True),
        'devices': Param(['controller'], 'the walk stands still (its phase frozen) while one '
                         'of these reports anything but ENABLED: the feet resume where the '
                         'drives stopped'),
    }

    def __init__(self) -> None:
        super().__init__('gait')
        p = self.p
        cycle = FootCycle(stroke=p.stroke_m, t_stance=p.t_stance_s, t_transfer=p.t_transfer_s,
                          t_lift=0.5 * p.t_transfer_s, x0=p.foot_x_m, y0=p.foot_y_m,
                          y_lift=p.lift_y_m, y_lift_velocity=p.lift_velocity_m_s)
        try:
            self.gait = GaitScheduler(cycle, p.shell_radius_m)
        except ValueError as err:
            raise ParameterError('t_transfer_s', p.t_transfer_s, str(err)) from err
        self.speed, self.heading = 0.0, 0.0
        self.kick_until = 0
        self.rejected = 0
        self.cmd = Gate(self.sim_time, p.cmd_delay_s)
        self.join = Join([self.cmd], self.tick)
        self.pub = self.create_publisher(PoseArray, 'foot_targets', self.qos_stream)
        self.create_subscription(TwistStamped, 'cmd_vel', self.on_cmd, self.qos_stream)
        self.wd = self.create_watchdog('cmd_vel', p.cmd_timeout_s, 'stop')
        self.msg = PoseArray()
        self.msg.header.frame_id = 'urchin_body'       # in the TF tree (the shape node's)
        self.msg.poses = [Pose() for _ in range(12)]
        self.last: int | None = None
        self.device_states = {n: 'ENABLED' for n in p.devices if n}   # unheard: ENABLED
        for n in self.device_states:
            self.create_subscription(OperatingState, f'{n}/operating_state',
                                     lambda m, n=n: self.device_states.__setitem__(n, m.state),
                                     qos.STATE)
        self.sampler = SamplingClock(self, 'targets', p.rate_hz, self.join.trigger)
        self.add_status('gait', lambda: (0, 'walking' if self.speed > 0 else 'standing', {
            'speed_m_s': f'{self.speed:.4f}', 'heading_deg': f'{math.degrees(self.heading):.1f}',
            'in_stance': int(self.stance[:6].sum()) if hasattr(self, 'stance') else 6,
            'rejected_commands': self.rejected}))

    def on_cmd(self, msg: TwistStamped) -> None:
        t = msg.twist
        v = (t.linear.x, t.linear.y, t.angular.y)
        if not all(math.isfinite(x) for x in v):
            self.rejected += 1
            self.report_recurring('nan', 'non-finite cmd_vel rejected')
            return
        self.wd.feed()
        self.cmd.put(stamp_ns(msg.header.stamp), v)
        self.join.retry()

    def apply(self, t_ns: int) -> None:
        """The walk command in force at t (latest by the gate), and a kick it asks for."""
        got = self.cmd.at(t_ns)
        if got is None or t_ns - got[0] > self.p.cmd_timeout_s * 1e9:
            self.speed = 0.0                            # a silent console stops the walk
            return
        vx, vy, roll = got[1]
        self.speed = min(math.hypot(vx, vy), self.p.max_speed)
        if self.speed > 0:
            self.heading = math.atan2(vy, vx)
        if roll > 0 and self.speed == 0 and t_ns > self.kick_until:
            self.kick_until = t_ns + int(self.p.kick_s * 1e9)
            self.get_logger().info('rolling kick')

    def tick(self, t_ns: int) -> None:
        dt = 0.0 if self.last is None else min((t_ns - self.last) * 1e-9, self.p.max_dt_s)
        self.last = t_ns
        if any(s != 'ENABLED' for s in self.device_states.values()):
            dt = 0.0                     # the drives are paused: the walk waits for them
        self.apply(t_ns)
        targets, _, self.stance = self.gait.step(dt, self.speed, self.heading)
        if t_ns < self.kick_until:
            # the lower spike opposite to the heading extends: its contact point moves out
            # along the spike axis by the d_3 stroke (IK clamps to the limit)
            rear = int(np.argmin(self.gait.frames[:6, 0, 0] * math.cos(self.heading)
                                 + self.gait.frames[:6, 1, 0] * math.sin(self.heading)))
            t = targets[rear]
            targets[rear] = t * (1.0 + 0.04 / max(np.linalg.norm(t), 1e-9))
        self.msg.header.stamp = stamp_from_ns(t_ns)
        for pose, x in zip(self.msg.poses, spike_to_body(targets, self.gait.frames)):
            pose.position.x, pose.position.y, pose.position.z = (float(v) for v in x)
            pose.orientation.w = 1.0
        self.pub.publish(self.msg)


def main() -> None:
    run_node(Gait)


if __name__ == '__main__':
    main()
