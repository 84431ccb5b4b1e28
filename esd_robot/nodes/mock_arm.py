"""mock_arm: the ESD hardware (both arms): motors, tendon-sheath, continuum, tracker, encoders.

The motor bus runs at ``rate_hz`` (the hardware's clock): every bus cycle the drives take the
last command, the physics runs ``substeps`` steps (the drives close their own loops at
``rate_hz * substeps``, >= 1 kHz), and the encoders go out on ``<arm>/actuators/measured_js``
(JointState, rad, rad/s, stamped with the bus cycle's time), which servo_drive answers at once
with ``<arm>/actuators/servo_jp`` stamped with the same time. The optical tracker captures
``<arm>/tracker/markers`` (geometry_msgs/PoseArray: the three IR markers in the arm base
frame, m, stamped with the capture time) at ``tracker_rate_hz`` and delivers each frame
after its latency; an occluded marker is NaN.

Each arm's tip can press into a tissue surface (esd_robot.devices.tissue: a plane through
``<arm>_tissue_point_mm`` with the outward normal ``<arm>_tissue_normal``, stiffness
``tissue_stiffness_n_per_mm``, 0: free space): the contact loads the motors, which report
their drive torques as the encoders' ``effort`` (N m, the mean over the bus cycle, as a
drive averages its current), and the force the tissue exerts
goes out as a simulator's ground truth on ``<arm>/tissue/wrench`` (WrenchStamped, N, arm
base frame) every ``wrench_every``-th bus cycle while something reads it. The lifter's jaws
can hold a fold of tissue (``grasp_stiffness_n_per_rad``, 0: none; it touches them below an
opening of ``grasp_width_rad``): its force on each jaw's tip goes out likewise on
``lifter/tissue/grasp_js`` (JointState jaw_upper / jaw_lower, effort N, + opening the jaw).

``clock: realtime`` runs the bus on the wall clock. ``clock: lockstep`` makes this node the
clock master (nodekit.lockstep): it publishes /clock and runs the next bus cycle only when
both arms' commands answering this one have arrived and feedback_controller has
acknowledged every tracker frame delivered; ``real_time_factor`` paces it (0: as fast as
the graph goes); an answer missing for ``lockstep_timeout_s`` is a FAULT that names it.

Commands are clamped to the motors' end stops; non-finite ones are rejected. Each arm's
drives have a communication watchdog on bus time (nodekit.mock_device): a command drives the
motors for at most ``command_timeout_s`` after the bus cycle it answered, then that arm's
drives hold where the motors are (``~/operating_state`` says ``is_busy: false`` once neither
arm is driven, stamped with that cycle), and ``quick_stop_s`` later they quick-stop: FAULT,
motors off, commands refused until ``enable``. A command older than the timeout (late),
stamped over 1 s ahead or before the last enable is refused. Anything but ENABLED switches
the drives off (dynamic braking); enabling holds the motors where they are until the next
command. Every non-ideality is a parameter (config/esd.yaml).
"""
from __future__ import annotations

import dataclasses

import numpy as np
from geometry_msgs.msg import Pose, PoseArray, WrenchStamped
from sensor_msgs.msg import JointState

from esd_robot import tracker as trk
from esd_robot.actuation import Transmission, WireGeometry
from esd_robot.joints import ARMS, JAWS
from esd_robot.plant import ArmModel, ArmParams, arm_unit
from esd_robot.devices.continuum import ContinuumParams
from esd_robot.devices.motor import MotorParams
from esd_robot.devices.optical_tracker import OpticalTracker, TrackerParams
from esd_robot.devices.tendon_sheath import TendonSheathParams
from esd_robot.devices.tissue import GraspParams, TissueParams
from esd_robot.parameters import ARM_LENGTH, DRUM_RADIUS, HOME_INSERTION, LEAD, WIRE_OFFSET
from nodekit.conversions import finite_joint_values
from nodekit.lockstep import CLOCK_PARAMS
from nodekit.mock_device import MockDevice
from nodekit.node import stamp_from_ns
from nodekit.runtime import run_node
from nodekit.params import Param
from nodekit.arrays import clip

