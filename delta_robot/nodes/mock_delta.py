"""mock_delta: the hardware: valves, muscles, belt drives, arms, platform and payload, the
converter board (encoder frames into a pseudo-terminal) and the strain-gauge force sensors.

In: ``valves/command`` (JointState, one entry per muscle, effort = valve voltage, V). Out: the
converter's serial frames at ``rate_hz`` on the pty linked at ``serial_link``;
``force_sensors/raw`` (Float32MultiArray, ``force_samples`` x 12 volts per tick: the
analog inputs sampled 40 times per control period). Physics at ``rate_hz * substeps``, caught
up on the wall clock. Non-finite commands are rejected (the last valid one holds); commands
outside 0-10 V are clipped by the valves and counted; when the command stream stops the
valves keep their last voltage, as real ones do (reported by the watchdog). The robot starts
at the home pose with the voltages that hold it there. Every non-ideality is a parameter
(config/delta.yaml).
"""
from __future__ import annotations

import os

import numpy as np
from sensor_msgs.msg import JointState
from std_msgs.msg import Float32MultiArray, MultiArrayDimension

from delta_robot.devices.converter import ConverterParams, MockConverter
from delta_robot.devices.muscle import MuscleParams
from delta_robot.devices.plant import DeltaPlant, PlantParams
from delta_robot.devices.sensors import ForceSensorParams, encoder_counts, force_to_volts
from delta_robot.devices.valve import ValveParams
from delta_robot.kinematics import ik
from delta_robot.parameters import DRIVE, GEOMETRY, MUSCLES, geometry
from delta_robot.trajectories import NOMINAL
from nodekit import qos
from nodekit.node import LabNode, run_node
from nodekit.params import Param
from nodekit.sim_clock import SimClock


def default_serial_link() -> str:
    return f"/tmp/lab_robots_delta_{os.environ.get('ROS_DOMAIN_ID', '0')}/converter"


