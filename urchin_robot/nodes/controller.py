"""controller: ``setpoint_js`` + ``measured_js`` -> ``servo_jf`` (JointState, effort = joint
torques N m / cylinder forces N), one control step per measurement, answered at once and
stamped with the measurement's stamp (the sensor bus clocks the loop).

``mode: pid`` (Table 5.1 gains, anti-windup) or ``stiffness`` (Salisbury, eq. 5.2, low
stiffness along y), urchin_robot.controller. The setpoint is extrapolated with its velocity
from its own stamp to the measurement's. Until the first setpoint the controller holds the
joints where the first measurement found them. Non-finite setpoints are rejected (the last
holds); a setpoint older than ``setpoint_timeout_s`` holds at zero velocity (by the stamps);
silent sensors stop the commands (the hardware's watchdog then brakes the joints); outputs
are clamped to the actuator limits. Under sim time (lockstep) the step at t uses the
setpoint stamped at or before ``t - setpoint_delay_s`` and waits for the stream to reach it.
CRTK ``operating_state``: while the hardware in ``devices`` is not ENABLED (its watchdog
quick-stopped it, or it was disabled) the controller is PAUSED: zero efforts and the law
reset (no integrator winds up against braked joints), resuming when the hardware does; and
so it is when ``measured_js`` stopped for ``measured_timeout_s`` (the hardware froze), until
the hardware reports its state again: the gait stops with it instead of walking on alone.
"""
from __future__ import annotations

import numpy as np
from sensor_msgs.msg import JointState

from nodekit.conversions import finite_joint_values
from nodekit.filters import extrapolated
from nodekit.lockstep import Gate, Join
from nodekit.drive_node import DriveNode
from nodekit.node import stamp_ns
from nodekit.runtime import run_node
from nodekit.params import Param
from urchin_robot.controller import Pid, PidGains, Stiffness, StiffnessGains
from urchin_robot.parameters import GEOMETRY, JOINTS

GAIN = (0.0, 1e6)
_PG, _SG = PidGains(), StiffnessGains()