MM = 1e-3          # topics in m (REP 103), the core in mm (the seed's unit)


# the device models' defaults are the node's (one source: the dataclasses)
_MOT, _TEN, _CON, _TRK = MotorParams(), TendonSheathParams(), ContinuumParams(), TrackerParams()

class MockArm(MockDevice):
    CHANNELS = ARMS
    PARAMS = {
        **CLOCK_PARAMS,
        'rate_hz': Param(200.0, 'motor bus rate (encoders out, commands in)',
                         range=(10.0, 5000.0)),
        'substeps': Param(5, 'physics and drive-loop steps per bus cycle', range=(1, 100)),
        'arm_length_mm': ARM_LENGTH,
        'wire_offset_mm': WIRE_OFFSET,
        'drum_radius_mm': DRUM_RADIUS,
        'lead_mm_per_rev': LEAD,
        'home_insertion_mm': HOME_INSERTION,
        'motor_inertia': Param(_MOT.inertia, 'kg m^2', range=(1e-9, 1.0)),
        'motor_viscous': Param(_MOT.viscous, 'N m s/rad', range=(0.0, 1.0)),
        'motor_coulomb': Param(_MOT.coulomb, 'N m', range=(0.0, 1.0)),
        'drive_kp': Param(_MOT.kp, 'drive position gain N m/rad', range=(0.0, 100.0)),
        'drive_kd': Param(_MOT.kd, 'drive velocity gain N m s/rad', range=(0.0, 10.0)),
        'torque_limit': Param(_MOT.torque_limit, 'N m', range=(0.0, 100.0)),
        'encoder_counts_per_rev': Param(_MOT.counts_per_rev, 'encoder resolution',
                                        range=(16, 1 << 30)),
        'motor_limit_rad': Param(250.0, 'end stops, |phi| (rad): beyond every motor\'s range',
                                 range=(0.0, 1e4), live=True),
        'tendon_compliance_mm_per_n': Param(_TEN.compliance_mm_per_n, 'tendon stretch per N '
                                            'of friction-raised tension', range=(0.0, 10.0)),
        'tendon_pretension_n': Param(_TEN.pretension_n, 'wire pair tension at rest, N',
                                     range=(0.0, 100.0)),
        'section_n_per_rad': Param(_TEN.section_n_per_rad, 'tension the section\'s elastic '
                                   'return adds per rad of bend, N/rad', range=(0.0, 100.0)),
        'tendon_friction': Param(_TEN.friction, 'sliding friction coefficient, tendon on '
                                 'sheath', range=(0.0, 1.0)),
        'sheath_bend_rad': Param(_TEN.sheath_bend_rad, 'accumulated curvature of the '
                                 'sheath\'s path (the carrier\'s channel)', range=(0.0, 20.0)),
        'stick_excess': Param(_TEN.stick_excess, 'static over sliding friction: median of '
                              'mu_s / mu - 1, drawn per reversal', range=(0.0, 10.0)),
        'stick_spread': Param(_TEN.stick_spread, 'log-SD of that excess', range=(0.0, 5.0)),
        'stick_excess_max': Param(_TEN.stick_excess_max, 'largest excess drawn',
                                  range=(0.0, 10.0)),
        'tendon_gain': Param(_TEN.gain, 'tendon-sheath transmission gain', range=(0.1, 1.0)),
        'tendon_tau_s': Param(_TEN.tau_s, 'distal lag', range=(0.0, 1.0)),
        'sag_rad': Param(_CON.sag_rad, 'static droop of the section', range=(-0.5, 0.5)),
        'coupling': Param(_CON.coupling, 'cross-coupling of the bending planes',
                          range=(-0.5, 0.5)),
        'tissue_stiffness_n_per_mm': Param(0.0, 'tissue surface stiffness (penalty contact; '
                                           '0: free space)', range=(0.0, 2.0)),
        'lifter_tissue_point_mm': Param([7.0, 0.0, 0.0], 'a point of the lifter\'s tissue '
                                        'plane, lifter_base (mm)'),
        'lifter_tissue_normal': Param([-1.0, 0.0, 0.0], 'its outward normal (towards the arm)'),
        'dissector_tissue_point_mm': Param([0.0, 0.0, 51.0], 'a point of the dissector\'s '
                                           'tissue plane, dissector_base (mm)'),
        'dissector_tissue_normal': Param([0.0, 0.0, -1.0], 'its outward normal'),
        'grasp_stiffness_n_per_rad': Param(0.0, 'the fold held by the lifter\'s jaws: force at '
                                           'the jaw tips per rad closed on it (0: none)',
                                           range=(0.0, 200.0)),
        'grasp_width_rad': Param(0.25, 'the jaws\' opening at which they touch the fold',
                                 range=(0.0, 2.0)),
        'jaw_length_mm': Param(5.0, 'the jaws\' length (where the fold\'s force acts)',
                               range=(0.5, 50.0)),
        'wrench_every': Param(5, 'publish <arm>/tissue/wrench every N bus cycles',
                              range=(1, 1000)),
        'tracker_rate_hz': Param(_TRK.rate_hz, 'tracker frame rate', range=(1.0, 60.0)),
        'tracker_latency_s': Param(_TRK.latency_s, 'tracker latency', range=(0.0, 1.0)),
        'tracker_noise_mm': Param(_TRK.noise_mm, 'marker noise (1 sigma)', range=(0.0, 10.0)),
        'tracker_dropout_prob': Param(_TRK.dropout_prob, 'per-frame dropout start probability',
                                      range=(0.0, 1.0)),
        'tracker_dropout_s': Param(_TRK.dropout_s, 'dropout duration', range=(0.0, 10.0)),
        'marker_radius_mm': Param(8.0, 'marker triangle radius', range=(0.5, 100.0)),
        'command_timeout_s': Param(0.03, 'the drives hold position when their last command '
                                   'answered a bus cycle older than this (dVRK: 30 ms)',
                                   range=(0.001, 10.0)),
        'quick_stop_s': Param(0.5, 'held this long without commands, the drives quick-stop '
                              '(FAULT until enable)', range=(0.0, 60.0)),
        'seed': Param(0, 'random seed of the noise and of the units drawn', range=(0, 1 << 30)),
        'tolerance_scale': Param(1.0, 'manufacturing spread of the units drawn around the '
                                 'nominal parameters (TOLERANCE, 1 sigma): 1 as specified, 0 '
                                 'every unit nominal', range=(0.0, 5.0)),
    }

    def __init__(self) -> None:
        super().__init__('mock_arm')
        p = self.p
        tendon = TendonSheathParams(
            p.tendon_compliance_mm_per_n, p.tendon_pretension_n, p.section_n_per_rad,
            p.tendon_friction, p.sheath_bend_rad, p.stick_excess, p.stick_spread,
            p.stick_excess_max, p.tendon_gain, p.tendon_tau_s)
        motor = MotorParams(p.motor_inertia, p.motor_viscous, p.motor_coulomb, p.drive_kp,
                            p.drive_kd, p.torque_limit, p.encoder_counts_per_rev)
        continuum = ContinuumParams(p.sag_rad, p.coupling)
        nominal = ArmParams(WireGeometry(p.arm_length_mm, p.wire_offset_mm),
                            Transmission(p.drum_radius_mm, p.lead_mm_per_rev), motor,
                            (tendon, tendon), continuum)
        units = np.random.default_rng([p.seed, 1])         # the units this run simulates
        grasp = GraspParams(p.grasp_stiffness_n_per_rad, p.grasp_width_rad, p.jaw_length_mm)
        params = {a: dataclasses.replace(arm_unit(nominal, units, p.tolerance_scale),
                                         tissue=self._tissue(a),
                                         grasp=grasp if a == 'lifter' else GraspParams())
                  for a in ARMS}
        self.units = params
        tp = TrackerParams(p.tracker_rate_hz, p.tracker_latency_s, p.tracker_noise_mm,
                           p.tracker_dropout_prob, p.tracker_dropout_s)
        self.arms = {a: ArmModel(a, params[a], np.random.default_rng([p.seed, 2, i]))
                     for i, a in enumerate(ARMS)}
        self.trackers = {a: OpticalTracker(tp, seed=p.seed + i) for i, a in enumerate(ARMS)}
        self.layout = trk.marker_layout(p.marker_radius_mm)
        home = Transmission(p.drum_radius_mm, p.lead_mm_per_rev).motor_from_insertion(
            p.home_insertion_mm)
        for arm in self.arms.values():
            arm.motors.phi[0] = home
            arm.step(1e-4, arm.motors.phi.copy(), np.zeros_like(arm.motors.phi), True)
        self.phi_cmd = {a: m.motors.phi.copy() for a, m in self.arms.items()}
        self.omega_cmd = {a: np.zeros_like(m.motors.phi) for a, m in self.arms.items()}
        self.rejected = 0
        self.enc_msg = {a: JointState(name=m.names) for a, m in self.arms.items()}
        self.enc_pub = {a: self.create_publisher(JointState, f'{a}/actuators/measured_js',
                                                 self.qos_stream) for a in ARMS}
        self.marker_pub = {a: self.create_publisher(PoseArray, f'{a}/tracker/markers',
                                                    self.qos_stream) for a in ARMS}
        self.wrench_pub = {a: self.create_publisher(WrenchStamped, f'{a}/tissue/wrench',
                                                    self.qos_stream) for a in ARMS}
        self.wrench_msg = {a: WrenchStamped() for a in ARMS}
        self.grasp_pub = self.create_publisher(JointState, 'lifter/tissue/grasp_js',
                                               self.qos_stream)
        self.grasp_msg = JointState(name=list(JAWS))
        for a, m in self.wrench_msg.items():
            m.header.frame_id = f'{a}_base'
        self._cycles = 0
        self.marker_msg = {a: PoseArray(poses=[Pose() for _ in self.layout]) for a in ARMS}
        for a, m in self.marker_msg.items():
            m.header.frame_id = f'{a}_base'
        for a in ARMS:
            self.create_subscription(JointState, f'{a}/actuators/servo_jp',
                                     lambda m, a=a: self.on_command(a, m), self.qos_stream)
        self.period_ns = int(round(1e9 / p.rate_hz))
        self.t0_ns: int | None = None
        self.last_ns: int | None = None
        self.start_device()
        self.add_status('hardware', lambda: (0, 'simulating', {
            'rejected_commands': self.rejected,
            **{f'{a}_theta_rad': np.array2string(m.theta, precision=4)
               for a, m in self.arms.items()}}))

    def _publish_truth(self, arm: str, model: ArmModel, stamp) -> None:
        """The tissue's forces (the simulator's ground truth), to whoever reads them."""
        if self.wrench_pub[arm].get_subscription_count() > 0:
            w = self.wrench_msg[arm]
            w.header.stamp = stamp
            f = w.wrench.force
            f.x, f.y, f.z = model.contact.tolist()
            self.wrench_pub[arm].publish(w)
        if arm == 'lifter' and self.grasp_pub.get_subscription_count() > 0:
            g = self.grasp_msg
            g.header.stamp = stamp
            g.effort = [model.grasp_n, -model.grasp_n]
            self.grasp_pub.publish(g)

    def _tissue(self, arm: str) -> TissueParams:
        """The arm's tissue plane from its parameters (a bad one stops the node naming it)."""
        point, normal = (np.asarray(getattr(self.p, f'{arm}_tissue_{k}'), dtype=float)
                         for k in ('point_mm', 'normal'))
        n = float(np.linalg.norm(normal)) if normal.shape == (3,) else 0.0
        if point.shape != (3,) or not np.all(np.isfinite(point)) or not np.isfinite(n) or n == 0:
            raise ValueError(f'{arm}_tissue_point_mm / {arm}_tissue_normal: three finite '
                             f'numbers each, a nonzero normal (got {point}, {normal})')
        return TissueParams(self.p.tissue_stiffness_n_per_mm, tuple(point), tuple(normal / n))

    def on_command(self, arm: str, msg: JointState) -> None:
        model = self.arms[arm]
        q = finite_joint_values(msg, model.names)
        if q is None:
            self.rejected += 1
            return
        self.count(f'{arm}/servo_jp')
        with self.command(arm, msg.header.stamp, f'{arm}/actuators/servo_jp') as take:
            if take:
                lim = self.p.motor_limit_rad
                self.phi_cmd[arm] = clip(q, -lim, lim)
                vel = np.array(msg.velocity) if len(msg.velocity) == len(q) else np.zeros_like(q)
                self.omega_cmd[arm] = np.where(np.isfinite(vel), vel, 0.0)

    # the device's choices (nodekit.mock_device): a drive without commands holds where its
    # motors are; leaving ENABLED switches the drives off (dynamic braking: ArmModel.step
    # with enabled False, from the next physics step); enabling holds the motors where they
    # are until the next command
    HOLD_ACTION = 'drives hold'

    def on_hold(self, arm: str) -> None:
        self.phi_cmd[arm] = self.arms[arm].motors.phi.copy()
        self.omega_cmd[arm][:] = 0.0

    def on_drives_off(self) -> None:
        pass

    def on_enable(self) -> None:
        for a in self.arms:
            self.on_hold(a)

    def tick(self, t_ns: int) -> None:
        """One bus cycle ending at t_ns: physics, encoders out, tracker frames out."""
        p = self.p
        if self.t0_ns is None:
            self.t0_ns = self.last_ns = t_ns - self.period_ns
        # the time that really elapsed (a late tick does not slow the hardware down), at
        # most 10 ms, in steps of at most 1 / (rate_hz * substeps)
        elapsed = min((t_ns - self.last_ns) * 1e-9, 0.01)
        self.last_ns = t_ns
        n_steps = max(1, int(np.ceil(elapsed * p.rate_hz * p.substeps - 1e-9)))
        dt = elapsed / n_steps
        t = (t_ns - self.t0_ns) * 1e-9                 # device time since power-on
        stamp = stamp_from_ns(t_ns)
        self.watch_drives(t_ns)
        enabled = self.device_state.enabled
        self._cycles += 1
        for a, model in self.arms.items():
            tau = model.substeps(dt, n_steps, self.phi_cmd[a], self.omega_cmd[a], enabled)
            msg = self.enc_msg[a]
            msg.header.stamp = stamp
            msg.position = model.motors.encoder().tolist()
            msg.velocity = model.motors.omega.tolist()
            msg.effort = tau.tolist()                # the drives' current over the cycle
            self.enc_pub[a].publish(msg)
            if self._cycles % p.wrench_every == 0:
                self._publish_truth(a, model, stamp)
            self.count(f'{a}/measured_js')
            self.clock.expect(f'{a}/actuators/servo_jp')
            tracker = self.trackers[a]
            if tracker.capture_due(t):
                rot, p_tip = model.tip_pose()
                tracker.capture(t, trk.markers_world(rot, p_tip, self.layout))
            for tc, markers in tracker.delivered(t):
                capture_ns = self.t0_ns + int(round(tc * 1e9))
                self.marker_pub[a].publish(self._markers(a, capture_ns, markers))
                if np.all(np.isfinite(markers)):
                    # the controller acknowledges every frame it can use
                    self.clock.expect(f'{a}/measured_cp', capture_ns)

    def _markers(self, arm: str, capture_ns: int, markers: np.ndarray) -> PoseArray:
        msg = self.marker_msg[arm]
        msg.header.stamp = stamp_from_ns(capture_ns)
        for pose, m in zip(msg.poses, (markers * MM).tolist()):
            pose.position.x, pose.position.y, pose.position.z = m
        return msg


def main() -> None:
    run_node(MockArm)


if __name__ == '__main__':
    main()