class MockDelta(LabNode):
    PARAMS = {
        **GEOMETRY,
        **DRIVE,
        'rate_hz': Param(500.0, 'hardware tick = converter frame rate', range=(10.0, 2000.0)),
        'substeps': Param(2, 'physics steps per tick', range=(1, 50)),
        'serial_link': Param('', 'symlink to the pty of the converter (empty: per domain)'),
        'payload_kg': Param(0.0, 'mass on the platform (the seed: 1.1 kg disc)',
                            range=(0.0, 5.0)),
        'platform_mass_kg': Param(0.8, 'platform + passive links', range=(0.01, 20.0)),
        'arm_inertia': Param(4e-3, 'arm + pulley about the drive axis, kg m^2',
                             range=(1e-5, 1.0)),
        'viscous': Param(0.6, 'drive damping, N m s/rad', range=(0.0, 100.0)),
        'muscle_friction_n': Param(3.0, 'Coulomb friction at 0 bar', range=(0.0, 500.0)),
        'muscle_friction_per_bar': Param(3.0, 'friction increase per bar', range=(0.0, 500.0)),
        'muscle_dahl_stiffness': Param(3e5, 'pre-sliding stiffness, N/m', range=(1.0, 1e9)),
        'valve_tau_s': Param(0.012, 'valve + muscle filling time constant', range=(1e-4, 1.0)),
        'valve_delay_s': Param(0.002, 'valve dead time', range=(0.0, 0.1)),
        'force_samples': Param(40, 'force readings per tick and channel', range=(1, 400)),
        'force_every': Param(2, 'publish the force readings every N ticks', range=(1, 100)),
        'force_noise_v': Param(0.02, 'strain-gauge noise, V RMS', range=(0.0, 5.0)),
        'frame_corrupt_prob': Param(0.0, 'probability a frame has a flipped bit',
                                    range=(0.0, 1.0)),
        'frame_truncate_prob': Param(0.0, 'probability a frame is cut short', range=(0.0, 1.0)),
        'stuck_channel': Param(-1, 'encoder that stops updating (-1: none)', range=(-1, 5)),
        'command_timeout_s': Param(0.1, 'valves/command watchdog', range=(0.001, 10.0)),
        'seed': Param(0, 'random seed of the noise', range=(0, 1 << 30)),
    }

    def __init__(self) -> None:
        super().__init__('mock_delta')
        p = self.p
        g = geometry(p)
        muscle = MuscleParams(p.muscle_rest_length_m, p.muscle_radius_m,
                              p.muscle_braid_angle_deg, p_max_pa=p.supply_bar * 1e5,
                              friction_n=p.muscle_friction_n,
                              friction_per_bar=p.muscle_friction_per_bar,
                              dahl_stiffness_n_per_m=p.muscle_dahl_stiffness)
        plant = PlantParams(muscle=muscle, valve=ValveParams(p.supply_bar * 1e5, p.valve_tau_s,
                                                             p.valve_delay_s),
                            pulley_diameter_m=p.pulley_diameter_mm * 1e-3,
                            arm_inertia=p.arm_inertia, viscous=p.viscous,
                            platform_mass_kg=p.platform_mass_kg, payload_kg=p.payload_kg)
        self.dt = 1.0 / (p.rate_hz * p.substeps)
        self.plant = DeltaPlant(g, plant, self.dt, ik(g, NOMINAL).q1, NOMINAL)
        self.rng = np.random.default_rng(p.seed)
        self.force = ForceSensorParams(noise_v=p.force_noise_v)
        # switched on at the home pose, where the drives have been holding it
        self.u = self.plant.holding_voltages()
        self.rejected = 0
        self._ticks = 0
        self._force_block = np.zeros((p.force_every * p.force_samples, 12), dtype=np.float32)
        self.converter = MockConverter(p.serial_link or default_serial_link(),
                                       ConverterParams(p.frame_corrupt_prob,
                                                       p.frame_truncate_prob, p.stuck_channel),
                                       self.rng)
        self.force_pub = self.create_publisher(Float32MultiArray, 'force_sensors/raw',
                                               qos.STREAM)
        self.force_msg = Float32MultiArray()
        self.force_msg.layout.dim = [
            MultiArrayDimension(label='sample', size=p.force_samples * p.force_every,
                                stride=12 * p.force_samples * p.force_every),
            MultiArrayDimension(label='channel', size=12, stride=12)]
        self.create_subscription(JointState, 'valves/command', self.on_command, qos.STREAM)
        # like the real valves, the last analog voltage stays when the controller is silent
        self.create_watchdog('valves/command', p.command_timeout_s, 'hold')
        self.setup_operating_state('ENABLED')
        self.sim_clock = SimClock(self.dt, 20 * p.substeps)
        self.create_loop('physics', p.rate_hz, self.tick)
        self.add_status('hardware', lambda: (0, 'simulating', {
            'q_rad': np.array2string(self.plant.q, precision=4),
            'rejected_commands': self.rejected,
            'clipped_commands': self.plant.clipped_commands,
            'serial_link': str(self.converter.link),
            'frames_sent': self.converter.sent, 'frames_dropped': self.converter.dropped,
            'frames_corrupted': self.converter.corrupted,
            'frames_truncated': self.converter.truncated}))
        self.get_logger().info(f'converter on {self.converter.link} -> '
                               f'{os.path.realpath(self.converter.link)}')

    def on_command(self, msg: JointState) -> None:
        self.count('valves/command')
        if list(msg.name) != MUSCLES or len(msg.effort) != 12:
            self.rejected += 1
            return
        u = np.array(msg.effort)
        if not np.all(np.isfinite(u)):
            self.rejected += 1
            self.get_logger().warning('non-finite valve command rejected',
                                      throttle_duration_sec=1.0)
            return
        self.u = u                       # the valves clip to 0-10 V (counted by the plant)

    def tick(self) -> None:
        # the frame carries the angles sampled at the start of the tick: the board's latency
        self.converter.send(encoder_counts(self.plant.q))
        steps = self.sim_clock.steps()
        for _ in range(steps):
            self.plant.step(self.u)
        n, k = self.p.force_samples, self._ticks % self.p.force_every
        self._force_block[k * n:(k + 1) * n] = force_to_volts(self.force, self.plant.tension,
                                                              self.rng, n)
        self._ticks += 1
        if k == self.p.force_every - 1:
            self.force_msg.data = self._force_block.ravel()
            self.force_pub.publish(self.force_msg)

    def on_shutdown(self) -> None:
        self.converter.close()


def main() -> None:
    run_node(MockDelta)


if __name__ == '__main__':
    main()
