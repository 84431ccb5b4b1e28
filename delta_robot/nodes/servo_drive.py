"""servo_drive: the six muscle servo drives (delta_robot.servo) at the control rate.

In: ``actuators/setpoint_js`` (prescribed angles + velocities, from ik, extrapolated between
setpoints), ``actuators/measured_js`` (from encoder_driver: one control step per message, so
the loop runs at the driver's control rate), ``muscles/measured_force``. Out:
``valves/command`` (JointState per muscle, effort = valve voltage, clamped to 0-10 V).

Safety: a non-finite setpoint is rejected (the last holds); a silent setpoint stream holds
the last setpoint at zero velocity; silent encoders stop the control (the valves keep the
last command, so the arm stays where it was) and reset the integrators; silent force sensors
switch the tension feedback off; a tracking error above ``fault_error_rad`` for
``fault_time_s`` (a stuck encoder drives the arm into its stop) moves the drive to FAULT,
where both valves of each drive get the mean of their last pair (no differential torque)
until re-enabled (``state_command`` enable). The prescribed angle is rate limited from the
measured one (delta_robot.servo), so a start away from the setpoint never jumps.
"""
from __future__ import annotations

import time

import numpy as np
from sensor_msgs.msg import JointState

from delta_robot.devices.muscle import MuscleParams
from delta_robot.parameters import ACTUATORS, DRIVE, MUSCLES
from delta_robot.servo import ServoDrive as ServoCore
from delta_robot.servo import ServoParams
from nodekit import qos
from nodekit.conversions import finite_joint_values, joint_state
from nodekit.node import LabNode, run_node
from nodekit.operating_state import ENABLED
from nodekit.params import Param
from nodekit.stamps import stamp_to_s

_SP = ServoParams()
_MP = MuscleParams()


