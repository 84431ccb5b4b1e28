"""encoder_driver: the converter board's serial frames -> ``actuators/measured_js``.

A reader thread opens ``port`` (pyserial, ``baud``), parses the 16-byte frames
(delta_robot.serial_frame: sync word, sequence number, six 16-bit counts, checksum), counts
and drops corrupt or truncated frames and sequence gaps, and keeps the last two good
frames. The publisher runs at ``control_rate_hz``, faster than the 500 Hz frames, and
extrapolates linearly from the last two frames (at most ``max_extrapolation_s`` ahead);
until the first frame it publishes ``initial_rad`` (the seed's initialisation with initial
values). An unplugged port is reported and reopened every ``retry_s`` without crashing;
frames older than ``stale_s`` stop the publication (the servo's watchdog then holds the
drives). A channel that stays frozen for ``stuck_s`` while the others move is reported.
"""
from __future__ import annotations

import threading
import time

import numpy as np
import rclpy
import serial
from sensor_msgs.msg import JointState

from delta_robot import serial_frame
from delta_robot.devices.sensors import counts_to_angle
from delta_robot.kinematics import ik
from delta_robot.nodes.mock_delta import default_serial_link
from delta_robot.parameters import ACTUATORS, default_geometry
from delta_robot.trajectories import NOMINAL
from nodekit import qos
from nodekit.conversions import joint_state
from nodekit.node import ERROR, OK, WARN, LabNode, run_node
from nodekit.params import Param


class EncoderDriver(LabNode):
    PARAMS = {
        'port': Param('', 'serial port of the converter (empty: the mock\'s per-domain link)'),
        'baud': Param(115200, 'line rate', range=(1200, 4000000)),
        'frame_rate_hz': Param(500.0, 'frames per second the board sends', range=(1.0, 5000.0)),
        'control_rate_hz': Param(1000.0, 'publication rate (extrapolated)', range=(1.0, 5000.0)),
        'max_extrapolation_s': Param(0.004, 'extrapolate at most this far past a frame',
                                     range=(0.0, 0.1)),
        'stale_s': Param(0.02, 'stop publishing when the last frame is older',
                         range=(0.001, 5.0)),
        'retry_s': Param(1.0, 'reopen an unplugged port after', range=(0.05, 60.0)),
        'stuck_s': Param(2.0, 'a frozen channel while others move is reported after',
                         range=(0.1, 600.0)),
        'initial_rad': Param([float(x) for x in ik(default_geometry(), NOMINAL).q1],
                             'angles published before the first frame', length=6,
                             range=(-3.2, 3.2)),
    }

    def __init__(self) -> None:
        super().__init__('encoder_driver')
        p = self.p
        load = serial_frame.line_load(p.frame_rate_hz, p.baud)
        if load > 1.0:
            self.get_logger().warning(f'{p.frame_rate_hz:g} frames/s need {100 * load:.0f} % '
                                      f'of a {p.baud} baud line')
        self.port = p.port or default_serial_link()
        self.parser = serial_frame.FrameParser()
        self.lock = threading.Lock()
        self.frames: list[tuple[float, np.ndarray]] = []      # last two (t, angles)
        self.seq: int | None = None
        self.gaps = 0
        self.connected = False
        self.open_errors = 0
        self.last_error = ''
        self.last_change = np.full(6, time.monotonic())
        self.stuck = np.zeros(6, dtype=bool)
        self.initial = np.array(p.initial_rad)
        self.pub = self.create_publisher(JointState, 'actuators/measured_js', qos.STREAM)
        self.running = True
        self.reader = threading.Thread(target=self.read_loop, daemon=True)
        self.reader.start()
        self.create_loop('publish', p.control_rate_hz, self.publish)
        self.add_status('serial', self.status)

    # ------------------------------------------------------------------ reader thread
    def read_loop(self) -> None:
        while self.running:
            try:
                with serial.Serial(self.port, self.p.baud, timeout=0.05) as ser:
                    self.connected = True
                    self.get_logger().info(f'reading the converter on {self.port}')
                    while self.running:
                        data = ser.read(ser.in_waiting or serial_frame.FRAME_LEN)
                        if data:
                            self.on_bytes(data, time.monotonic())
            except (serial.SerialException, OSError) as err:
                if not self.running or not rclpy.ok():
                    return
                if self.connected:
                    self.get_logger().error(f'serial port {self.port} lost: {err}')
                self.connected = False
                self.open_errors += 1
                self.last_error = str(err)
                self.get_logger().warning(f'cannot read {self.port} ({err}); retrying every '
                                          f'{self.p.retry_s:g} s', throttle_duration_sec=10.0)
                time.sleep(self.p.retry_s)

    def on_bytes(self, data: bytes, t_rx: float) -> None:
        period = 1.0 / self.p.frame_rate_hz
        for seq, counts in self.parser.feed(data):
            n = 1 if self.seq is None else (seq - self.seq) & 0xFF
            if self.seq is not None and n != 1:
                self.gaps += 1
            self.seq = seq
            q = counts_to_angle(np.array(counts))
            with self.lock:
                # frame time on the board's clock (sequence number x period), re-anchored
                # to the arrival time when they drift apart: frames read in one burst are
                # still one period apart, so the velocity stays sane
                t = t_rx if not self.frames else self.frames[-1][0] + max(n, 1) * period
                if abs(t - t_rx) > period:
                    t = t_rx
                if self.frames:
                    changed = q != self.frames[-1][1]
                    self.last_change[changed] = t
                    frozen = t - self.last_change > self.p.stuck_s
                    self.stuck = frozen & (~frozen).any()
                self.frames = (self.frames + [(t, q)])[-2:]

    # ------------------------------------------------------------------ publisher
    def publish(self) -> None:
        now = time.monotonic()
        with self.lock:
            frames = list(self.frames)
        stamp = self.get_clock().now().to_msg()
        if not frames:
            self.pub.publish(joint_state(ACTUATORS, self.initial, stamp, np.zeros(6)))
            return
        t1, q1 = frames[-1]
        if now - t1 > self.p.stale_s:
            return                          # no data: say nothing rather than guess
        vel = np.zeros(6)
        if len(frames) == 2 and t1 > frames[0][0]:
            vel = (q1 - frames[0][1]) / (t1 - frames[0][0])
        ahead = min(now - t1, self.p.max_extrapolation_s)
        self.pub.publish(joint_state(ACTUATORS, q1 + vel * ahead, stamp, vel))
        self.count('actuators/measured_js')

    def status(self):
        vals = {'port': self.port, 'connected': self.connected, 'frames': self.parser.frames,
                'corrupt_frames': self.parser.corrupt, 'skipped_bytes': self.parser.skipped_bytes,
                'sequence_gaps': self.gaps, 'open_errors': self.open_errors,
                'stuck_channels': [ACTUATORS[i] for i in np.flatnonzero(self.stuck)]}
        if not self.connected:
            return ERROR, f'port not open: {self.last_error}', vals
        if self.stuck.any() or self.parser.corrupt:
            return WARN, 'stuck channel' if self.stuck.any() else 'corrupt frames', vals
        return OK, 'reading', vals

    def on_shutdown(self) -> None:
        self.running = False


def main() -> None:
    run_node(EncoderDriver)


if __name__ == '__main__':
    main()
