"""servo_drive: the position loops of the nine motors (both arms), clocked by the motor bus.

In, per arm: ``<arm>/actuators/measured_js`` (the motor encoders, rad: one bus cycle each,
the clock of this loop), ``<arm>/actuators/setpoint_js`` (insertion and the two wire-pair
displacements, m, from feedback_controller), ``<arm>/tool/setpoint_js`` (rad). Out:
``<arm>/actuators/servo_jp`` (JointState: motor position and velocity commands, rad, rad/s),
published at once for every encoder sample and stamped with that sample's stamp: the
hardware's answer. Each answer converts the setpoint to motor angles (drum, lead screw) and
runs the servo law (esd_robot.servo_law): it extrapolates it with its velocity from its own
stamp to the sample's (at most ``max_extrapolation_s``), clamps it to the motor ranges,
limits the motor speed (the command moves toward its target at most max_speed * dt, dt from
the sample stamps) and watches the following error (FAULT + hold past
``following_error_limit_rad`` for ``following_error_time_s``). Silent setpoints, FAULT,
PAUSED and DISABLED hold the motors where they are commanded. Non-finite setpoints are
rejected. While the hardware in ``devices`` is not ENABLED (its watchdog quick-stopped it,
or it was disabled) the drive is PAUSED, so the teleop watching it stops too; when the
hardware is enabled again the drive resumes from where the motors are. After a gap of its
own bus cycles (the process hung) it is PAUSED until the hardware reports its state again
(nodekit.drive_node.DriveNode, the base of every drive: its samples, cycles and
following-error watch): a quick stop it has not heard of yet is not taken for a following
error. So is a drive whose encoder samples stopped for ``encoder_timeout_s`` (the
hardware froze): the teleop stops with it instead of running the setpoints on without the
arm.

Under sim time (lockstep) the bus cycle at t uses the actuator setpoint stamped at or before
``t - setpoint_delay_s`` and waits until the setpoint stream has reached that instant
(nodekit.lockstep.Gate): the chain's delay is this designed value, whatever the CPU does;
its tool setpoint is the last one stamped at or before ``t - tool_delay_s`` (not waited for:
the tools come less often than the bus cycles; the delay, five bus cycles, is the margin a
tool setpoint has to cross to this process, which across processes one cycle was not: one
that comes late is counted and reported). The latency from the console sample to the motor
command is on /diagnostics (``console_to_command``), from the stamps.
"""
from __future__ import annotations

import numpy as np
from sensor_msgs.msg import JointState

from esd_robot.actuation import Transmission, motor_limits
from esd_robot.joints import ACTUATOR_NAMES, ARMS, TOOLS, motor_names
from esd_robot.parameters import DRUM_RADIUS, INSERTION_MAX, INSERTION_MIN, LEAD
from esd_robot.servo_law import servo_command
from nodekit.conversions import finite_joint_values
from nodekit.drive_node import DriveNode
from nodekit.lockstep import Gate, Join
from nodekit.node import stamp_ns
from nodekit.runtime import run_node
from nodekit.params import Param

MM = 1e-3