class Controller(DriveNode):
    CHANNELS = ('joints',)
    PARAMS = {
        **GEOMETRY,
        'mode': Param('pid', 'pid or stiffness', choices=('pid', 'stiffness')),
        'kp': Param(_PG.kp.tolist(), 'PID P of theta_1, theta_2, d_3 (Table 5.1)',
                    range=GAIN, length=3, live=True),
        'ki': Param(_PG.ki.tolist(), 'PID I (Table 5.1)', range=GAIN, length=3, live=True),
        'kd': Param(_PG.kd.tolist(), 'PID D (Table 5.1)', range=GAIN, length=3, live=True),
        'integral_limit': Param(_PG.integral_limit.tolist(), 'anti-windup clamp', range=GAIN,
                                length=3, live=True),
        'k_px': Param(_SG.k_px.tolist(), 'Cartesian stiffness x, y, z (N/m), low in y',
                      range=GAIN, length=3, live=True),
        'k_v': Param(_SG.k_v.tolist(), 'joint damping of eq. 5.2', range=GAIN, length=3,
                     live=True),
        'gravity_compensation': Param(_SG.gravity_compensation, 'add g(q) to the stiffness law',
                                      live=True),
        'effort_limit': Param([5.0, 5.0, 200.0], 'actuator limits', range=GAIN, length=3,
                              live=True),
        'setpoint_timeout_s': Param(0.5, 'hold the last setpoint after', range=(0.001, 60.0),
                                    live=True),
        'max_dt_s': Param(0.02, 'longest control step integrated', range=(1e-4, 1.0), live=True),
        'max_extrapolation_s': Param(0.1, 'extrapolate a setpoint at most this far past its '
                                     'stamp', range=(0.0, 1.0), live=True),
        'sensor_rate_hz': Param(250.0, 'nominal rate of the measurements (statistics)',
                                range=(1.0, 5000.0)),
        'setpoint_delay_s': Param(0.02, 'lockstep: the step at t uses the setpoint of t - '
                                  'this, at least one gait period', range=(0.0, 1.0)),
        'measured_timeout_s': Param(0.15, 'no measured_js this long (the hardware froze or '
                                    'its bus stopped): PAUSED until the hardware reports its '
                                    'state again, so the gait stops too', range=(0.01, 10.0)),
        'devices': Param(['mock_urchin'], 'the hardware nodes it commands: PAUSED (zero '
                         'effort, the law reset) while one of them is not ENABLED'),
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
        self.hold_q: np.ndarray | None = None     # the first measurement: held until a setpoint
        self.setup_drive()                        # no following-error fault: efforts, no position
        self.rejected = 0
        self.gate = Gate(self.sim_time, p.setpoint_delay_s)
        self.join = Join([self.gate], self.answer)
        self.loop = self.create_triggered_loop('control', p.sensor_rate_hz)
        self.out = JointState(name=list(JOINTS))
        self.zero = np.zeros((12, 3))
        self.pub = self.create_publisher(JointState, 'servo_jf', self.qos_stream)
        self.create_subscription(JointState, 'setpoint_js', self.on_setpoint, self.qos_stream)
        self.create_subscription(JointState, 'measured_js', self.on_measured, self.qos_stream)
        self.wd_sp = self.create_watchdog('setpoint_js', p.setpoint_timeout_s, 'hold')
        self.wd_meas = self.create_hardware_watchdog(
            'measured_js', p.measured_timeout_s, 'stop', 'no commands (the brakes hold)')
        self.setup_operating_state('ENABLED', lambda old, new: self.law.reset(),
                                   devices=self.p.devices)
        self.add_status('controller', lambda: (0, p.mode, {
            'rejected_setpoints': self.rejected, 'lockstep_waits': self.join.waits}))

    def on_parameters(self, names: set[str]) -> None:
        """The live gains and limits into the running law, from the next step (one call's
        values all at once: a new gains object swapped in)."""
        p, law = self.p, self.law
        if isinstance(law, Pid):
            law.g = PidGains(np.array(p.kp), np.array(p.ki), np.array(p.kd),
                             np.array(p.integral_limit))
        else:
            law.g = StiffnessGains(np.array(p.k_px), np.array(p.k_v), p.gravity_compensation)
        law.limit = np.array(p.effort_limit, dtype=float)
        self.wd_sp.timeout_s = p.setpoint_timeout_s

    def on_setpoint(self, msg: JointState) -> None:
        q = finite_joint_values(msg, JOINTS)
        v = np.array(msg.velocity) if len(msg.velocity) == 36 else np.zeros(36)
        if q is None or not np.all(np.isfinite(v)):
            self.rejected += 1
            self.report_recurring('setpoint', 'non-finite or incomplete setpoint rejected')
            return
        self.wd_sp.feed()
        self.gate.put(stamp_ns(msg.header.stamp), (q.reshape(12, 3), v.reshape(12, 3)))
        self.join.retry()

    def on_measured(self, msg: JointState) -> None:
        self.count('measured_js')
        sample = self.take_sample('joints', msg, JOINTS)
        if sample is None:
            return
        q, t = sample
        self.wd_meas.feed()
        qd = np.array(msg.velocity).reshape(12, 3) if len(msg.velocity) == 36 else self.zero
        self.join.trigger(t, q.reshape(12, 3), qd, msg.header.stamp)

    def answer(self, t: int, q: np.ndarray, qd: np.ndarray, stamp) -> None:
        """One control step: the efforts answering the measurement stamped t (ns)."""
        with self.loop.tick(t):
            p = self.p
            # a gap in the measurements restarts the law (no integration over stale data)
            since, gap = self.begin_cycle('joints', t)
            if gap or since is None:
                self.law.reset()            # (after a hang: PAUSED until mock_urchin reports)
                dt = 0.0
            else:
                dt = min(since * 1e-9, p.max_dt_s)
            sp = self.gate.at(t)
            if not self.device_state.enabled:             # PAUSED / DISABLED / FAULT
                self.law.reset()
                return self.publish(self.zero, stamp)
            if sp is None:
                if self.hold_q is None:
                    self.hold_q = q.copy()
                q_sp, v_sp, q_now = self.hold_q, self.zero, self.hold_q
            else:
                t_sp, (q_sp, v_sp) = sp
                if not self.setpoint_live(t, t_sp, p.setpoint_timeout_s):
                    v_sp = self.zero                      # a silent setpoint stream: hold
                q_now = extrapolated(q_sp, v_sp, t, t_sp, p.max_extrapolation_s)
            self.publish(self.law(dt, q_now, v_sp, q, qd), stamp)

    def publish(self, tau: np.ndarray, stamp) -> None:
        out = self.out
        out.header.stamp = stamp
        out.effort = tau.ravel().tolist()
        self.pub.publish(out)
        self.count('servo_jf')


def main() -> None:
    run_node(Controller)


if __name__ == '__main__':
    main()
