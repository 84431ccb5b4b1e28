"""mock_arm: the ESD hardware (both arms): motors, tendon-sheath, continuum, tracker, encoders.

In: ``<arm>/actuators/servo_jp`` (motor position + velocity commands). Out:
``<arm>/actuators/measured_js`` (quantised encoders, at ``rate_hz``) and
``<arm>/tracker/markers`` (geometry_msgs/PoseArray: the three IR marker positions in the
arm base frame, mm, stamped with the capture time, delivered after the tracker's latency;
an occluded marker is NaN). Physics at ``rate_hz * substeps``. Commands are clamped to the
motors' end stops; non-finite ones are rejected; a silent command stream (watchdog) makes
the drives hold position; DISABLED switches the drives off. Every non-ideality is a
parameter (config/esd.yaml).
"""
from __future__ import annotations

import time

import numpy as np
from geometry_msgs.msg import Pose, PoseArray
from sensor_msgs.msg import JointState

from esd_robot import tracker as trk
from esd_robot.actuation import Transmission, WireGeometry
from esd_robot.arm_model import ARMS, ArmModel, ArmParams
from esd_robot.devices.continuum import ContinuumParams
from esd_robot.devices.motor import MotorParams
from esd_robot.devices.optical_tracker import OpticalTracker, TrackerParams
from esd_robot.devices.tendon_sheath import TendonSheathParams
from esd_robot.parameters import ARM_LENGTH, DRUM_RADIUS, HOME_INSERTION, LEAD, WIRE_OFFSET
from nodekit import qos
from nodekit.conversions import finite_joint_values, joint_state
from nodekit.node import LabNode, run_node
from nodekit.params import Param



