"""trajectory: the prescribed platform pose on ``setpoint_cp`` (PoseStamped, m; orientation
from the XYZ Euler angles) at ``rate_hz`` on the node's clock (simulated under lockstep: the
samples land on the grid k / rate_hz, the program's time is the sample's).

Sources (``mode``): ``tracking`` plays the named trajectories of Tables 2-4 in turn (a move
to each start pose, a settle, ``periods`` periods); ``repeatability`` the five points of
eq. 24 (5 s linear moves, 5 s holds, ``cycles`` times); ``hold`` the nominal pose;
``teleop`` follows one Omega.7 of the ESD master console (``console/<hand>/measured_cp``,
``console/clutch``, ``console/operator_present``; delta_robot.teleop_core: relative motion with
scaling, tremor filter, unreachable poses not commanded), when the teleop state machine
(nodekit.safety.teleop_state, on ``teleop/current_state``) says ENABLED: the ``devices`` (the servo
drive) ENABLED and fresh, the operator present, the clutch released, the console fresh; else
the platform holds where it is. While the devices that drove the platform are not ENABLED
(the drive paused or its device faulted: ``hold_measured`` of the state machine) the held
pose follows the platform's ``measured_cp`` (the FK; subscribed only then, 250 Hz would cost
the graph 5 % of a core for nothing the rest of the time), so a resume starts where the
platform is, not where the console had taken the setpoint meanwhile. The
current segment is published on ``trajectory/segment`` (StringStamped, latched: the
trajectory's name, or ``move``/``settle``) so that a bag can be cut into the experiment's
parts. With ``exit_when_done`` the node exits when the program ends.
"""
from __future__ import annotations

from geometry_msgs.msg import PoseStamped
from lab_robots_msgs.msg import StringStamped

from delta_robot import trajectories as tj
from delta_robot.parameters import GEOMETRY, geometry
from delta_robot.pose import pose_from_msg, pose_msg
from delta_robot.teleop_core import PlatformTeleop, PlatformTeleopConfig
from nodekit import qos
from nodekit.conversions import pose_to_np
from nodekit.lockstep import Gate, Join, SamplingClock
from nodekit.node import LabNode, stamp_from_ns, stamp_ns
from nodekit.runtime import run_node
from nodekit.params import Param, ParameterError
from nodekit.teleop_watch import TELEOP_PARAMS, TeleopWatch

_TC = PlatformTeleopConfig()


