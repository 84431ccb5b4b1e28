"""servo_drive: the position loops of the nine motors (both arms), at ``rate_hz``.

In, per arm: ``<arm>/actuators/setpoint_js`` (insertion, bend_x, bend_y in mm),
``<arm>/tool/setpoint_js`` (rad), ``<arm>/actuators/measured_js`` (motor encoders, rad).
Out: ``<arm>/actuators/servo_jp`` (JointState: motor position and velocity commands, rad,
stamped with the console sample the setpoint came from). Each tick converts the latest
setpoints to motor angles (drum, lead screw), clamps them to the motor ranges, limits the
motor speed (the command moves toward its target at most max_speed * dt), and watches the
following error (FAULT + hold past ``following_error_limit_rad`` for
``following_error_time_s``). Silent setpoints, FAULT, PAUSED and DISABLED hold the motors
where they are commanded. Non-finite setpoints are rejected.
"""
from __future__ import annotations

import time

import numpy as np
from sensor_msgs.msg import JointState

from esd_robot.actuation import Transmission
from esd_robot.arm_model import ARMS, TOOLS, motor_names
from esd_robot.parameters import DRUM_RADIUS, LEAD
from nodekit import qos
from nodekit.conversions import finite_joint_values, joint_state
from nodekit.node import LabNode, run_node
from nodekit.params import Param

ACTUATOR_NAMES = ('insertion', 'bend_x', 'bend_y')


