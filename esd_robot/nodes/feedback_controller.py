"""feedback_controller: closes the loop in configuration space through the optical tracker.

In, per arm: ``<arm>/configuration/setpoint_js`` (theta_d, insertion, velocities) and
``<arm>/measured_cp`` (the tracker's tip pose, stamped with the capture time). Out:
``<arm>/actuators/setpoint_js`` (``insertion``, ``bend_x``, ``bend_y`` in mm: insertion and
the two wire-pair displacements) with the source stamp. ``mode: open_loop | closed_loop``
(may be changed while running). While an arm's tracker is lost the arm falls back to open
loop with a warning (no jump: esd_robot.controller) and returns when it is back.

A Cartesian tracking-error watchdog moves the node to FAULT, holding the actuators, when
|measured tip - setpoint tip| stays above ``tracking_error_limit_mm`` for
``tracking_error_time_s``; ``enable`` on ``state_command`` clears it.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from esd_robot.arm_model import ARMS
from esd_robot import kinematics as kin
from esd_robot.controller import CLOSED_LOOP, OPEN_LOOP, FeedbackConfig, KinematicFeedback
from esd_robot.parameters import ARM_LENGTH, WIRE_OFFSET
from nodekit import qos
from nodekit.conversions import finite_joint_values, joint_state, pose_to_np
from nodekit.stamps import stamp_to_s
from nodekit.node import LabNode, run_node
from nodekit.params import Param

CONFIG_NAMES = ('theta_x', 'theta_y', 'insertion')
ACTUATOR_NAMES = ('insertion', 'bend_x', 'bend_y')


class FeedbackController(LabNode):
    PARAMS = {
        'mode': Param(CLOSED_LOOP, 'open_loop or closed_loop', choices=(OPEN_LOOP, CLOSED_LOOP)),
        'gain': Param(15.0, 'K (1/s)', range=(0.0, 200.0)),
        'error_limit_rad': Param(0.3, 'configuration error saturation', range=(0.001, 2.0)),
        'rate_limit_mm_s': Param(20.0, 'wire pair speed limit', range=(0.01, 500.0)),
        'feedforward': Param(True, 'tracking form with theta_d_dot (False: the seed law)'),
        'backlash_comp_mm': Param(0.1, 'inverse-backlash feed-forward', range=(0.0, 5.0)),
        'measurement_timeout_s': Param(0.1, 'tracker older than this: open-loop fallback',
                                       range=(0.005, 10.0)),
        'wire_offset_mm': WIRE_OFFSET,
        'arm_length_mm': ARM_LENGTH,
        'tracking_error_limit_mm': Param(8.0, 'Cartesian tracking-error limit',
                                         range=(0.1, 1000.0)),
        'tracking_error_time_s': Param(0.5, 'how long the error may stay above the limit',
                                       range=(0.01, 60.0)),
    }

    def __init__(self) -> None:
        super().__init__('feedback_controller')
        p = self.p
        self.cfg = FeedbackConfig(gain=p.gain, error_limit_rad=p.error_limit_rad,
                                  rate_limit_mm_s=p.rate_limit_mm_s, feedforward=p.feedforward,
                                  measurement_timeout_s=p.measurement_timeout_s,
                                  backlash_comp_mm=p.backlash_comp_mm)
        self.ctl = {a: KinematicFeedback(p.wire_offset_mm, self.cfg, p.mode) for a in ARMS}
        self.insertion = {a: 0.0 for a in ARMS}
        self.sp_tip: dict[str, list] = {a: [] for a in ARMS}      # (t, tip setpoint)
        self.over_since: dict[str, float | None] = {a: None for a in ARMS}
        self.tracking_error = {a: 0.0 for a in ARMS}
        self.held: dict[str, JointState | None] = {a: None for a in ARMS}
        self.pub = {a: self.create_publisher(JointState, f'{a}/actuators/setpoint_js',
                                             qos.STREAM) for a in ARMS}
        self.tracker_wd = {}
        for a in ARMS:
            self.create_subscription(JointState, f'{a}/configuration/setpoint_js',
                                     lambda m, a=a: self.on_setpoint(a, m), qos.STREAM)
            self.create_subscription(PoseStamped, f'{a}/measured_cp',
                                     lambda m, a=a: self.on_measured(a, m), qos.STREAM)
            self.tracker_wd[a] = self.create_watchdog(
                f'{a}/measured_cp', p.measurement_timeout_s, 'hold',
                stale_cb=lambda _, a=a: self.tracker_lost(a),
                action='tracker lost, open-loop fallback' if p.mode == CLOSED_LOOP else None)
        self.setup_operating_state('ENABLED')
        self.add_status('control', lambda: (0, self.p.mode, {
            **{f'{a}_loop': ('closed' if self.p.mode == CLOSED_LOOP and
                             not self.tracker_wd[a].stale else 'open') for a in ARMS},
            **{f'{a}_tracking_error_mm': f'{self.tracking_error[a]:.3f}' for a in ARMS},
            **{f'{a}_theta_e_rad': np.array2string(self.ctl[a].theta_e, precision=4)
               for a in ARMS}}))

    def tracker_lost(self, arm: str) -> None:
        self.ctl[arm].lose_measurement()

    def on_setpoint(self, arm: str, msg: JointState) -> None:
        q = finite_joint_values(msg, CONFIG_NAMES)
        if q is None:
            self.get_logger().warning(f'{arm}: invalid configuration setpoint rejected',
                                      throttle_duration_sec=1.0)
            return
        if not self.device_state.enabled:            # FAULT/PAUSED/DISABLED: hold
            if self.held[arm] is not None:
                self.pub[arm].publish(self.held[arm])
            return
        vel = np.array(msg.velocity[:2]) if len(msg.velocity) >= 2 else np.zeros(2)
        vel = np.where(np.isfinite(vel), vel, 0.0)
        ctl = self.ctl[arm]
        if ctl.mode != self.p.mode:
            ctl.set_mode(self.p.mode)
        t = stamp_to_s(msg.header.stamp)
        u = ctl.update(t, q[:2], vel, measured=not self.tracker_wd[arm].stale)
        self.insertion[arm] = q[2]
        hist = self.sp_tip[arm]
        hist.append((t, kin.tip_position(q[:2], self.p.arm_length_mm, q[2])))
        if len(hist) > 1000:
            del hist[:500]
        out = joint_state(ACTUATOR_NAMES, [q[2], u[0], u[1]], msg.header.stamp,
                          [msg.velocity[2] if len(msg.velocity) > 2 else 0.0,
                           self.p.wire_offset_mm * vel[0], self.p.wire_offset_mm * vel[1]])
        self.held[arm] = joint_state(ACTUATOR_NAMES, out.position, msg.header.stamp,
                                     [0.0, 0.0, 0.0])
        self.pub[arm].publish(out)

    def on_measured(self, arm: str, msg: PoseStamped) -> None:
        parsed = pose_to_np(msg.pose)
        if parsed is None:
            return
        p_tip, rot = parsed
        t = stamp_to_s(msg.header.stamp)
        self.tracker_wd[arm].feed()
        self.ctl[arm].measure(t, kin.theta_from_pointing(rot.apply([0.0, 0.0, 1.0])))
        self.check_tracking(arm, t, p_tip)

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