class Trajectory(LabNode):
    PARAMS = {
        **GEOMETRY,
        'mode': Param('tracking', 'program',
                      choices=('tracking', 'repeatability', 'hold', 'teleop')),
        'trajectories': Param(list(tj.TRAJECTORIES), 'tracking: names, in order'),
        'periods': Param(2.0, 'tracking: periods of each trajectory', range=(0.1, 100.0)),
        'move_s': Param(3.0, 'tracking: move to each start pose', range=(0.1, 60.0)),
        'settle_s': Param(2.0, 'tracking: hold at the start pose', range=(0.0, 60.0)),
        'cycles': Param(117, 'repeatability: cycles through P1..P5', range=(1, 10000)),
        'rate_hz': Param(100.0, 'setpoint rate', range=(1.0, 2000.0)),
        'start_s': Param(3.0, 'hold the nominal pose this long first', range=(0.0, 600.0)),
        'exit_when_done': Param(False, 'exit when the program has been played'),
        'hand': Param('left', 'teleop: the Omega.7 that drives the platform',
                      choices=('left', 'right')),
        'teleop_scale': Param(_TC.scale, 'teleop: platform mm per master mm', range=(0.01, 10.0),
                              live=True),
        'rotation_scale': Param(_TC.rotation_scale, 'teleop: platform per master rotation',
                                range=(0.0, 2.0), live=True),
        'tremor_cutoff_hz': Param(_TC.tremor_cutoff_hz, 'teleop: master low-pass',
                                  range=(0.5, 40.0)),
        'console_timeout_s': Param(0.1, 'teleop: hold the platform after', range=(0.001, 10.0)),
        'console_delay_s': Param(0.01, 'lockstep, teleop: the sample at t uses the console '
                                 'sample of t - this, at least one console period',
                                 range=(0.0, 1.0)),
        'devices': Param(['servo_drive'], 'teleop: the nodes whose operating_state must be '
                         'ENABLED for the teleop to follow'),
        **TELEOP_PARAMS,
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
            self.program = tj.Program([tj.Segment(p.mode, 1e9, tj.linear(tj.NOMINAL,
                                                                          tj.NOMINAL, 0), False)])
        self.teleop = None
        if p.mode == 'teleop':
            self.setup_teleop()
        self.pub = self.create_publisher(PoseStamped, 'setpoint_cp', self.qos_stream)
        self.out = PoseStamped()
        self.out.header.frame_id = 'delta_base'
        self.seg_pub = self.create_publisher(StringStamped, 'trajectory/segment', qos.STATE)
        self.segment = -1
        self.t0_ns: int | None = None
        self.done = False
        self.sampler = SamplingClock(self, 'setpoint', p.rate_hz, self.sample)
        self.add_status('program', lambda: (0, self._segment_name(), {
            'duration_s': f'{self.program.duration:.1f}', 'segment': self.segment}))

    def setup_teleop(self) -> None:
        p = self.p
        cfg = PlatformTeleopConfig(p.teleop_scale, p.rotation_scale, p.tremor_cutoff_hz, p.rate_hz)
        self.teleop = PlatformTeleop(cfg, geometry(p), tj.NOMINAL)
        self.watch = TeleopWatch(self, p.devices, p.state_timeout_s, p.auto_enable)
        self.console = Gate(self.sim_time, p.console_delay_s)
        self.join = Join([self.console], lambda t: self.tick(t))
        self.create_subscription(PoseStamped, f'console/{p.hand}/measured_cp', self.on_master,
                                 self.qos_stream)
        self.wd_master = self.create_watchdog(f'console/{p.hand}/measured_cp',
                                              p.console_timeout_s, 'hold')
        self.measured_sub = None
        self.measured = None
        self.add_status('teleop', lambda: (0, 'engaged' if self.teleop.engaged else 'idle', {
            'rejected_samples': self.teleop.rejected,
            'unreachable_poses': self.teleop.refused,
            'holding_measured': self.measured_sub is not None}))

    def on_parameters(self, names: set[str]) -> None:
        """The live teleop scales into the running mapping, from the present pose on."""
        if self.teleop is not None:
            self.teleop.cfg.scale = self.p.teleop_scale
            self.teleop.cfg.rotation_scale = self.p.rotation_scale
            self.teleop.recentre()

    def on_master(self, msg: PoseStamped) -> None:
        parsed = pose_to_np(msg.pose)
        if parsed is None:
            self.teleop.rejected += 1
            return
        self.wd_master.feed()
        # the core in mm, the topic in m
        self.console.put(stamp_ns(msg.header.stamp), (parsed[0] * 1e3, parsed[1]))
        self.join.retry()

    def on_measured(self, msg: PoseStamped) -> None:
        self.measured = pose_from_msg(msg)           # the latest only (None: not finite)

    def follow_measured(self, on: bool) -> None:
        """Follow the measured pose while the devices do not drive the platform."""
        if on and self.measured_sub is None:
            self.measured = None
            self.measured_sub = self.create_subscription(PoseStamped, 'measured_cp',
                                                         self.on_measured, self.qos_stream)
        elif not on and self.measured_sub is not None:
            self.destroy_subscription(self.measured_sub)
            self.measured_sub = self.measured = None
        if on and self.measured is not None:
            self.teleop.hold_at(self.measured)

    def teleop_tick(self, t_ns: int, stamp) -> None:
        got = self.console.at(t_ns)
        if got is not None:
            t_m, master = got
            self.watch.console(t_ns - t_m <= self.p.console_timeout_s * 1e9)  # by the stamps
            out = self.teleop.update(*master, self.watch.following)
            if out.at_boundary:
                self.report_recurring('boundary', 'teleop: pose unreachable, platform held')
        self.follow_measured(self.watch.sm.hold_measured)
        self.pub.publish(pose_msg(self.teleop.pose, stamp, msg=self.out))

    def _segment_name(self) -> str:
        if self.segment < 0:
            return 'start'
        return self.program.segments[self.segment].name

    def sample(self, t_ns: int) -> None:
        if self.teleop is not None:
            self.join.trigger(t_ns)        # under lockstep: once the console has reached t
        else:
            self.tick(t_ns)

    def tick(self, t_ns: int) -> None:
        if self.t0_ns is None:
            self.t0_ns = t_ns + int(self.p.start_s * 1e9)
        t = (t_ns - self.t0_ns) * 1e-9
        stamp = stamp_from_ns(t_ns)
        if t < 0:
            self.pub.publish(pose_msg(tj.NOMINAL, stamp, msg=self.out))
            return
        if t > self.program.duration:
            if not self.done:
                self.done = True
                self._publish_segment('done', stamp)
                self.get_logger().info('program done')
                if self.p.exit_when_done:
                    self.request_exit(0)
        if self.teleop is not None:
            if self.segment < 0:
                self.segment = 0
                self._publish_segment('teleop', stamp)
            return self.teleop_tick(t_ns, stamp)
        p, i, _ = self.program.at(min(t, self.program.duration))
        if i != self.segment and not self.done:
            self.segment = i
            self._publish_segment(self.program.segments[i].name, stamp)
        self.pub.publish(pose_msg(p, stamp, msg=self.out))

    def _publish_segment(self, name: str, stamp) -> None:
        msg = StringStamped(string=name)
        msg.header.stamp = stamp
        self.seg_pub.publish(msg)


def main() -> None:
    run_node(Trajectory)


if __name__ == '__main__':
    main()
