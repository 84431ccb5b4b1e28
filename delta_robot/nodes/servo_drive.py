"""servo_drive: the six muscle servo drives (delta_robot.controller), clocked by the encoder frames.

In: ``actuators/measured_js`` (from encoder_driver, one per converter frame it forwards),
``actuators/setpoint_js`` (prescribed angles + velocities, from ik), ``muscles/measured_force``
(tensions, N). Each frame is answered at once with ``steps_per_frame`` control steps, one
every frame period / ``steps_per_frame`` until the next frame is due, on the frame's angles
extrapolated linearly with its velocity (delta_robot.controller.between_frames: seed 002,
section 3.3, the control faster than the 500 Hz frames: 2 steps, 1 kHz); each step's
``valves/command`` (JointState per muscle, effort = valve voltage, clamped to 0-10 V) is
stamped with its own instant (the first with the frame's), and the valve controller applies
them in that order over the next frame period. The prescribed angle is evaluated at each
step's instant, extrapolated from the setpoint's own stamp (the trajectory's time, which ik
passes on), so the trajectory -> ik -> here delay is not a lag; it is rate limited from the
measured angle (no jump at start).

Under sim time (lockstep) the answer to the frame at t uses the setpoint stamped at or
before ``t - setpoint_delay_s`` and the tensions stamped at or before ``t - force_delay_s``,
and waits until both streams have reached those instants (nodekit.lockstep.Gate).

Safety, decided from the stamps (the same frame in every run): a non-finite setpoint is
rejected (the last holds); a setpoint older than ``setpoint_timeout_s`` holds at zero
velocity; a gap between frames longer than ``encoder_timeout_s`` restarts the integrators;
tensions older than ``force_timeout_s`` switch the tension feedback off; a tracking error
above ``fault_error_rad`` for ``fault_time_s`` (a stuck encoder drives the arm into its
stop) moves the drive to FAULT, where both valves of each drive get the mean of their last
pair (no differential torque) until re-enabled (``state_command`` enable). Silent encoders
stop the commands (the valve controller's watchdog then relaxes the pairs).
"""
from __future__ import annotations

import numpy as np
from sensor_msgs.msg import JointState

from delta_robot.controller import NOMINAL_MUSCLE, ServoParams, between_frames
from delta_robot.controller import MuscleServo
from delta_robot.muscle_model import MuscleModel
from delta_robot.parameters import ACTUATORS, MUSCLES, STEPS_PER_FRAME
from nodekit.conversions import finite_joint_values
from nodekit.filters import extrapolated
from nodekit.drive_node import DriveNode
from nodekit.lockstep import Gate, Join
from nodekit.node import stamp_from_ns, stamp_ns
from nodekit.runtime import run_node
from nodekit.safety.operating_state import ENABLED
from nodekit.params import Param
from nodekit.arrays import clip

_SP = ServoParams()
_MM = NOMINAL_MUSCLE