class ServoDrive(DriveNode):
    CHANNELS = ARMS
    PARAMS = {
        'bus_rate_hz': Param(200.0, 'nominal motor bus rate (the loop runs at the rate of '
                             'the encoder samples; this sets its statistics)',
                             range=(1.0, 5000.0)),
        'drum_radius_mm': DRUM_RADIUS,
        'lead_mm_per_rev': LEAD,
        'insertion_min_mm': INSERTION_MIN,
        'insertion_max_mm': INSERTION_MAX,
        'pair_limit_mm': Param(5.3, 'wire pair displacement limit (|d| * bend limit)',
                               range=(0.0, 100.0), live=True),
        'tool_limit_rad': Param(1.1, 'jaw / knife hinge limit', range=(0.0, 3.2), live=True),
        'max_speed_rad_s': Param(30.0, 'motor speed limit', range=(0.01, 1000.0), live=True),
        'following_error_limit_rad': Param(1.0, 'following error limit', range=(0.001, 100.0),
                                           live=True),
        'following_error_time_s': Param(0.3, 'time allowed above the limit', range=(0.01, 60.0),
                                        live=True),
        'max_extrapolation_s': Param(0.012, 'extrapolate a setpoint with its velocity for at '
                                   'most this long past its stamp', range=(0.0, 1.0),
                                   live=True),
        'setpoint_timeout_s': Param(0.1, 'setpoint watchdog', range=(0.005, 10.0), live=True),
        'encoder_timeout_s': Param(0.15, 'no encoder sample this long (the hardware froze or '
                                   'its bus stopped): PAUSED until the hardware reports its '
                                   'state again', range=(0.01, 10.0)),
        'setpoint_delay_s': Param(0.005, 'lockstep: a bus cycle at t uses the setpoint of '
                                  't - this, at least one console period', range=(0.0, 1.0)),
        'tool_delay_s': Param(0.025, 'lockstep: a bus cycle at t uses the tool setpoint of '
                              't - this (not waited for: one that comes after that cycle is '
                              'counted, late_tool_setpoints, and the run is not reproducible)',
                              range=(0.0, 1.0)),
        'max_dt_s': Param(0.02, 'longest step between two samples integrated',
                          range=(1e-4, 1.0), live=True),
        'devices': Param(['mock_arm'], 'the hardware nodes it commands: PAUSED (holding '
                         'where the motors are) while one of them is not ENABLED'),
    }

    def __init__(self) -> None:
        super().__init__('servo_drive')
        p = self.p
        self.tr = Transmission(p.drum_radius_mm, p.lead_mm_per_rev)
        self.names = {a: motor_names(a) for a in ARMS}
        n = {a: len(self.names[a]) for a in ARMS}
        self.tool = {a: np.zeros(len(TOOLS[a])) for a in ARMS}
        self.cmd: dict[str, np.ndarray | None] = {a: None for a in ARMS}
        self.enc: dict[str, np.ndarray | None] = {a: None for a in ARMS}
        self.used_sp = {a: -1 for a in ARMS}          # the stamp of the setpoint last used
        self.setup_drive(p.following_error_limit_rad, p.following_error_time_s)
        self.rejected = 0
        self.on_parameters(set())                      # the limits
        self.zero = {a: np.zeros(n[a]) for a in ARMS}
        self.gate = {a: Gate(self.sim_time, p.setpoint_delay_s) for a in ARMS}
        self.tool_gate = {a: Gate(self.sim_time, p.tool_delay_s) for a in ARMS}
        self.cycle_ns = {a: -1 for a in ARMS}         # the bus cycle last answered, ns
        self.late_tools = 0
        self.join = {a: Join([self.gate[a]], lambda t, stamp, a=a: self.answer(a, t, stamp))
                     for a in ARMS}
        self.loop = {a: self.create_triggered_loop(f'servo {a}', p.bus_rate_hz) for a in ARMS}
        self.out = {a: JointState(name=self.names[a]) for a in ARMS}
        self.pub = {a: self.create_publisher(JointState, f'{a}/actuators/servo_jp',
                                             self.qos_stream) for a in ARMS}
        self.wd, self.enc_wd = {}, {}
        for a in ARMS:
            self.create_subscription(JointState, f'{a}/actuators/setpoint_js',
                                     lambda m, a=a: self.on_setpoint(a, m), self.qos_stream)
            self.create_subscription(JointState, f'{a}/tool/setpoint_js',
                                     lambda m, a=a: self.on_tool(a, m), self.qos_stream)
            self.create_subscription(JointState, f'{a}/actuators/measured_js',
                                     lambda m, a=a: self.on_encoders(a, m), self.qos_stream)
            self.wd[a] = self.create_watchdog(f'{a}/actuators/setpoint_js',
                                              p.setpoint_timeout_s, 'hold')
            self.enc_wd[a] = self.create_hardware_watchdog(
                f'{a}/actuators/measured_js', p.encoder_timeout_s, 'hold', 'motors held')
        self.setup_operating_state('ENABLED', self.on_state,
                                   devices=self.p.devices)
        self.add_status('servo', lambda: (0, 'servoing', {
            'rejected_setpoints': self.rejected,
            'late_tool_setpoints': self.late_tools,
            'lockstep_waits': sum(j.waits for j in self.join.values()),
            **{f'{a}_following_error_rad': (
                'n/a' if self.cmd[a] is None or self.enc[a] is None else
                f'{np.max(np.abs(self.cmd[a] - self.enc[a])):.4f}') for a in ARMS}}))

    # ------------------------------------------------------------------ inputs
    def on_state(self, old: str, new: str) -> None:
        """Every state change restarts the following-error timers; enabling starts from
        where the motors are (no jump to a command from before)."""
        self.restart_following()
        for a in ARMS:
            if new == 'ENABLED' and self.enc[a] is not None:
                self.cmd[a] = self.held(a, self.enc[a])

    def held(self, arm: str, q: np.ndarray) -> np.ndarray:
        """The command that holds the motors at ``q``, within the limits: a motor beyond one
        (pushed there: the tip pressed hard into tissue) is commanded back to it, never
        held outside it."""
        return np.clip(q, self.lo[arm], self.hi[arm])

    def on_parameters(self, names: set[str]) -> None:
        """The motor limits from the live insertion, pair and tool limits (the speed limit,
        following-error limits and timeouts are read at each cycle)."""
        p = self.p
        self.lo, self.hi = {}, {}
        for a in ARMS:
            self.lo[a], self.hi[a] = motor_limits(
                self.tr, (p.insertion_min_mm, p.insertion_max_mm), p.pair_limit_mm,
                p.tool_limit_rad, len(TOOLS[a]))
        for wd in getattr(self, 'wd', {}).values():
            wd.timeout_s = p.setpoint_timeout_s
        self.set_following_limits(p.following_error_limit_rad, p.following_error_time_s)

    def on_setpoint(self, arm: str, msg: JointState) -> None:
        self.count(f'{arm}/actuators/setpoint_js')
        q = finite_joint_values(msg, ACTUATOR_NAMES)
        if q is None:
            self.rejected += 1
            return
        self.wd[arm].feed()
        v = np.array(msg.velocity[:3]) if len(msg.velocity) >= 3 else np.zeros(3)
        v = np.where(np.isfinite(v), v, 0.0)
        tr = self.tr
        target = np.array([tr.motor_from_insertion(q[0] / MM), tr.motor_from_pair(q[1] / MM),
                           tr.motor_from_pair(q[2] / MM)])
        vel = np.array([tr.motor_from_insertion(v[0] / MM), tr.motor_from_pair(v[1] / MM),
                        tr.motor_from_pair(v[2] / MM)])
        self.gate[arm].put(stamp_ns(msg.header.stamp), (target, vel, msg.header.stamp))
        self.join[arm].retry()

    def on_tool(self, arm: str, msg: JointState) -> None:
        q = finite_joint_values(msg, TOOLS[arm])
        if q is None:
            self.rejected += 1
            return
        t_ns = stamp_ns(msg.header.stamp)
        if self.sim_time and self.cycle_ns[arm] >= t_ns + self.tool_gate[arm].delay_ns:
            self.late_tools += 1                     # a cycle that was due to use it did not
            self.report_recurring('late_tool', f'{arm}: a tool setpoint came after the bus '
                                  'cycle that was to use it: this lockstep run is not '
                                  'reproducible (raise tool_delay_s)')
        self.tool_gate[arm].put(t_ns, q)

    def on_encoders(self, arm: str, msg: JointState) -> None:
        self.count(f'{arm}/measured_js')
        sample = self.take_sample(arm, msg, self.names[arm])
        if sample is None:
            return                                   # invalid, or a bus cycle answered
        q, t = sample
        self.enc[arm] = q
        self.enc_wd[arm].feed()
        if self.cmd[arm] is None:
            self.cmd[arm] = self.held(arm, q)        # start from where the motors are
        self.join[arm].trigger(t, msg.header.stamp)

    # ------------------------------------------------------------------ the loop
    def answer(self, arm: str, t_ns: int, stamp) -> None:
        """One bus cycle: the command answering the encoder sample stamped t_ns."""
        self.cycle_ns[arm] = t_ns
        with self.loop[arm].tick(t_ns):
            p = self.p
            since, _ = self.begin_cycle(arm, t_ns)    # after a hang: PAUSED until mock_arm
            dt = 0.0 if since is None else min(since * 1e-9, p.max_dt_s)       # says again
            prev = self.cmd[arm]
            sp = self.gate[arm].at(t_ns)
            cmd = prev
            # a setpoint older than setpoint_timeout_s at this sample holds the motors (by
            # the stamps: the same sample in every run; the watchdog reports it)
            if sp is not None and self.device_state.enabled and \
                    self.setpoint_live(t_ns, sp[0], p.setpoint_timeout_s):
                t_sp, (target, vel, sp_stamp) = sp
                tool = self.tool_gate[arm].at(t_ns)
                if tool is not None:
                    self.tool[arm] = tool[1]
                cmd = servo_command(prev, target, vel, self.tool[arm], t_ns, t_sp, self.lo[arm],
                                    self.hi[arm], p.max_speed_rad_s, dt, p.max_extrapolation_s)
                if t_sp != self.used_sp[arm]:
                    self.used_sp[arm] = t_sp
                    self.record_latency(sp_stamp, 'console_to_command')
            self.cmd[arm] = cmd
            out = self.out[arm]
            out.header.stamp = stamp
            out.position = cmd.tolist()
            out.velocity = ((cmd - prev) / dt).tolist() if dt > 0 else self.zero[arm].tolist()
            self.pub[arm].publish(out)
            self.count(f'{arm}/servo_jp')
            self.check_following(arm, t_ns)

    def check_following(self, arm: str, t_ns: int) -> None:
        if self.enc[arm] is None or not self.device_state.enabled:
            return
        err = float(np.max(np.abs(self.cmd[arm] - self.enc[arm])))
        if self.following_exceeded(arm, err, t_ns):
            self.cmd[arm] = self.held(arm, self.enc[arm])  # hold where the motors are
            self.fault(f'{arm}: following error {err:.3f} rad')


def main() -> None:
    run_node(ServoDrive)


if __name__ == '__main__':
    main()