class ServoDrive(LabNode):
    PARAMS = {
        'rate_hz': Param(500.0, 'servo loop rate', range=(10.0, 5000.0)),
        'drum_radius_mm': DRUM_RADIUS,
        'lead_mm_per_rev': LEAD,
        'insertion_range_mm': Param([0.0, 60.0], 'insertion limits', range=(-100.0, 500.0),
                                    length=2),
        'pair_limit_mm': Param(5.3, 'wire pair displacement limit (|d| * bend limit)',
                               range=(0.0, 100.0)),
        'tool_limit_rad': Param(1.1, 'jaw / knife hinge limit', range=(0.0, 3.2)),
        'max_speed_rad_s': Param(30.0, 'motor speed limit', range=(0.01, 1000.0)),
        'following_error_limit_rad': Param(1.0, 'following error limit', range=(0.001, 100.0)),
        'following_error_time_s': Param(0.3, 'time allowed above the limit', range=(0.01, 60.0)),
        'interpolate_max_s': Param(0.012, 'extrapolate a setpoint with its velocity for at '
                                   'most this long (about one setpoint period)',
                                   range=(0.0, 1.0)),
        'setpoint_timeout_s': Param(0.1, 'setpoint watchdog', range=(0.005, 10.0)),
    }

    def __init__(self) -> None:
        super().__init__('servo_drive')
        p = self.p
        self.tr = Transmission(p.drum_radius_mm, p.lead_mm_per_rev)
        self.names = {a: motor_names(a) for a in ARMS}
        n = {a: len(self.names[a]) for a in ARMS}
        self.target = {a: np.zeros(n[a]) for a in ARMS}
        self.target_vel = {a: np.zeros(n[a]) for a in ARMS}
        self.target_time = {a: time.monotonic() for a in ARMS}
        self.cmd = {a: None for a in ARMS}
        self.enc = {a: None for a in ARMS}
        self.stamp = {a: None for a in ARMS}
        self.over_since = {a: None for a in ARMS}
        self.rejected = 0
        lo_ins, hi_ins = (self.tr.motor_from_insertion(x) for x in p.insertion_range_mm)
        pair = self.tr.motor_from_pair(p.pair_limit_mm)
        self.lo = {a: np.array([lo_ins, -pair, -pair] + [-p.tool_limit_rad] * len(TOOLS[a]))
                   for a in ARMS}
        self.hi = {a: np.array([hi_ins, pair, pair] + [p.tool_limit_rad] * len(TOOLS[a]))
                   for a in ARMS}
        self.pub = {a: self.create_publisher(JointState, f'{a}/actuators/servo_jp', qos.STREAM)
                    for a in ARMS}
        self.wd = {}
        for a in ARMS:
            self.create_subscription(JointState, f'{a}/actuators/setpoint_js',
                                     lambda m, a=a: self.on_setpoint(a, m), qos.STREAM)
            self.create_subscription(JointState, f'{a}/tool/setpoint_js',
                                     lambda m, a=a: self.on_tool(a, m), qos.STREAM)
            self.create_subscription(JointState, f'{a}/actuators/measured_js',
                                     lambda m, a=a: self.on_encoders(a, m), qos.STREAM)
            self.wd[a] = self.create_watchdog(f'{a}/actuators/setpoint_js',
                                              p.setpoint_timeout_s, 'hold')
        self.setup_operating_state('ENABLED')
        self.create_loop('servo', p.rate_hz, self.step)
        self.add_status('servo', lambda: (0, 'servoing', {
            'rejected_setpoints': self.rejected,
            **{f'{a}_following_error_rad': (
                'n/a' if self.cmd[a] is None or self.enc[a] is None else
                f'{np.max(np.abs(self.cmd[a] - self.enc[a])):.4f}') for a in ARMS}}))

    def on_setpoint(self, arm: str, msg: JointState) -> None:
        q = finite_joint_values(msg, ACTUATOR_NAMES)
        if q is None:
            self.rejected += 1
            return
        self.wd[arm].feed()
        t = self.target[arm]
        t[0] = self.tr.motor_from_insertion(q[0])
        t[1] = self.tr.motor_from_pair(q[1])
        t[2] = self.tr.motor_from_pair(q[2])
        v = np.array(msg.velocity[:3]) if len(msg.velocity) >= 3 else np.zeros(3)
        v = np.where(np.isfinite(v), v, 0.0)
        self.target_vel[arm][:3] = [self.tr.motor_from_insertion(v[0]),
                                    self.tr.motor_from_pair(v[1]), self.tr.motor_from_pair(v[2])]
        self.target_time[arm] = time.monotonic()
        self.stamp[arm] = msg.header.stamp

    def on_tool(self, arm: str, msg: JointState) -> None:
        q = finite_joint_values(msg, TOOLS[arm])
        if q is None:
            self.rejected += 1
            return
        self.target[arm][3:] = q

    def on_encoders(self, arm: str, msg: JointState) -> None:
        q = finite_joint_values(msg, self.names[arm])
        if q is not None:
            self.enc[arm] = q
            if self.cmd[arm] is None:
                self.cmd[arm] = q.copy()            # start from where the motors are
                self.target[arm][:] = q

    def step(self) -> None:
        dt = 1.0 / self.p.rate_hz
        enabled = self.device_state.enabled
        for a in ARMS:
            if self.cmd[a] is None:
                continue
            prev = self.cmd[a]
            if enabled and not self.wd[a].stale:
                # interpolate between setpoints with their velocity, for one setpoint period
                ahead = min(time.monotonic() - self.target_time[a], self.p.interpolate_max_s)
                goal = np.clip(self.target[a] + ahead * self.target_vel[a], self.lo[a],
                               self.hi[a])
                step = self.p.max_speed_rad_s * dt
                cmd = prev + np.clip(goal - prev, -step, step)
            else:
                cmd = prev
            vel = (cmd - prev) / dt
            self.cmd[a] = cmd
            stamp = self.stamp[a] or self.get_clock().now().to_msg()
            self.pub[a].publish(joint_state(self.names[a], cmd, stamp, vel))
            self.count(f'{a}/servo_jp')
            self.check_following(a)

    def check_following(self, arm: str) -> None:
        if self.enc[arm] is None or not self.device_state.enabled:
            return
        err = float(np.max(np.abs(self.cmd[arm] - self.enc[arm])))
        now = self.get_clock().now().nanoseconds * 1e-9
        if err <= self.p.following_error_limit_rad:
            self.over_since[arm] = None
        elif self.over_since[arm] is None:
            self.over_since[arm] = now
        elif now - self.over_since[arm] > self.p.following_error_time_s:
            self.cmd[arm] = self.enc[arm].copy()          # hold where the motors are
            self.fault(f'{arm}: following error {err:.3f} rad')


def main() -> None:
    run_node(ServoDrive)


if __name__ == '__main__':
    main()
