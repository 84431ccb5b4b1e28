"""mock_delta: the hardware: valves, muscles, belt drives, arms, platform and payload, the
converter board (encoder frames into a pseudo-terminal) and the strain-gauge force sensors.

In: ``valves/command`` (JointState, one entry per muscle, effort = valve voltage, V, stamped
with the control step it is for: the servo's steps between two frames). The commands that
came since the last frame are applied over the next frame period in the order of their
stamps, each for its share of the physics steps (two commands on two steps: each for one
step, the valves commanded at 1 kHz). Out: the converter's serial frames at ``rate_hz`` on the
pty linked at ``serial_link`` (the hardware's clock: frame k goes out at k / rate_hz);
``force_sensors/raw`` (lab_robots_msgs/AnalogBlock: ``force_samples`` x 12 volts per frame,
one block every ``force_every`` frames, stamped with its last frame's time: the analog inputs
sampled 40 times per control period). Physics at ``rate_hz * substeps``.

``clock: realtime`` runs on the wall clock. ``clock: lockstep`` makes this node the clock
master (nodekit.lockstep): /clock, and frame k + 1 only once the last of the
``commands_per_frame`` valve commands answering frame k (every ``answer_every``-th frame: the
encoder driver's decimation) has arrived.

Non-finite commands are rejected (the last valid one holds); commands outside 0-10 V are
clipped by the valves and counted. The valve controller's communication watchdog
(nodekit.mock_device, device time): when the last command answered a frame older than
``command_timeout_s``, both valves of each drive go to the mean of their pair (no net
torque, the co-contraction kept; ``~/operating_state`` says ``is_busy: false``, stamped with
that frame) until commands come again; ``quick_stop_s`` later the controller FAULTs (pairs
kept at their means) and takes commands only after ``enable``. A command older than the
timeout (late), stamped over 1 s ahead or before the last enable is refused; anything but
ENABLED relaxes every pair likewise. The robot starts at the home pose with the
voltages that hold it there. Every non-ideality is a parameter (config/delta.yaml).
"""
from __future__ import annotations

import array
import os
from collections import deque

import numpy as np
from lab_robots_msgs.msg import AnalogBlock
from sensor_msgs.msg import JointState

from delta_robot.devices.converter import ConverterParams, MockConverter
from delta_robot.devices.muscle import MuscleParams
from delta_robot.devices.supply import SupplyParams
from delta_robot.plant import DeltaPlant, PlantParams, ScatterParams
from delta_robot.devices.sensors import ForceSensorParams, encoder_counts, force_to_volts
from delta_robot.devices.valve import ValveParams
from delta_robot.kinematics import ik
from delta_robot.parameters import GEOMETRY, MUSCLES, STEPS_PER_FRAME, geometry
from delta_robot.trajectories import NOMINAL
from nodekit.lockstep import CLOCK_PARAMS
from nodekit.mock_device import MockDevice
from nodekit.node import stamp_from_ns, stamp_ns
from nodekit.runtime import run_node
from nodekit.params import Param
from nodekit.arrays import clip


def default_serial_link() -> str:
    return f"/tmp/lab_robots_delta_{os.environ.get('ROS_DOMAIN_ID', '0')}/converter"


_MU, _VA, _SC, _SU = MuscleParams(), ValveParams(), ScatterParams(), SupplyParams()


