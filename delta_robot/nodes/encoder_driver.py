"""encoder_driver: the converter board's serial frames -> ``actuators/measured_js``.

A reader thread opens ``port`` (pyserial, ``baud``), parses the 16-byte frames
(delta_robot.serial_frame: sync word, sequence number, six 16-bit counts, checksum), counts and
drops corrupt or truncated frames and sequence gaps, and publishes every ``publish_every``-th
good frame at once, from the executor's thread (the hardware's sample clocks the drive loop:
servo_drive answers each), stamped with the frame's time: on the board's clock (sequence number
x frame period, re-anchored to the arrival time when they drift apart) in real time; under
lockstep the simulated frame time, k / frame_rate_hz with k the sequence number unwrapped
against the node's clock. An unplugged port is reported and reopened every ``retry_s`` without
crashing; a channel that stays frozen for ``stuck_s`` while the others move is reported.
"""
from __future__ import annotations

import select
import sys
import threading
import time

import numpy as np
import rclpy
import serial
from sensor_msgs.msg import JointState

from delta_robot import serial_frame
from delta_robot.devices.sensors import counts_to_angle
from delta_robot.nodes.mock_delta import default_serial_link
from delta_robot.parameters import ACTUATORS
from nodekit.diagnostics import ERROR, OK, WARN
from nodekit.node import LabNode, stamp_from_ns
from nodekit.runtime import run_node
from nodekit.params import Param


# composed lockstep: longest wait for a frame after a bus cycle. The pty hands a frame on
# through a kernel worker, which on a machine busy with two lockstep runs was seen to take
# longer than 50 ms: the frame then waited for a poll that never came (the clock master
# waits for its answer) and the run stopped at the lockstep timeout. The wait ends as soon
# as the frame is in, so a long bound costs nothing when frames flow.
POLL_WAIT_S = 1.0
# real time: a frame is still answered while this many newer ones wait behind it
BACKLOG_FRAMES = 1


