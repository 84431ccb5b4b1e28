"""feedback_controller: closes the loop in configuration space through the optical tracker.

In, per arm: ``<arm>/configuration/setpoint_js`` (theta_d in rad, insertion in m, and their
velocities) and ``<arm>/measured_cp`` (the tracker's tip pose, m, stamped with the capture
time). Out: ``<arm>/actuators/setpoint_js`` (``insertion``, ``bend_x``, ``bend_y`` in m:
insertion and the two wire-pair displacements, with velocities), published on receipt of
each setpoint with its stamp (esd_robot.controller, the seed's law in its tracking form).
``mode: open_loop | closed_loop`` (may be changed while running). A measurement captured at
tc is used from the setpoint stamped tc + ``measurement_delay_s`` on (the tracker's latency
plus one bus cycle: the same instant in every run, and under lockstep the tracker chain is
acknowledged to the clock master before that setpoint can exist). While an arm's tracker is
lost (no capture within ``measurement_timeout_s`` of a setpoint's stamp) the arm falls
back to open loop (no jump) and returns when it is back.

A Cartesian tracking-error watchdog moves the node to FAULT, holding the actuators, when
|measured tip - setpoint tip| stays above ``tracking_error_limit_mm`` for
``tracking_error_time_s``; ``enable`` on ``state_command`` clears it.
"""
from __future__ import annotations

from collections import deque

import numpy as np
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from esd_robot.joints import ACTUATOR_NAMES, ARMS, CONFIG_NAMES
from esd_robot import kinematics as kin
from esd_robot.controller import CLOSED_LOOP, OPEN_LOOP, FeedbackConfig, KinematicFeedback
from esd_robot.parameters import ARM_LENGTH, WIRE_OFFSET
from nodekit.conversions import finite_joint_values, pose_parts, z_axis
from nodekit.lockstep import ack, ack_publisher
from nodekit.node import LabNode, stamp_ns
from nodekit.runtime import run_node
from nodekit.params import Param

MM = 1e-3
_FC = FeedbackConfig()