class ServoDrive(DriveNode):
    CHANNELS = ('valves',)
    PARAMS = {
        'pulley_diameter_mm': Param(_SP.pulley_diameter_m * 1e3, 'belt pulley pitch diameter '
                                    '(the design)', range=(1.0, 500.0)),
        'muscle_rest_length_m': Param(_SP.rest_length_m, 'muscle rest length (the design)',
                                      range=(0.05, 2.0)),
        'supply_bar': Param(_SP.p_max_pa * 1e-5, 'pressure at 10 V (the supply setting)',
                            range=(0.5, 10.0)),
        'model_c0': Param(_MM.c0, 'identified static muscle model F = P (c0 + c1 eps + c2 '
                          'eps^2), m^2', range=(0.0, 1.0)),
        'model_c1': Param(_MM.c1, 'identified static muscle model, m^2', range=(-1.0, 1.0)),
        'model_c2': Param(_MM.c2, 'identified static muscle model, m^2', range=(-1.0, 1.0)),
        'kp': Param(_SP.kp, 'position gain, N m/rad', range=(0.0, 1e4), live=True),
        'ki': Param(_SP.ki, 'integral gain, N m/(rad s)', range=(0.0, 1e5), live=True),
        'kd': Param(_SP.kd, 'derivative gain, N m s/rad', range=(0.0, 1e3), live=True),
        'ki_hold': Param(_SP.ki_hold, 'integral gain while the prescribed angle stands still',
                         range=(0.0, 1e5), live=True),
        'hold_speed_rad_s': Param(_SP.hold_speed_rad_s, 'prescribed speed below which ki_hold '
                                  'applies', range=(0.0, 10.0), live=True),
        'max_speed_rad_s': Param(_SP.max_speed_rad_s, 'rate limit of the prescribed angle',
                                 range=(0.01, 100.0), live=True),
        'cocontraction_n': Param(_SP.cocontraction_n, 'T1 + T2: the stiffness term',
                                 range=(0.0, 1e4), live=True),
        'force_gain_pa_per_n': Param(_SP.force_gain_pa_per_n, 'tension feedback',
                                     range=(0.0, 1e5), live=True),
        'force_integral_pa_per_n_s': Param(_SP.force_integral_pa_per_n_s, 'integral of the '
                                           'tension feedback, per muscle, Pa/(N s)',
                                           range=(0.0, 1e5), live=True),
        'friction_ff': Param(_SP.friction_ff, 'friction feed-forward, N m', range=(0.0, 100.0),
                             live=True),
        'inertia_ff': Param(_SP.inertia_ff, 'acceleration feed-forward', range=(0.0, 10.0),
                            live=True),
        'friction_model': Param(_SP.friction_model, 'Dahl friction compensation, 0 (off) .. 1',
                                range=(0.0, 2.0), live=True),
        'gravity_ff': Param(_SP.gravity_ff, 'gravity feed-forward from the nominal masses, '
                            '0 (off) .. 1', range=(0.0, 2.0), live=True),
        'platform_mass_kg': Param(_SP.platform_mass_kg, 'nominal platform + passive links',
                                  range=(0.0, 20.0), live=True),
        'arm_mass_kg': Param(_SP.arm_mass_kg, 'nominal mass of one arm', range=(0.0, 5.0),
                             live=True),
        'payload_kg': Param(_SP.payload_kg, 'the payload the lab says it mounted (the servo is '
                            'not told otherwise)', range=(0.0, 20.0), live=True),
        'payload_adapt_per_s': Param(_SP.payload_adapt_per_s, 'the payload it was not told '
                                     'of, learnt from the position integral: the part of '
                                     'its weight component moved per second, 0 (off)',
                                     range=(0.0, 50.0), live=True),
        'payload_max_kg': Param(_SP.payload_max_kg, 'largest payload it estimates',
                                range=(0.0, 20.0), live=True),
        'model_friction_n': Param(_MM.friction_n, 'identified muscle friction at 0 bar, N',
                                  range=(0.0, 1e3)),
        'model_friction_per_bar': Param(_MM.friction_per_bar, 'identified friction per bar, N',
                                        range=(0.0, 1e3)),
        'model_dahl_stiffness': Param(_MM.dahl_stiffness_n_per_m,
                                      'identified Dahl pre-sliding stiffness, N/m',
                                      range=(1.0, 1e9)),
        'lead_s': Param(_SP.lead_s, 'setpoint prediction over the pneumatic lag',
                        range=(0.0, 0.2), live=True),
        'setpoint_timeout_s': Param(0.25, 'hold the last setpoint after', range=(0.001, 10.0),
                                    live=True),
        'max_extrapolation_s': Param(0.05, 'extrapolate a setpoint at most this far past its stamp',
                                     range=(0.0, 1.0), live=True),
        'encoder_timeout_s': Param(0.1, 'a gap between frames longer than this restarts the '
                                   'integrators', range=(0.001, 10.0), live=True),
        'force_timeout_s': Param(0.1, 'tension feedback off after', range=(0.001, 10.0), live=True),
        'fault_error_rad': Param(0.15, 'tracking-error fault threshold', range=(0.001, 3.0),
                                 live=True),
        'fault_time_s': Param(0.5, 'tracking-error fault delay', range=(0.0, 60.0), live=True),
        'safe_voltage': Param(5.0, 'both valves before the first command', range=(0.0, 10.0),
                              live=True),
        'max_dt_s': Param(0.01, 'longest control step integrated', range=(1e-4, 1.0), live=True),
        'frame_rate_hz': Param(500.0, 'nominal rate of the encoder samples it answers',
                               range=(1.0, 5000.0)),
        'steps_per_frame': Param(STEPS_PER_FRAME, 'control steps (and valve commands) per '
                                 'encoder frame, between frames on the extrapolated angles '
                                 '(2: 1 kHz; mock_delta\'s commands_per_frame in lockstep)',
                                 range=(1, 10)),
        'setpoint_delay_s': Param(0.01, 'lockstep: the frame at t uses the setpoint of t - '
                                  'this, at least one trajectory period', range=(0.0, 1.0)),
        'force_delay_s': Param(0.004, 'lockstep: the frame at t uses the tensions of t - this, '
                               'at least one force block period', range=(0.0, 1.0)),
        'devices': Param(['mock_delta'], 'the hardware nodes it commands: PAUSED (pairs '
                         'relaxed to their means) while one of them is not ENABLED'),
    }

    def __init__(self) -> None:
        super().__init__('servo_drive')
        p = self.p
        self.params = ServoParams(kp=p.kp, ki=p.ki, kd=p.kd, ki_hold=p.ki_hold,
                                  hold_speed_rad_s=p.hold_speed_rad_s,
                                  cocontraction_n=p.cocontraction_n,
                                  force_gain_pa_per_n=p.force_gain_pa_per_n,
                                  force_integral_pa_per_n_s=p.force_integral_pa_per_n_s,
                                  friction_ff=p.friction_ff, inertia_ff=p.inertia_ff,
                                  friction_model=p.friction_model,
                                  gravity_ff=p.gravity_ff, platform_mass_kg=p.platform_mass_kg,
                                  arm_mass_kg=p.arm_mass_kg, payload_kg=p.payload_kg,
                                  payload_adapt_per_s=p.payload_adapt_per_s,
                                  payload_max_kg=p.payload_max_kg,
                                  max_speed_rad_s=p.max_speed_rad_s,
                                  lead_s=p.lead_s, pulley_diameter_m=p.pulley_diameter_mm * 1e-3,
                                  rest_length_m=p.muscle_rest_length_m,
                                  p_max_pa=p.supply_bar * 1e5)
        muscle = MuscleModel(p.model_c0, p.model_c1, p.model_c2, p.model_friction_n,
                             p.model_friction_per_bar, p.model_dahl_stiffness)
        self.core = MuscleServo(self.params, muscle)
        self.tension0 = np.full(12, 0.5 * p.cocontraction_n)
        self.setup_drive(p.fault_error_rad, p.fault_time_s)
        self.sp_used: int | None = None
        self.rejected = 0
        self.sp_gate = Gate(self.sim_time, p.setpoint_delay_s)
        self.force_gate = Gate(self.sim_time, p.force_delay_s)
        self.join = Join([self.sp_gate, self.force_gate], self.answer)
        self.loop = self.create_triggered_loop('control', p.frame_rate_hz)
        self.period_ns = int(round(1e9 / p.frame_rate_hz))
        self.t_step: int | None = None                 # the last control step, ns
        self.pub = self.create_publisher(JointState, 'valves/command', self.qos_stream)
        qs = self.qos_stream
        self.create_subscription(JointState, 'actuators/setpoint_js', self.on_setpoint, qs)
        self.create_subscription(JointState, 'actuators/measured_js', self.on_measured, qs)
        self.create_subscription(JointState, 'muscles/measured_force', self.on_force, qs)
        # reports only: what they stand for is decided from the stamps, in answer()
        self.wd_sp = self.create_watchdog('actuators/setpoint_js', p.setpoint_timeout_s, 'hold')
        self.wd_enc = self.create_watchdog('actuators/measured_js', p.encoder_timeout_s, 'hold',
                                           action='no control (the valves relax)')
        self.wd_force = self.create_watchdog('muscles/measured_force', p.force_timeout_s,
                                             'hold', action='tension feedback off')
        self.setup_operating_state('ENABLED', self.on_state,
                                   devices=self.p.devices)
        self.add_status('servo', lambda: (0, 'running', {
            'rejected_setpoints': self.rejected, 'lockstep_waits': self.join.waits,
            'u_v': np.array2string(self.core.u, precision=2),
            'saturated_drives': int(self.core.saturated.sum()),
            'payload_estimate_kg': f'{self.core.payload.kg:.3f}'}))

    def on_parameters(self, names: set[str]) -> None:
        """The live gains and feed-forwards into the running core (from the next frame);
        the timeouts, fault limits and safe voltage are read at each frame."""
        p, sp = self.p, self.params
        for f in ('kp', 'ki', 'kd', 'ki_hold', 'hold_speed_rad_s', 'max_speed_rad_s',
                  'cocontraction_n', 'force_gain_pa_per_n', 'force_integral_pa_per_n_s',
                  'friction_ff', 'inertia_ff', 'friction_model', 'lead_s', 'gravity_ff',
                  'platform_mass_kg', 'arm_mass_kg', 'payload_kg', 'payload_adapt_per_s',
                  'payload_max_kg'):
            setattr(sp, f, getattr(p, f))
        self.tension0 = np.full(12, 0.5 * p.cocontraction_n)
        for wd, t in ((self.wd_sp, p.setpoint_timeout_s), (self.wd_enc, p.encoder_timeout_s),
                      (self.wd_force, p.force_timeout_s)):
            wd.timeout_s = t
        self.set_following_limits(p.fault_error_rad, p.fault_time_s)

    # ------------------------------------------------------------------ inputs
    def on_setpoint(self, msg: JointState) -> None:
        q = finite_joint_values(msg, ACTUATORS)
        v = np.array(msg.velocity) if len(msg.velocity) == 6 else np.zeros(6)
        if q is None or not np.all(np.isfinite(v)):
            self.rejected += 1
            self.report_recurring('setpoint', 'non-finite setpoint rejected')
            return
        self.wd_sp.feed()
        self.sp_gate.put(stamp_ns(msg.header.stamp), (q, v, msg.header.stamp))
        self.join.retry()

    def on_force(self, msg: JointState) -> None:
        if list(msg.name) != MUSCLES or len(msg.effort) != 12:
            return
        f = np.array(msg.effort)
        if np.all(np.isfinite(f)):
            self.wd_force.feed()
            self.force_gate.put(stamp_ns(msg.header.stamp), f)
            self.join.retry()

    def on_measured(self, msg: JointState) -> None:
        self.count('actuators/measured_js')
        self.record_latency(msg.header.stamp, 'frame_to_servo')
        sample = self.take_sample('valves', msg, ACTUATORS)
        if sample is None:
            return
        q, t = sample
        self.wd_enc.feed()
        q_dot = np.array(msg.velocity) if len(msg.velocity) == 6 else None
        if q_dot is not None and not np.all(np.isfinite(q_dot)):
            q_dot = None
        self.join.trigger(t, q, q_dot, msg.header.stamp)

    # ------------------------------------------------------------------ the loop
    def answer(self, t: int, q: np.ndarray, q_dot: np.ndarray | None, stamp) -> None:
        """The frame stamped t (ns): its control steps, each answered with a valve command
        (every one of them, relaxed ones too: the valve controller expects them all)."""
        with self.loop.tick(t):
            since, _ = self.begin_cycle('valves', t)   # after a hang: PAUSED until mock_delta
            restart = since is None or since > self.p.encoder_timeout_s * 1e9    # reports
            sp = self.sp_gate.at(t)
            force = self.force_gate.at(t)
            driving = True
            for t_k, q_k in between_frames(t, q, q_dot, self.period_ns, self.p.steps_per_frame):
                u = self.step(t_k, q_k, q_dot, sp, force, restart) if driving else None
                restart = False
                driving = u is not None
                self.publish(self.relaxed() if u is None else u, stamp_from_ns(t_k))

    def step(self, t: int, q: np.ndarray, q_dot: np.ndarray | None, sp, force,
             restart: bool) -> np.ndarray | None:
        """One control step at t (ns) on the angles q: the valve voltages, or None when the
        drive does not command (no setpoint yet, not ENABLED, a fault: relaxed)."""
        p = self.p
        if sp is None or self.device_state.state != ENABLED:
            self.t_step = t
            return None
        # a gap in the frames restarts the integrators (the arm may have moved freely)
        if restart or self.t_step is None:
            if self.t_step is not None:
                self.core.reset()
            dt = 0.0
        else:
            dt = min(max(t - self.t_step, 0) * 1e-9, p.max_dt_s)
        self.t_step = t
        t_sp, (q_sp, v_sp, sp_stamp) = sp
        if not self.setpoint_live(t, t_sp, p.setpoint_timeout_s):
            v_sp = np.zeros(6)                          # a silent setpoint stream: hold
        fresh = force is not None and t - force[0] <= p.force_timeout_s * 1e9
        self.core.p.force_gain_pa_per_n = p.force_gain_pa_per_n if fresh else 0.0
        self.core.p.force_integral_pa_per_n_s = p.force_integral_pa_per_n_s if fresh else 0.0
        tension = force[1] if fresh else self.tension0
        # the prescribed angle at this step: extrapolated from the setpoint's own stamp,
        # so the delay of trajectory -> ik -> here is not a lag
        u = self.core.step(dt, q, extrapolated(q_sp, v_sp, t, t_sp, p.max_extrapolation_s),
                           tension, v_sp, q_dot)
        err = float(np.abs(self.core.q_cmd - q).max())  # against the rate-limited command
        if self.following_exceeded('valves', err, t):
            self.fault(f'tracking error {err:.3f} rad for {p.fault_time_s:g} s')
            return None
        if t_sp != self.sp_used:
            self.sp_used = t_sp
            self.record_latency(sp_stamp, 'setpoint_to_command')
        return u

    def relaxed(self) -> np.ndarray:
        """Both valves of each drive at the mean of its last pair: no differential torque,
        the co-contraction (stiffness) kept."""
        u = self.core.u.reshape(6, 2)
        if not u.any():
            return np.full(12, self.p.safe_voltage)
        return np.repeat(u.mean(axis=1), 2)

    def on_state(self, old: str, new: str) -> None:
        self.core.reset()
        self.restart_following()

    def publish(self, u: np.ndarray, stamp) -> None:
        """One valve command (a message of its own: an in-process valve controller may keep
        it until its next frame)."""
        self.count('valves/command')
        out = JointState(name=list(MUSCLES), effort=clip(u, 0.0, self.core.p.u_max_v).tolist())
        out.header.stamp = stamp
        self.pub.publish(out)


def main() -> None:
    run_node(ServoDrive)


if __name__ == '__main__':
    main()