class EncoderDriver(LabNode):
    PARAMS = {
        'port': Param('', 'serial port of the converter (empty: the mock\'s per-domain link)'),
        'baud': Param(115200, 'line rate', range=(1200, 4000000)),
        'frame_rate_hz': Param(500.0, 'frames per second the board sends',
                               range=(1.0, 5000.0)),
        'publish_every': Param(1, 'publish every N-th frame (the drive loop\'s rate is the '
                               'frame rate / N)', range=(1, 100)),
        'retry_s': Param(1.0, 'reopen an unplugged port after', range=(0.05, 60.0), live=True),
        'stuck_s': Param(2.0, 'a frozen channel while others move is reported after',
                         range=(0.1, 600.0), live=True),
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
        self.period_ns = int(round(1e9 / p.frame_rate_hz))
        self.last: tuple[int, np.ndarray] | None = None     # (frame time ns, angles)
        self.seq: int | None = None
        self.n_frames = 0
        self.gaps = 0
        self.queued_ns = -1              # the newest frame handed to the executor
        self.superseded = 0
        self.connected = False
        self.open_errors = 0
        self.last_error = ''
        self.last_change = np.zeros(6)
        self.stuck = np.zeros(6, dtype=bool)
        self.msg = JointState(name=list(ACTUATORS))
        self.pub = self.create_publisher(JointState, 'actuators/measured_js', self.qos_stream)
        self.loop = self.create_triggered_loop('frames', p.frame_rate_hz / p.publish_every)
        # the reader thread must get the interpreter within a fraction of a frame period when
        # a frame arrives, not after CPython's default 5 ms switch interval
        sys.setswitchinterval(min(sys.getswitchinterval(), 2e-4))
        self.running = True
        self._ser: serial.Serial | None = None
        comp = self._composition
        # composed with the lockstep clock master: the port is read after each bus cycle,
        # in the executor's thread (as a driver woken by the board's interrupt), not by a
        # reader thread handing frames over through an executor wake-up per frame
        self.polled = bool(self.lockstep and comp is not None and comp.clock_master)
        if self.polled:
            comp.after_tick.append(self.poll)
            self.close_with(self._close_port)
            # open before the first bus cycle: a frame the board sends while nothing holds
            # the line open is lost, and in lockstep the clock master waits for its answer
            self._open_polled()
        else:
            self.reader = threading.Thread(target=self.read_loop, daemon=True)
            self.reader.start()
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
                            self.on_bytes(data, self.now_ns())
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

    def poll(self, _t_ns: int) -> None:
        """After a bus cycle of the clock master in this process: the frames it wrote (the
        pty usually hands them on within microseconds; waited for up to POLL_WAIT_S)."""
        if self._ser is None and not self._open_polled():
            return
        frames = self.parser.frames + self.parser.corrupt
        t_end = time.monotonic() + POLL_WAIT_S
        while True:
            try:
                n = self._ser.in_waiting
                data = self._ser.read(n) if n else b''
            except (serial.SerialException, OSError) as err:
                self.get_logger().error(f'serial port {self.port} lost: {err}')
                self._close_port()
                return
            if data:
                self.on_bytes(data, self.now_ns())
            if self.parser.frames + self.parser.corrupt > frames:
                return
            if time.monotonic() > t_end:
                self.report_recurring('poll', f'no frame within {POLL_WAIT_S:g} s of the bus '
                                      'cycle: the converter sent none, or the line held it')
                return
            select.select([self._ser.fileno()], [], [], max(t_end - time.monotonic(), 0.0))

    def _open_polled(self) -> bool:
        try:
            self._ser = serial.Serial(self.port, self.p.baud, timeout=0)
            self.connected = True
        except (serial.SerialException, OSError) as err:
            self.open_errors += 1
            self.last_error = str(err)
        return self._ser is not None

    def _close_port(self) -> None:
        if self._ser is not None:
            self._ser.close()
            self._ser, self.connected = None, False

    def on_bytes(self, data: bytes, t_rx_ns: int) -> None:
        for seq, counts in self.parser.feed(data):
            n = 1 if self.seq is None else (seq - self.seq) & 0xFF
            if self.seq is not None and n != 1:
                self.gaps += 1
            self.seq = seq
            q = counts_to_angle(np.array(counts))
            t = self.frame_time(seq, max(n, 1), t_rx_ns)
            if self.last is not None:
                changed = q != self.last[1]
                self.last_change[changed] = t * 1e-9
                frozen = t * 1e-9 - self.last_change > self.p.stuck_s
                self.stuck = frozen & (~frozen).any()
            else:
                self.last_change[:] = t * 1e-9
            vel = np.zeros(6) if self.last is None or t <= self.last[0] else \
                (q - self.last[1]) / ((t - self.last[0]) * 1e-9)
            self.last = (t, q)
            self.n_frames += 1
            # decimated by the frame's index (its time / period): under lockstep the mock
            # expects the answers to the same frames
            if (t // self.period_ns) % self.p.publish_every != 0:
                continue
            ex = self.executor
            if self.polled:
                self.publish(t, q, vel)                    # in the executor's thread already
            elif ex is not None:
                # published from the executor's thread (in a container its in-process
                # subscribers run there, with the rest of their node); none before it spins
                self.queued_ns = t
                ex.create_task(self.publish, t, q, vel)

    def frame_time(self, seq: int, n: int, t_rx_ns: int) -> int:
        """The frame's time, ns."""
        period = self.period_ns
        if self.sim_time:          # lockstep: frame k is sent at k * period, seq = k mod 256
            k_est = self.now_ns() // period
            k = k_est + ((seq - k_est + 128) & 0xFF) - 128
            return k * period
        # real time: the board's clock (sequence number x period), anchored to the earliest
        # arrivals: a frame is never stamped after it arrived (the anchor moves to an arrival
        # earlier than the clock says) and is re-anchored when the clock falls a period
        # behind; frames read in one burst are still a period apart
        t = t_rx_ns if self.last is None else self.last[0] + n * period
        return t_rx_ns if t > t_rx_ns or t < t_rx_ns - period else t

    def publish(self, t_ns: int, q: np.ndarray, vel: np.ndarray) -> None:
        if t_ns < self.queued_ns - BACKLOG_FRAMES * self.period_ns and not self.sim_time:
            # more than BACKLOG_FRAMES newer frames wait behind this one (the executor fell
            # behind the board): the latest win, as on every stream, or the drive would
            # answer a backlog of stale frames with commands the valve controller refuses as
            # late, until its watchdog quick-stops (test_delta_graph under load); one frame
            # behind is a stall of the executor, answered a period late (a UART's FIFO).
            # Lockstep loses nothing: the mock waits for each answer, so no frame is ever
            # queued behind another.
            self.superseded += 1
            return
        with self.loop.tick(t_ns):
            msg = self.msg
            msg.header.stamp = stamp_from_ns(t_ns)
            msg.position = q.tolist()
            msg.velocity = vel.tolist()
            self.record_latency(msg.header.stamp, 'frame_to_publish')
            self.pub.publish(msg)
            self.count('actuators/measured_js')

    def status(self):
        vals = {'port': self.port, 'connected': self.connected, 'frames': self.parser.frames,
                'corrupt_frames': self.parser.corrupt, 'skipped_bytes': self.parser.skipped_bytes,
                'sequence_gaps': self.gaps, 'open_errors': self.open_errors,
                'superseded_frames': self.superseded,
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