class FeedbackController(LabNode):
    PARAMS = {
        'mode': Param(CLOSED_LOOP, 'open_loop or closed_loop', choices=(OPEN_LOOP, CLOSED_LOOP),
                      live=True),
        'gain': Param(_FC.gain, 'K (1/s)', range=(0.0, 200.0), live=True),
        'error_limit_rad': Param(_FC.error_limit_rad, 'configuration error saturation',
                                 range=(0.001, 2.0), live=True),
        'rate_limit_mm_s': Param(_FC.rate_limit_mm_s, 'wire pair speed limit',
                                 range=(0.01, 500.0), live=True),
        'feedforward': Param(_FC.feedforward, 'tracking form with theta_d_dot (False: the '
                             'seed law)', live=True),
        'backlash_comp_mm': Param(_FC.backlash_comp_mm, 'inverse-backlash feed-forward',
                                  range=(0.0, 5.0), live=True),
        'backlash_comp_v_mm_s': Param(_FC.backlash_comp_v_mm_s, 'wire-pair speed over which '
                                      'the inverse-backlash feed-forward switches sides',
                                      range=(1e-4, 100.0), live=True),
        'measurement_timeout_s': Param(_FC.measurement_timeout_s, 'a setpoint this long after '
                                       'the last capture: open-loop fallback',
                                       range=(0.005, 10.0), live=True),
        'measurement_delay_s': Param(0.025, 'a measurement is used from the setpoint stamped '
                                     'this long after its capture on (>= tracker latency + '
                                     'two bus cycles)', range=(0.0, 1.0), live=True),
        'wire_offset_mm': WIRE_OFFSET,
        'arm_length_mm': ARM_LENGTH,
        'tracking_error_limit_mm': Param(8.0, 'Cartesian tracking-error limit',
                                         range=(0.1, 1000.0), live=True),
        'max_dt_s': Param(_FC.max_dt_s, 'longest step the controller integrates (after a hold '
                          'or a gap)', range=(1e-4, 1.0), live=True),
        'tracking_error_time_s': Param(0.5, 'how long the error may stay above the limit',
                                       range=(0.01, 60.0), live=True),
        'devices': Param(['servo_drive', 'mock_arm'], 'the drive and hardware below it: '
                         'PAUSED (holding, not integrating) while one is not ENABLED'),
    }

    def __init__(self) -> None:
        super().__init__('feedback_controller')
        p = self.p
        self.cfg = FeedbackConfig(gain=p.gain, error_limit_rad=p.error_limit_rad,
                                  rate_limit_mm_s=p.rate_limit_mm_s, feedforward=p.feedforward,
                                  measurement_timeout_s=p.measurement_timeout_s,
                                  backlash_comp_mm=p.backlash_comp_mm,
                                  backlash_comp_v_mm_s=p.backlash_comp_v_mm_s,
                                  max_dt_s=p.max_dt_s)
        self.ctl = {a: KinematicFeedback(p.wire_offset_mm, self.cfg, p.mode) for a in ARMS}
        self.sp_tip: dict[str, deque] = {a: deque(maxlen=100) for a in ARMS}   # (t, tip mm)
        self.pending: dict[str, deque] = {a: deque() for a in ARMS}   # (tc, theta_m, tip)
        self.over_since: dict[str, float | None] = {a: None for a in ARMS}
        self.tracking_error = {a: 0.0 for a in ARMS}
        self.held: dict[str, list[float] | None] = {a: None for a in ARMS}   # last setpoint
        self.pub = {a: self.create_publisher(JointState, f'{a}/actuators/setpoint_js',
                                             self.qos_stream) for a in ARMS}
        self.acks = ack_publisher(self)
        self.tracker_wd = {}
        for a in ARMS:
            self.create_subscription(PoseStamped, f'{a}/measured_cp',
                                     lambda m, a=a: self.on_measured(a, m), self.qos_stream)
            self.create_subscription(JointState, f'{a}/configuration/setpoint_js',
                                     lambda m, a=a: self.on_setpoint(a, m), self.qos_stream)
            # reports only: the fallback itself is decided from the stamps (the controller
            # core: a setpoint more than measurement_timeout_s after the last capture), so it
            # happens at the same setpoint in every run, whatever the clock's arrival times
            self.tracker_wd[a] = self.create_watchdog(
                f'{a}/measured_cp', p.measurement_timeout_s, 'hold',
                action='tracker lost, open-loop fallback' if p.mode == CLOSED_LOOP else None)
        self.setup_operating_state('ENABLED', self.on_state,
                                   devices=self.p.devices)
        self.add_status('control', lambda: (0, self.p.mode, {
            **{f'{a}_loop': ('closed' if self.p.mode == CLOSED_LOOP and
                             not self.tracker_wd[a].stale else 'open') for a in ARMS},
            **{f'{a}_tracking_error_mm': f'{self.tracking_error[a]:.3f}' for a in ARMS},
            **{f'{a}_theta_e_rad': np.array2string(self.ctl[a].theta_e, precision=4)
               for a in ARMS}}))

    def on_state(self, old: str, new: str) -> None:
        """Every state change restarts the tracking-error timers: a re-enabled controller
        gets its full ``tracking_error_time_s`` again (else the error it faulted on, still
        in the measurements under way, faults it again at once)."""
        for a in ARMS:
            self.over_since[a] = None

    def on_parameters(self, names: set[str]) -> None:
        """The live gains and limits into the running controllers (both arms share one
        config); ``mode`` and the tracking-error limits are read at each setpoint."""
        p, cfg = self.p, self.cfg
        for f in ('gain', 'error_limit_rad', 'rate_limit_mm_s', 'feedforward',
                  'backlash_comp_mm', 'backlash_comp_v_mm_s', 'measurement_timeout_s',
                  'max_dt_s'):
            setattr(cfg, f, getattr(p, f))

    def on_setpoint(self, arm: str, msg: JointState) -> None:
        self.count(f'{arm}/configuration/setpoint_js')
        self.record_latency(msg.header.stamp, 'from_console')
        q = finite_joint_values(msg, CONFIG_NAMES)
        if q is None:
            self.report_recurring(f'{arm} setpoint', f'{arm}: invalid configuration setpoint '
                                  'rejected')
            return
        t_ns = stamp_ns(msg.header.stamp)
        t = t_ns * 1e-9
        self.apply_measurements(arm, t_ns)
        if not self.device_state.enabled:            # FAULT/PAUSED/DISABLED: hold
            if self.held[arm] is not None:           # the last setpoint, at rest
                hold = JointState(name=list(ACTUATOR_NAMES), position=self.held[arm],
                                  velocity=[0.0, 0.0, 0.0])
                hold.header.stamp = msg.header.stamp
                self.pub[arm].publish(hold)
            return
        vel = np.array(msg.velocity[:2]) if len(msg.velocity) >= 2 else np.zeros(2)
        vel = np.where(np.isfinite(vel), vel, 0.0)
        v_ins = msg.velocity[2] if len(msg.velocity) > 2 and np.isfinite(msg.velocity[2]) else 0.0
        ctl = self.ctl[arm]
        if ctl.mode != self.p.mode:
            ctl.set_mode(self.p.mode)
        u = ctl.update(t, q[:2], vel)                                           # mm
        insertion_mm = q[2] / MM
        self.sp_tip[arm].append((t, kin.tip_position(q[:2], self.p.arm_length_mm,
                                                     insertion_mm)))
        d = self.p.wire_offset_mm
        out = JointState(name=list(ACTUATOR_NAMES),
                         position=[q[2], u[0] * MM, u[1] * MM],
                         velocity=[v_ins, d * vel[0] * MM, d * vel[1] * MM])
        out.header.stamp = msg.header.stamp
        self.held[arm] = list(out.position)
        self.pub[arm].publish(out)
        self.count(f'{arm}/actuators/setpoint_js')

    def on_measured(self, arm: str, msg: PoseStamped) -> None:
        ack(self.acks, f'{arm}/measured_cp', msg.header.stamp)
        parsed = pose_parts(msg.pose)
        if parsed is None:
            return
        p_tip, quat = parsed
        self.tracker_wd[arm].feed()
        self.pending[arm].append((stamp_ns(msg.header.stamp),
                                  kin.theta_from_pointing(z_axis(quat)), p_tip / MM))

    def apply_measurements(self, arm: str, t_ns: int) -> None:
        """The measurements captured at or before t - measurement_delay_s, in order."""
        limit = t_ns - int(self.p.measurement_delay_s * 1e9)
        pending = self.pending[arm]
        while pending and pending[0][0] <= limit:
            tc_ns, theta_m, tip = pending.popleft()
            self.ctl[arm].measure(tc_ns * 1e-9, theta_m)
            self.check_tracking(arm, tc_ns * 1e-9, tip)

    def check_tracking(self, arm: str, t: float, p_tip: np.ndarray) -> None:
        hist = self.sp_tip[arm]
        if not hist:
            return
        sp = min(hist, key=lambda h: abs(h[0] - t))[1]
        err = float(np.linalg.norm(p_tip - sp))
        self.tracking_error[arm] = err
        if err <= self.p.tracking_error_limit_mm:
            self.over_since[arm] = None
            return
        if self.over_since[arm] is None:
            self.over_since[arm] = t
        elif t - self.over_since[arm] > self.p.tracking_error_time_s and \
                self.device_state.enabled:
            self.fault(f'{arm}: tracking error {err:.1f} mm above '
                       f'{self.p.tracking_error_limit_mm} mm for '
                       f'{self.p.tracking_error_time_s} s')


def main() -> None:
    run_node(FeedbackController)


if __name__ == '__main__':
    main()
