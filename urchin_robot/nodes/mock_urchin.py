"""mock_urchin: the twelve spikes' dynamics (urchin_robot.plant) driven by ``servo_jf``, on
a ground plane, with the joint sensors and the body odometry.

In: ``servo_jf`` (JointState, 36 efforts, stamped with the sensor sample it answers). Out:
``joint_sensors/raw`` (JointState, position = raw sensor readings: revolute encoders in
counts of ``counts_per_rev`` with ``zero_counts`` offset, the d_3 potentiometers in counts of
``linear_resolution_m``, noise added before quantisation) every tick of the sensor bus
(``rate_hz``, the hardware's clock); ``odom`` (nav_msgs/Odometry, the body's planar pose from
the stance feet) at ``odom_rate_hz``. Physics at ``rate_hz * substeps``.

``clock: realtime`` runs on the wall clock; ``clock: lockstep`` makes this node the clock
master (nodekit.lockstep): /clock, and the next tick only once the controller's efforts
answering this one have arrived. Non-finite commands are
rejected (the last valid one holds); commands beyond the actuator limits are clipped (and
counted); the joints' brakes hold them until the first command and whenever the command
stream goes silent. The drives' communication watchdog (nodekit.mock_device):
a command drives the joints for at most ``command_timeout_s`` of simulated time after the
sample it answered, counted physics step by physics step (a tick that runs late, the process
not scheduled, does not integrate a stale torque through the whole stall), then the brakes
engage (``~/operating_state`` says ``is_busy: false``, stamped with that step's time);
``quick_stop_s`` later the drives FAULT and take commands only after ``enable``. A command
older than the timeout (late) or stamped over 1 s ahead is refused.
"""
from __future__ import annotations


import numpy as np
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from nodekit.lockstep import CLOCK_PARAMS
from nodekit.mock_device import MockDevice
from nodekit.node import stamp_from_ns
from nodekit.runtime import run_node
from nodekit.params import Param
from urchin_robot.kinematics import ik
from urchin_robot.parameters import GEOMETRY, JOINTS
from urchin_robot.plant import PlantParams, SpikePlant

POS = (0.0, 1e6)