class ServoDrive(LabNode):
    PARAMS = {
        **DRIVE,
        'kp': Param(_SP.kp, 'position gain, N m/rad', range=(0.0, 1e4)),
        'ki': Param(_SP.ki, 'integral gain, N m/(rad s)', range=(0.0, 1e5)),
        'kd': Param(_SP.kd, 'derivative gain, N m s/rad', range=(0.0, 1e3)),
        'ki_hold': Param(_SP.ki_hold, 'integral gain while the prescribed angle stands still',
                         range=(0.0, 1e5)),
        'hold_speed_rad_s': Param(_SP.hold_speed_rad_s, 'prescribed speed below which ki_hold '
                                  'applies', range=(0.0, 10.0)),
        'max_speed_rad_s': Param(_SP.max_speed_rad_s, 'rate limit of the prescribed angle',
                                 range=(0.01, 100.0)),
        'cocontraction_n': Param(_SP.cocontraction_n, 'T1 + T2: the stiffness term',
                                 range=(0.0, 1e4)),
        'force_gain_pa_per_n': Param(_SP.force_gain_pa_per_n, 'tension feedback',
                                     range=(0.0, 1e5)),
        'friction_ff': Param(_SP.friction_ff, 'friction feed-forward, N m', range=(0.0, 100.0)),
        'inertia_ff': Param(_SP.inertia_ff, 'acceleration feed-forward', range=(0.0, 10.0)),
        'friction_model': Param(_SP.friction_model, 'Dahl friction compensation, 0 (off) .. 1',
                                range=(0.0, 2.0)),
        'model_friction_n': Param(_MP.friction_n, 'identified muscle friction at 0 bar, N',
                                  range=(0.0, 1e3)),
        'model_friction_per_bar': Param(_MP.friction_per_bar, 'identified friction per bar, N',
                                        range=(0.0, 1e3)),
        'model_dahl_stiffness': Param(_MP.dahl_stiffness_n_per_m,
                                      'identified Dahl pre-sliding stiffness, N/m',
                                      range=(1.0, 1e9)),
        'lead_s': Param(_SP.lead_s, 'setpoint prediction over the pneumatic lag',
                        range=(0.0, 0.2)),
        'setpoint_timeout_s': Param(0.25, 'hold the last setpoint after', range=(0.001, 10.0)),
        'max_extrapolation_s': Param(0.05, 'extrapolate a setpoint at most this far past its stamp',
                                     range=(0.0, 1.0)),
        'encoder_timeout_s': Param(0.1, 'safe voltages after', range=(0.001, 10.0)),
        'force_timeout_s': Param(0.1, 'tension feedback off after', range=(0.001, 10.0)),
        'fault_error_rad': Param(0.15, 'tracking-error fault threshold', range=(0.001, 3.0)),
        'fault_time_s': Param(0.5, 'tracking-error fault delay', range=(0.0, 60.0)),
        'safe_voltage': Param(5.0, 'both valves before the first command', range=(0.0, 10.0)),
        'max_dt_s': Param(0.01, 'longest control step integrated', range=(1e-4, 1.0)),
    }

    def __init__(self) -> None:
        super().__init__('servo_drive')
        p = self.p
        self.params = ServoParams(kp=p.kp, ki=p.ki, kd=p.kd, ki_hold=p.ki_hold,
                                  hold_speed_rad_s=p.hold_speed_rad_s,
                                  cocontraction_n=p.cocontraction_n,
                                  force_gain_pa_per_n=p.force_gain_pa_per_n,
                                  friction_ff=p.friction_ff, inertia_ff=p.inertia_ff,
                                  friction_model=p.friction_model,
                                  max_speed_rad_s=p.max_speed_rad_s,
                                  lead_s=p.lead_s, pulley_diameter_m=p.pulley_diameter_mm * 1e-3)
        muscle = MuscleParams(p.muscle_rest_length_m, p.muscle_radius_m,
                              p.muscle_braid_angle_deg, p_max_pa=p.supply_bar * 1e5,
                              friction_n=p.model_friction_n,
                              friction_per_bar=p.model_friction_per_bar,
                              dahl_stiffness_n_per_m=p.model_dahl_stiffness)
        self.core = ServoCore(self.params, muscle)
        # (stamp of the prescribed pose, q, v): the trajectory's time, which ik passes on
        self.setpoint: tuple[float, np.ndarray, np.ndarray] | None = None
        self.sp_stamp = None
        self.sp_fresh = False
        self.tension = np.full(12, 0.5 * p.cocontraction_n)
        self.t_last: float | None = None
        self.error_since: float | None = None
        self.rejected = 0
        self.pub = self.create_publisher(JointState, 'valves/command', qos.STREAM)
        self.create_subscription(JointState, 'actuators/setpoint_js', self.on_setpoint,
                                 qos.STREAM)
        self.create_subscription(JointState, 'actuators/measured_js', self.on_measured,
                                 qos.STREAM)
        self.create_subscription(JointState, 'muscles/measured_force', self.on_force,
                                 qos.STREAM)
        self.wd_sp = self.create_watchdog('actuators/setpoint_js', p.setpoint_timeout_s, 'hold',
                                          stale_cb=lambda _: self.hold_setpoint())
        self.wd_enc = self.create_watchdog('actuators/measured_js', p.encoder_timeout_s, 'hold',
                                           stale_cb=lambda _: self.go_safe())
        self.wd_force = self.create_watchdog('muscles/measured_force', p.force_timeout_s,
                                             'hold', stale_cb=lambda _: self.force_off(),
                                             fresh_cb=lambda _: self.force_on())
        self.setup_operating_state('ENABLED', self.on_state)
        self.add_status('servo', lambda: (0, 'running', {
            'rejected_setpoints': self.rejected,
            'u_v': np.array2string(self.core.u, precision=2),
            'saturated_drives': int(self.core.saturated.sum())}))

    # ------------------------------------------------------------------ inputs
    def on_setpoint(self, msg: JointState) -> None:
        q = finite_joint_values(msg, ACTUATORS)
        v = np.array(msg.velocity) if len(msg.velocity) == 6 else np.zeros(6)
        if q is None or not np.all(np.isfinite(v)):
            self.rejected += 1
            self.get_logger().warning('non-finite setpoint rejected', throttle_duration_sec=1.0)
            return
        self.wd_sp.feed()
        self.setpoint = (stamp_to_s(msg.header.stamp), q, v)
        self.sp_stamp = msg.header.stamp
        self.sp_fresh = True

    def hold_setpoint(self) -> None:
        if self.setpoint is not None:
            self.setpoint = (self.setpoint[0], self.setpoint[1], np.zeros(6))

    def on_force(self, msg: JointState) -> None:
        if list(msg.name) != MUSCLES or len(msg.effort) != 12:
            return
        f = np.array(msg.effort)
        if np.all(np.isfinite(f)):
            self.wd_force.feed()
            self.tension = f

    def force_off(self) -> None:
        self.core.p.force_gain_pa_per_n = 0.0

    def force_on(self) -> None:
        self.core.p.force_gain_pa_per_n = self.p.force_gain_pa_per_n

    def on_measured(self, msg: JointState) -> None:
        self.count('actuators/measured_js')
        q = finite_joint_values(msg, ACTUATORS)
        if q is None:
            return
        self.wd_enc.feed()
        now = time.monotonic()
        stamp = stamp_to_s(msg.header.stamp)
        if self.setpoint is None or self.device_state.state != ENABLED:
            self.t_last = None
            return self.publish(self.relaxed(), msg)
        # dt from the driver's stamps (its publication clock), not from arrival: messages
        # that arrive in a burst are still one control period apart
        dt = 0.0 if self.t_last is None else min(max(stamp - self.t_last, 0.0), self.p.max_dt_s)
        self.t_last = stamp
        q_dot = np.array(msg.velocity) if len(msg.velocity) == 6 else None
        if q_dot is not None and not np.all(np.isfinite(q_dot)):
            q_dot = None
        # the prescribed angle at the time of this measurement: extrapolated from the
        # setpoint's own stamp, so the delay of trajectory -> ik -> here is not a lag
        t_sp, q_sp, v_sp = self.setpoint
        ahead = min(max(stamp - t_sp, 0.0), self.p.max_extrapolation_s)
        q_d = q_sp + v_sp * ahead
        u = self.core.step(dt, q, q_d, self.tension, v_sp, q_dot)
        err = float(np.abs(self.core.q_cmd - q).max())    # against the rate-limited command
        if err > self.p.fault_error_rad:
            self.error_since = self.error_since or now
            if now - self.error_since >= self.p.fault_time_s:
                self.fault(f'tracking error {err:.3f} rad for {self.p.fault_time_s:g} s')
                return self.publish(self.relaxed(), msg)
        else:
            self.error_since = None
        if self.sp_fresh:
            self.record_latency(self.sp_stamp)           # setpoint -> first valve command
            self.sp_fresh = False
        self.publish(u, msg)

    def relaxed(self) -> np.ndarray:
        """Both valves of each drive at the mean of its last pair: no differential torque,
        the co-contraction (stiffness) kept."""
        u = self.core.u.reshape(6, 2)
        if not u.any():
            return np.full(12, self.p.safe_voltage)
        return np.repeat(u.mean(axis=1), 2)

    def go_safe(self) -> None:
        """Encoders silent: the valves keep the last command (the arm stays where it was),
        the integrators restart when the encoders are back."""
        self.core.reset()
        self.t_last = None

    def on_state(self, old: str, new: str) -> None:
        self.core.reset()
        self.error_since = None
        if new != ENABLED:
            self.publish(self.relaxed(), None)

    def publish(self, u: np.ndarray, src: JointState | None) -> None:
        self.count('valves/command')
        self.pub.publish(joint_state(MUSCLES, [], self.get_clock().now().to_msg(),
                                     effort=np.clip(u, 0.0, 10.0)))


def main() -> None:
    run_node(ServoDrive)


if __name__ == '__main__':
    main()