class MockArm(LabNode):
    PARAMS = {
        'rate_hz': Param(200.0, 'hardware tick rate', range=(10.0, 5000.0)),
        'substeps': Param(5, 'physics steps per tick', range=(1, 100)),
        'encoder_every': Param(2, 'publish the encoders every N ticks', range=(1, 1000)),
        'arm_length_mm': ARM_LENGTH,
        'wire_offset_mm': WIRE_OFFSET,
        'drum_radius_mm': DRUM_RADIUS,
        'lead_mm_per_rev': LEAD,
        'home_insertion_mm': HOME_INSERTION,
        'motor_inertia': Param(2e-6, 'kg m^2', range=(1e-9, 1.0)),
        'motor_viscous': Param(1e-6, 'N m s/rad', range=(0.0, 1.0)),
        'motor_coulomb': Param(2e-4, 'N m', range=(0.0, 1.0)),
        'drive_kp': Param(0.05, 'drive position gain N m/rad', range=(0.0, 100.0)),
        'drive_kd': Param(6e-4, 'drive velocity gain N m s/rad', range=(0.0, 10.0)),
        'torque_limit': Param(0.2, 'N m', range=(0.0, 100.0)),
        'encoder_counts_per_rev': Param(16384, 'encoder resolution', range=(16, 1 << 30)),
        'motor_limit_rad': Param(250.0, 'end stops, |phi| (rad): beyond every motor\'s range', range=(0.0, 1e4)),
        'backlash_mm': Param(0.1, 'tendon-sheath backlash half-width', range=(0.0, 10.0)),
        'tendon_gain': Param(0.96, 'tendon-sheath transmission gain', range=(0.1, 1.0)),
        'tendon_tau_s': Param(0.01, 'distal lag', range=(0.0, 1.0)),
        'sag_rad': Param(0.02, 'static droop of the section', range=(-0.5, 0.5)),
        'coupling': Param(0.03, 'cross-coupling of the bending planes', range=(-0.5, 0.5)),
        'tracker_rate_hz': Param(60.0, 'tracker frame rate', range=(1.0, 60.0)),
        'tracker_latency_s': Param(0.015, 'tracker latency', range=(0.0, 1.0)),
        'tracker_noise_mm': Param(0.05, 'marker noise (1 sigma)', range=(0.0, 10.0)),
        'tracker_dropout_prob': Param(0.002, 'per-frame dropout start probability',
                                      range=(0.0, 1.0)),
        'tracker_dropout_s': Param(0.2, 'dropout duration', range=(0.0, 10.0)),
        'marker_radius_mm': Param(8.0, 'marker triangle radius', range=(0.5, 100.0)),
        'command_timeout_s': Param(0.05, 'servo_jp watchdog', range=(0.001, 10.0)),
        'seed': Param(0, 'random seed of the noise', range=(0, 1 << 30)),
    }

    def __init__(self) -> None:
        super().__init__('mock_arm')
        p = self.p
        params = ArmParams(
            geometry=WireGeometry(p.arm_length_mm, p.wire_offset_mm),
            transmission=Transmission(p.drum_radius_mm, p.lead_mm_per_rev),
            motor=MotorParams(p.motor_inertia, p.motor_viscous, p.motor_coulomb, p.drive_kp,
                              p.drive_kd, p.torque_limit, p.encoder_counts_per_rev),
            tendon=TendonSheathParams(p.backlash_mm, p.tendon_gain, p.tendon_tau_s),
            continuum=ContinuumParams(p.sag_rad, p.coupling))
        tp = TrackerParams(p.tracker_rate_hz, p.tracker_latency_s, p.tracker_noise_mm,
                           p.tracker_dropout_prob, p.tracker_dropout_s)
        self.arms = {a: ArmModel(a, params) for a in ARMS}
        self.trackers = {a: OpticalTracker(tp, seed=p.seed + i) for i, a in enumerate(ARMS)}
        self.layout = trk.marker_layout(p.marker_radius_mm)
        home = params.transmission.motor_from_insertion(p.home_insertion_mm)
        for arm in self.arms.values():
            arm.motors.phi[0] = home
            arm.step(1e-4, arm.motors.phi.copy(), np.zeros_like(arm.motors.phi), True)
        self.phi_cmd = {a: m.motors.phi.copy() for a, m in self.arms.items()}
        self.omega_cmd = {a: np.zeros_like(m.motors.phi) for a, m in self.arms.items()}
        self.rejected = 0
        self.last_stamp = {a: None for a in ARMS}
        self.enc_pub = {a: self.create_publisher(JointState, f'{a}/actuators/measured_js',
                                                 qos.STREAM) for a in ARMS}
        self.marker_pub = {a: self.create_publisher(PoseArray, f'{a}/tracker/markers',
                                                    qos.STREAM) for a in ARMS}
        self.wd = {}
        for a in ARMS:
            self.create_subscription(JointState, f'{a}/actuators/servo_jp',
                                     lambda m, a=a: self.on_command(a, m), qos.STREAM)
            self.wd[a] = self.create_watchdog(f'{a}/actuators/servo_jp', p.command_timeout_s,
                                              'hold', stale_cb=lambda _, a=a: self.hold(a))
        self.setup_operating_state('ENABLED')
        self.t0 = time.monotonic()
        self.t_sim = 0.0
        self._ticks = 0
        self.create_loop('physics', p.rate_hz, self.step)
        self.add_status('hardware', lambda: (0, 'simulating', {
            'rejected_commands': self.rejected,
            **{f'{a}_theta_rad': np.array2string(m.theta, precision=4)
               for a, m in self.arms.items()}}))

    def hold(self, arm: str) -> None:
        self.phi_cmd[arm] = self.arms[arm].motors.phi.copy()
        self.omega_cmd[arm][:] = 0.0

    def on_command(self, arm: str, msg: JointState) -> None:
        model = self.arms[arm]
        q = finite_joint_values(msg, model.names)
        if q is None:
            self.rejected += 1
            return
        self.wd[arm].feed()
        self.count(f'{arm}/servo_jp')
        key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        if key != self.last_stamp[arm]:       # a command caused by a new console sample
            self.last_stamp[arm] = key
            self.record_latency(msg.header.stamp)      # console sample -> motor command
        lim = self.p.motor_limit_rad
        self.phi_cmd[arm] = np.clip(q, -lim, lim)
        vel = np.array(msg.velocity) if len(msg.velocity) == len(q) else np.zeros_like(q)
        self.omega_cmd[arm] = np.where(np.isfinite(vel), vel, 0.0)

    def step(self) -> None:
        # integrate the wall time that really elapsed (a late tick does not slow the
        # hardware down), in steps of at most 1 / (rate_hz * substeps)
        t = time.monotonic() - self.t0
        elapsed = min(t - self.t_sim, 0.01)     # never spiral: at most 10 ms per tick
        self.t_sim = t
        n_steps = max(1, int(np.ceil(elapsed * self.p.rate_hz * self.p.substeps)))
        dt = elapsed / n_steps
        enabled = self.device_state.enabled
        stamp_now = self.get_clock().now()
        self._ticks += 1
        for a, model in self.arms.items():
            for _ in range(n_steps):
                model.step(dt, self.phi_cmd[a], self.omega_cmd[a], enabled)
            if self._ticks % self.p.encoder_every == 0:
                self.enc_pub[a].publish(joint_state(model.names, model.motors.encoder(),
                                                    stamp_now.to_msg(), model.motors.omega))
            tracker = self.trackers[a]
            if tracker.capture_due(t):
                rot, p_tip = model.tip_pose()
                tracker.capture(t, trk.markers_world(rot, p_tip, self.layout))
            for tc, markers in tracker.delivered(t):
                msg = PoseArray()
                capture_ns = stamp_now.nanoseconds - int((t - tc) * 1e9)
                msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(capture_ns, 10**9)
                msg.header.frame_id = f'{a}_base'
                for m in markers:
                    pose = Pose()
                    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in m)
                    msg.poses.append(pose)
                self.marker_pub[a].publish(msg)


def main() -> None:
    run_node(MockArm)


if __name__ == '__main__':
    main()
