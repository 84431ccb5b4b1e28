"""controller: ``setpoint_js`` + ``measured_js`` -> ``servo_jf`` (JointState, effort = joint
torques N m / cylinder forces N), one control step per measurement.

``mode: pid`` (Table 5.1 gains, anti-windup) or ``stiffness`` (Salisbury, eq. 5.2, low
stiffness along y), urchin_robot.controllers. The setpoint is extrapolated with its
velocity between setpoints. Non-finite setpoints are rejected (the last holds); a silent
setpoint stream holds the last one at zero velocity; silent sensors stop the commands
(the controller does not act on stale data; the hardware's watchdog brakes the joints); outputs are clamped to the
actuator limits.
"""
from __future__ import annotations

import time

import numpy as np
from sensor_msgs.msg import JointState

from nodekit import qos
from nodekit.conversions import finite_joint_values, joint_state
from nodekit.node import LabNode, run_node
from nodekit.params import Param
from nodekit.stamps import stamp_to_s
from urchin_robot.controllers import Pid, PidGains, Stiffness, StiffnessGains
from urchin_robot.parameters import GEOMETRY, JOINTS

GAIN = (0.0, 1e6)


class Controller(LabNode):
    PARAMS = {
        **GEOMETRY,
        'mode': Param('pid', 'pid or stiffness', choices=('pid', 'stiffness')),
        'kp': Param([10.0, 10.0, 10000.0], 'PID P of theta_1, theta_2, d_3 (Table 5.1)',
                    range=GAIN, length=3),
        'ki': Param([10.0, 10.0, 1000.0], 'PID I (Table 5.1)', range=GAIN, length=3),
        'kd': Param([10.0, 10.0, 100.0], 'PID D (Table 5.1)', range=GAIN, length=3),
        'integral_limit': Param([0.2, 0.2, 0.005], 'anti-windup clamp', range=GAIN, length=3),
        'k_px': Param([2000.0, 200.0, 2000.0], 'Cartesian stiffness x, y, z (N/m), low in y',
                      range=GAIN, length=3),
        'k_v': Param([10.0, 10.0, 100.0], 'joint damping of eq. 5.2', range=GAIN, length=3),
        'gravity_compensation': Param(False, 'add g(q) to the stiffness law'),
        'effort_limit': Param([5.0, 5.0, 200.0], 'actuator limits', range=GAIN, length=3),
        'setpoint_timeout_s': Param(0.5, 'hold the last setpoint after', range=(0.001, 60.0)),
        'max_dt_s': Param(0.02, 'longest control step integrated', range=(1e-4, 1.0)),
    }

    def __init__(self) -> None:
        super().__init__('controller')
        p = self.p
        limit = np.array(p.effort_limit)
        if p.mode == 'pid':
            self.law = Pid(PidGains(np.array(p.kp), np.array(p.ki), np.array(p.kd),
                                    np.array(p.integral_limit)), limit)
        else:
            self.law = Stiffness(StiffnessGains(np.array(p.k_px), np.array(p.k_v),
                                                p.gravity_compensation), limit,
                                 p.contact_offset_m, p.prism_length_m)
        self.setpoint: tuple[float, np.ndarray, np.ndarray] | None = None
        self.t_last: float | None = None
        self.rejected = 0
        self.pub = self.create_publisher(JointState, 'servo_jf', qos.STREAM)
        self.create_subscription(JointState, 'setpoint_js', self.on_setpoint, qos.STREAM)
        self.create_subscription(JointState, 'measured_js', self.on_measured, qos.STREAM)
        self.wd_sp = self.create_watchdog('setpoint_js', p.setpoint_timeout_s, 'hold',
                                          stale_cb=lambda _: self.hold())
        self.wd_meas = self.create_watchdog('measured_js', 0.25, 'stop',
                                            stale_cb=lambda _: self.limp())
        self.add_status('controller', lambda: (0, p.mode, {'rejected_setpoints': self.rejected}))

    def on_setpoint(self, msg: JointState) -> None:
        q = finite_joint_values(msg, JOINTS)
        v = np.array(msg.velocity) if len(msg.velocity) == 36 else np.zeros(36)
        if q is None or not np.all(np.isfinite(v)):
            self.rejected += 1
            self.get_logger().warning('non-finite or incomplete setpoint rejected',
                                      throttle_duration_sec=1.0)
            return
        self.wd_sp.feed()
        self.setpoint = (time.monotonic(), q.reshape(12, 3), v.reshape(12, 3))

    def hold(self) -> None:
        if self.setpoint is not None:
            self.setpoint = (self.setpoint[0], self.setpoint[1], np.zeros((12, 3)))

    def limp(self) -> None:
        """Sensors silent: stop commanding (no effort is computed from stale data); the
        hardware's command watchdog engages its brakes. Zero efforts would release them
        and let the spikes fall."""
        self.law.reset()
        self.t_last = None

    def on_measured(self, msg: JointState) -> None:
        self.count('measured_js')
        q = finite_joint_values(msg, JOINTS)
        if q is None:
            return
        self.wd_meas.feed()
        if self.setpoint is None or self.wd_meas.stale:
            return
        qd = np.array(msg.velocity).reshape(12, 3) if len(msg.velocity) == 36 else \
            np.zeros((12, 3))
        t = stamp_to_s(msg.header.stamp)
        dt = 0.0 if self.t_last is None else min(max(t - self.t_last, 0.0), self.p.max_dt_s)
        self.t_last = t
        t_sp, q_sp, v_sp = self.setpoint
        ahead = min(time.monotonic() - t_sp, 0.1)
        tau = self.law(dt, q_sp + v_sp * ahead, v_sp, q.reshape(12, 3), qd)
        self.pub.publish(joint_state(JOINTS, [], msg.header.stamp, effort=tau.ravel()))
        self.count('servo_jf')


def main() -> None:
    run_node(Controller)


if __name__ == '__main__':
    main()