class MockDelta(MockDevice):
    CHANNELS = ('valves',)
    LATENCY = 'frame_to_command'
    PARAMS = {
        **GEOMETRY,
        'muscle_rest_length_m': Param(_MU.rest_length_m, 'muscle rest length',
                                      range=(0.05, 2.0)),
        'muscle_radius_m': Param(_MU.radius_m, 'muscle radius r0', range=(0.001, 0.1)),
        'muscle_braid_angle_deg': Param(_MU.braid_angle_deg, 'braid angle alpha0',
                                        range=(5.0, 50.0)),
        'supply_bar': Param(6.0, 'supply pressure = pressure at 10 V', range=(0.5, 10.0)),
        'pulley_diameter_mm': Param(63.66, 'belt pulley pitch diameter (seed)',
                                    range=(1.0, 500.0)),
        **CLOCK_PARAMS,
        'rate_hz': Param(500.0, 'converter frame rate (the hardware\'s clock)',
                         range=(10.0, 2000.0)),
        'substeps': Param(2, 'physics steps per frame', range=(1, 50)),
        'answer_every': Param(1, 'lockstep: frames per valve command (the encoder driver\'s '
                              'decimation)', range=(1, 100)),
        'commands_per_frame': Param(STEPS_PER_FRAME, 'lockstep: the valve commands answering '
                                    'a frame (the servo drive\'s steps_per_frame): the next '
                                    'frame waits for the last of them', range=(1, 10)),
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
        'valve_tau_s': Param(_VA.time_constant_s, 'valve + muscle filling time constant',
                             range=(1e-4, 1.0)),
        'valve_delay_s': Param(_VA.delay_s, 'valve dead time', range=(0.0, 0.1)),
        'valve_dead_zone_v': Param(_VA.dead_zone_v, 'valve dead zone at the bottom of the '
                                   'command range, V', range=(0.0, 5.0)),
        'valve_hysteresis_pa': Param(_VA.hysteresis_pa, 'valve hysteresis half-width, Pa',
                                     range=(0.0, 1e5)),
        'supply_drift_sd': Param(_SU.drift_sd, 'supply pressure drift, relative SD',
                                 range=(0.0, 0.5)),
        'supply_drift_tau_s': Param(_SU.drift_tau_s, 'supply drift correlation time',
                                    range=(0.01, 1e5)),
        'supply_ripple': Param(_SU.ripple, 'supply ripple, relative amplitude',
                               range=(0.0, 0.5)),
        'supply_ripple_hz': Param(_SU.ripple_hz, 'supply ripple frequency', range=(0.0, 100.0)),
        'friction_wander_sd': Param(_SC.friction_sd, 'each muscle\'s friction from cycle to '
                                    'cycle, relative SD', range=(0.0, 1.0)),
        'friction_wander_tau_s': Param(_SC.friction_tau_s, 'its correlation time',
                                       range=(0.01, 1e5)),
        'tolerance_scale': Param(1.0, 'manufacturing spread of the 12 muscles and valves '
                                 'around their nominal parameters (delta_robot.plant.TOLERANCE, '
                                 '1 sigma): 1 as specified, 0 every unit nominal',
                                 range=(0.0, 5.0)),
        'force_samples': Param(80, 'force readings per tick and channel (40 per control step '
                               'of the servo at 1 kHz: seed 002, the analog inputs sampled 40 '
                               'times per control period)', range=(1, 400)),
        'force_every': Param(2, 'publish the force readings every N ticks', range=(1, 100)),
        'force_noise_v': Param(0.02, 'strain-gauge noise, V RMS', range=(0.0, 5.0)),
        'frame_corrupt_prob': Param(0.0, 'probability a frame has a flipped bit',
                                    range=(0.0, 1.0)),
        'frame_truncate_prob': Param(0.0, 'probability a frame is cut short', range=(0.0, 1.0)),
        'stuck_channel': Param(-1, 'encoder that stops updating (-1: none)', range=(-1, 5)),
        'command_timeout_s': Param(0.02, 'the valve controller relaxes each pair to its mean '
                                   'when the last command answered a frame older than this '
                                   '(10 frames)', range=(0.001, 10.0)),
        'quick_stop_s': Param(0.5, 'relaxed this long without commands, the valve controller '
                              'FAULTs (until enable)', range=(0.0, 60.0)),
        'seed': Param(0, 'random seed of the noise, of the rig\'s wander and of the units '
                      'drawn', range=(0, 1 << 30)),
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
        valve = ValveParams(p.supply_bar * 1e5, p.valve_tau_s, p.valve_delay_s,
                            dead_zone_v=p.valve_dead_zone_v, hysteresis_pa=p.valve_hysteresis_pa)
        scatter = ScatterParams(SupplyParams(p.supply_drift_sd, p.supply_drift_tau_s,
                                             p.supply_ripple, p.supply_ripple_hz),
                                p.friction_wander_sd, p.friction_wander_tau_s)
        plant = PlantParams(muscle=muscle, valve=valve,
                            pulley_diameter_m=p.pulley_diameter_mm * 1e-3,
                            arm_inertia=p.arm_inertia, viscous=p.viscous,
                            platform_mass_kg=p.platform_mass_kg, payload_kg=p.payload_kg,
                            scatter=scatter)
        plant = plant.units(np.random.default_rng([p.seed, 1]), p.tolerance_scale)
        self.dt = 1.0 / (p.rate_hz * p.substeps)
        self.plant = DeltaPlant(g, plant, self.dt, ik(g, NOMINAL).q1, NOMINAL,
                                np.random.default_rng([p.seed, 2]))
        self.rng = np.random.default_rng(p.seed)
        self.force = ForceSensorParams(noise_v=p.force_noise_v)
        # switched on at the home pose, where the drives have been holding it
        self.u = self.plant.holding_voltages()
        # (stamp, u) since the last frame (the executor's thread adds, the hardware thread
        # takes)
        self.pending: deque[tuple[int, np.ndarray]] = deque()
        self.rejected = 0
        self._frames = 0
        self._force_block = np.zeros((p.force_every * p.force_samples, 12), dtype=np.float32)
        self.converter = MockConverter(p.serial_link or default_serial_link(),
                                       ConverterParams(p.frame_corrupt_prob,
                                                       p.frame_truncate_prob, p.stuck_channel),
                                       self.rng)
        self.force_pub = self.create_publisher(AnalogBlock, 'force_sensors/raw',
                                               self.qos_stream)
        self.force_msg = AnalogBlock(sample_rate_hz=p.rate_hz * p.force_samples, channels=12)
        self.create_subscription(JointState, 'valves/command', self.on_command,
                                 self.qos_stream)
        self.period_ns = int(round(1e9 / p.rate_hz))
        self.last_ns: int | None = None
        self.start_device()
        self.close_with(self.converter.close)   # after the hardware thread has ended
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
            self.report_recurring('nan', 'non-finite valve command rejected')
            return
        t = stamp_ns(msg.header.stamp)
        with self.command('valves', msg.header.stamp, 'valves/command') as take:
            if take:         # the valves clip to 0-10 V (counted by the plant)
                self.pending.append((t, u))

    # the device's choices (nodekit.mock_device): without commands, and in any state but
    # ENABLED, both valves of each drive go to the mean of their pair (no net torque, the
    # co-contraction, i.e. the stiffness, kept); enabling keeps them there until the next
    # command
    HOLD_ACTION = 'every pair relaxed to its mean'

    def relax(self) -> None:
        u = clip(self.u, 0.0, self.plant.p.valve.u_max_v)
        self.u = np.repeat(u.reshape(6, 2).mean(axis=1), 2)
        self.pending.clear()

    def on_hold(self, channel: str) -> None:
        self.relax()

    def on_drives_off(self) -> None:
        self.relax()

    def apply_commands(self, steps: int) -> None:
        """The physics of one frame period: the commands that came since the last frame,
        in the order of their stamps, each for its share of the ``steps`` (the latest
        ``steps`` of them if more came: a backlog); none came: the valves hold."""
        cmds = sorted(self.pending, key=lambda c: c[0])[-steps:]
        self.pending.clear()
        if not cmds or not self.device_state.enabled:
            self.plant.step(self.u, steps)
            return
        base, extra = divmod(steps, len(cmds))     # the remainder goes to the last ones
        self.plant.step_sequence([(u, base + (i >= len(cmds) - extra))
                                  for i, (_, u) in enumerate(cmds)])
        self.u = cmds[-1][1]

    def tick(self, t_ns: int) -> None:
        """One converter frame ending at t_ns: the frame out, physics, force samples."""
        if self.last_ns is None:
            self.last_ns = t_ns - self.period_ns
        self.watch_drives(t_ns)

        # the frame carries the angles sampled at the start of the tick: the board's latency
        if self.lockstep:          # frame k, sent at k / rate_hz, carries k mod 256
            self.converter.seq = (t_ns // self.period_ns) & 0xFF
        self.converter.send(encoder_counts(self.plant.q))
        if (t_ns // self.period_ns) % self.p.answer_every == 0:    # the driver's decimation
            n = self.p.commands_per_frame            # the last of the frame's commands
            self.clock.expect('valves/command', t_ns + (n - 1) * (self.period_ns // n))
        # the time that really elapsed (a late tick does not slow the hardware), at most
        # 20 steps, in steps of dt
        steps = min(max(int(round((t_ns - self.last_ns) * 1e-9 / self.dt)), 1),
                    20 * self.p.substeps)
        self.last_ns = t_ns
        self.apply_commands(steps)
        n, k = self.p.force_samples, self._frames % self.p.force_every
        self._force_block[k * n:(k + 1) * n] = force_to_volts(self.force, self.plant.tension,
                                                              self.rng, n)
        self._frames += 1
        if k == self.p.force_every - 1:
            self.force_msg.header.stamp = stamp_from_ns(t_ns)
            # array.array: rosidl copies a numpy array element by element (150 us here)
            self.force_msg.data = array.array('f', self._force_block.tobytes())
            self.force_pub.publish(self.force_msg)

def main() -> None:
    run_node(MockDelta)


if __name__ == '__main__':
    main()