class MockUrchin(MockDevice):
    CHANNELS = ('joints',)
    PARAMS = {
        **GEOMETRY,
        **CLOCK_PARAMS,
        'rate_hz': Param(250.0, 'sensor bus rate (the hardware\'s clock)', range=(10.0, 5000.0)),
        'substeps': Param(4, 'physics steps per tick', range=(1, 100)),
        'odom_rate_hz': Param(20.0, 'odometry rate', range=(0.1, 1000.0)),
        'actuator_inertia': Param([0.2, 0.2, 1.0], 'reflected inertia (kg m^2, kg)',
                                  range=(1e-6, 1e3), length=3),
        'damping': Param([0.2, 0.2, 200.0], 'viscous damping', range=POS, length=3),
        'effort_limit': Param([5.0, 5.0, 200.0], 'actuator limits', range=POS, length=3),
        'stand_x_m': Param(0.10, 'x_e of the feet at start (the gait\'s stroke centre)',
                           range=(0.0, 0.3)),
        'body_weight_n': Param(3.0, 'carried by the stance feet', range=(0.0, 1000.0)),
        'ground_press_m': Param(0.0002, 'how far the stance feet are commanded into the ground',
                                range=(-0.05, 0.05)),
        'ground_stiffness': Param(5000.0, 'N/m', range=(1.0, 1e7)),
        'ground_damping': Param(20.0, 'N s/m', range=POS),
        'friction_coefficient': Param(0.8, 'foot-ground', range=(0.0, 10.0)),
        'counts_per_rev': Param(65536, 'revolute encoder resolution (16 bit)',
                                range=(16, 1 << 24)),
        'zero_counts': Param(32768, 'encoder count at 0 rad', range=(0, 1 << 24)),
        'linear_resolution_m': Param(1e-5, 'd_3 potentiometer resolution', range=(1e-9, 0.01)),
        'angle_noise_rad': Param(5e-5, 'encoder noise before quantisation', range=(0.0, 0.1),
                                 live=True),
        'linear_noise_m': Param(2e-6, 'potentiometer noise', range=(0.0, 0.01), live=True),
        'command_timeout_s': Param(0.02, 'servo_jf watchdog: a command drives the joints '
                                   'this long (simulated time), then the brakes engage',
                                   range=(0.001, 10.0)),
        'quick_stop_s': Param(0.5, 'braked this long without commands, the drives FAULT '
                              '(until enable)', range=(0.0, 60.0)),
        'seed': Param(0, 'random seed of the noise and of the spikes drawn', range=(0, 1 << 30)),
        'tolerance_scale': Param(1.0, 'manufacturing spread of the 12 spikes around their '
                                 'nominal links and actuators (urchin_robot.plant.TOLERANCE, '
                                 '1 sigma): 1 as specified, 0 every spike nominal',
                                 range=(0.0, 5.0)),
    }

    def __init__(self) -> None:
        super().__init__('mock_urchin')
        p = self.p
        y0 = 3 * np.sqrt(3) * 1e-2
        pp = PlantParams(np.array(p.actuator_inertia), np.array(p.damping),
                         np.array(p.effort_limit), y0 - p.ground_press_m, p.ground_stiffness,
                         p.ground_damping, p.friction_coefficient, p.body_weight_n, 50.0,
                         p.shell_radius_m, p.contact_offset_m, p.prism_length_m
                         ).units(np.random.default_rng([p.seed, 1]), p.tolerance_scale)
        stand = np.tile([p.stand_x_m, y0, 0.0], (12, 1))      # switched on standing
        q0, _ = ik(stand, p.contact_offset_m, p.prism_length_m)
        self.dt = 1.0 / (p.rate_hz * p.substeps)
        self.plant = SpikePlant(pp, q0, self.dt)
        self.rng = np.random.default_rng(p.seed)
        self.tau = np.zeros((12, 3))
        self.braked = True               # the actuators' brakes hold until commands arrive
        self.brakings = 0
        self.rejected = 0
        self.raw_msg = JointState(name=list(JOINTS))
        self.raw_pub = self.create_publisher(JointState, 'joint_sensors/raw', self.qos_stream)
        self.odom_pub = self.create_publisher(Odometry, 'odom', self.qos_stream)
        self.create_subscription(JointState, 'servo_jf', self.on_command, self.qos_stream)
        self.period_ns = int(round(1e9 / p.rate_hz))
        self.odom_period_ns = int(round(1e9 / p.odom_rate_hz))
        self.last_ns: int | None = None
        self.start_device()
        self.add_status('hardware', lambda: (0, 'simulating', {
            'braked': self.braked, 'brakings': self.brakings,
            'rejected_commands': self.rejected, 'clipped_commands': self.plant.clipped,
            'odometry_m': np.array2string(self.plant.odometry, precision=4),
            'feet_on_ground': int(self.plant.in_contact[:6].sum())}))

    # the device's choices (nodekit.mock_device): the joints' brakes hold them whenever no
    # command drives them: until the first command, on a timeout, and in any state but
    # ENABLED (the efforts zeroed); enabling leaves the brakes on until a command comes, so
    # re-arming never moves a joint by itself
    HOLD_ACTION = 'the brakes hold'

    def brake(self) -> None:
        if not self.braked:
            self.brakings += 1
        self.braked = True
        self.plant.qd[:] = 0.0

    def on_hold(self, channel: str) -> None:
        self.brake()

    def on_drives_off(self) -> None:
        self.tau[:] = 0.0
        self.brake()

    def on_command(self, msg: JointState) -> None:
        self.count('servo_jf')
        if list(msg.name) != JOINTS or len(msg.effort) != 36:
            self.rejected += 1
            return
        tau = np.array(msg.effort)
        if not np.all(np.isfinite(tau)):
            self.rejected += 1
            self.report_recurring('nan', 'non-finite servo_jf rejected')
            return
        with self.command('joints', msg.header.stamp, 'servo_jf') as take:
            if take:
                self.tau = tau.reshape(12, 3)
                self.braked = False

    def tick(self, t_ns: int) -> None:
        """One tick of the sensor bus ending at t_ns: physics, the sensors, the odometry."""
        p = self.p
        if self.last_ns is None:
            self.last_ns = t_ns - self.period_ns
        # the time that really elapsed (a late tick does not slow the hardware), at most 20
        # ticks' worth, in physics steps of dt; the drives' timeout counted per step
        steps = min(max(int(round((t_ns - self.last_ns) * 1e-9 / self.dt)), 1),
                    20 * p.substeps)
        crossed_odom = t_ns // self.odom_period_ns != self.last_ns // self.odom_period_ns
        dt_ns = int(round(self.dt * 1e9))
        for i in range(steps):
            if self.braked or not self.watch_drives(self.last_ns + i * dt_ns):
                break
            self.plant.step(self.tau)
        self.last_ns = t_ns
        self.watch_drives(t_ns)
        q = self.plant.q
        ang = q[:, :2] + self.rng.normal(0.0, p.angle_noise_rad, (12, 2))
        lin = q[:, 2] + self.rng.normal(0.0, p.linear_noise_m, 12)
        raw = np.empty((12, 3))
        raw[:, :2] = np.round(ang / (2 * np.pi) * p.counts_per_rev) + p.zero_counts
        raw[:, 2] = np.round(lin / p.linear_resolution_m)
        stamp = stamp_from_ns(t_ns)
        msg = self.raw_msg
        msg.header.stamp = stamp
        msg.position = raw.ravel().tolist()
        self.raw_pub.publish(msg)
        self.count('joint_sensors/raw')
        self.clock.expect('servo_jf')
        if crossed_odom:
            self.publish_odom(stamp)

    def publish_odom(self, stamp) -> None:
        msg = Odometry()
        msg.header.stamp = stamp
        msg.header.frame_id, msg.child_frame_id = 'odom', 'urchin_body'
        msg.pose.pose.position.x, msg.pose.pose.position.y = (float(v) for v in
                                                              self.plant.odometry)
        msg.pose.pose.orientation.w = 1.0
        msg.twist.twist.linear.x, msg.twist.twist.linear.y = (float(v) for v in
                                                              self.plant.body_velocity)
        self.odom_pub.publish(msg)


def main() -> None:
    run_node(MockUrchin)


if __name__ == '__main__':
    main()
