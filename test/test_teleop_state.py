"""Both teleops (ESD, Delta) as real processes: the teleop state machine over DDS.

The test node plays the console (operator present, clutch released, both hands moving at
200 Hz) and the devices the teleop drives (their operating_state, with a heartbeat). It
injects a FAULT at each device in turn and measures, on its own clock, the time from
publishing the FAULT to hearing the teleop leave ENABLED (bar: 50 ms); checks that the
setpoints hold while a device is down and that re-engaging does not jump; that a device
state going stale and ``teleop/state_command disable`` stop the teleop too.
"""
import math
import time

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from lab_robots_msgs.msg import OperatingState, StringStamped
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import Joy

from nodekit import qos
from nodekit.conversions import pose_to_np
from nodekit.testing import spawn, stop

CASES = {   # module, arguments, the devices it drives, its setpoint, its scale parameter
    'esd': ('esd_robot.nodes.teleop', [], ['feedback_controller', 'servo_drive'],
            'lifter/setpoint_cp', 'scale'),
    'delta': ('delta_robot.nodes.trajectory', ['-p', 'mode:=teleop', '-p', 'start_s:=0.0'],
              ['servo_drive'], 'setpoint_cp', 'teleop_scale'),
}


class Bench:
    """The test's console and devices around one teleop process."""

    def __init__(self, node, ns: str, devices: list[str], setpoint: str) -> None:
        self.node, self.devices = node, devices
        self.states: list[tuple[float, str]] = []
        self.setpoints: list[tuple[float, np.ndarray]] = []
        self.device_state = {d: 'ENABLED' for d in devices}
        self.heartbeat = True
        self.state_pub = {d: node.create_publisher(OperatingState, f'{ns}/{d}/operating_state',
                                                   qos.STATE) for d in devices}
        self.pose_pub = [node.create_publisher(PoseStamped, f'{ns}/console/{h}/measured_cp',
                                               qos.STREAM) for h in ('left', 'right')]
        self.present = node.create_publisher(Joy, f'{ns}/console/operator_present', qos.STATE)
        self.clutch = node.create_publisher(Joy, f'{ns}/console/clutch', qos.STATE)
        self.command = node.create_publisher(StringStamped, f'{ns}/teleop/state_command',
                                             qos.STATE)
        node.create_subscription(StringStamped, f'{ns}/teleop/current_state',
                                 lambda m: self.states.append((time.monotonic(), m.string)),
                                 qos.STATE)
        node.create_subscription(PoseStamped, f'{ns}/{setpoint}', lambda m: self.setpoints.append(
            (time.monotonic(), pose_to_np(m.pose)[0])), qos.STREAM)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(node)
        self.t0 = time.monotonic()
        self.next_beat = 0.0
        self.present.publish(Joy(buttons=[1]))
        self.clutch.publish(Joy(buttons=[0]))
        self.publish_states()

    @property
    def state(self) -> str:
        return self.states[-1][1] if self.states else ''

    def publish_states(self, only: str | None = None) -> None:
        for d in ([only] if only else self.devices):
            self.state_pub[d].publish(OperatingState(state=self.device_state[d]))
        if only is None:
            self.last_beat = time.monotonic()        # every device heard from at least now

    def run(self, seconds: float, until=None) -> bool:
        """Play the console (and the heartbeats) for ``seconds`` or until ``until()``."""
        t_end = time.monotonic() + seconds
        while time.monotonic() < t_end:
            if until is not None and until():
                return True
            now = time.monotonic()
            t = now - self.t0
            for k, pub in enumerate(self.pose_pub):     # the hands move: 10 mm circles
                m = PoseStamped()
                m.header.stamp = self.node.get_clock().now().to_msg()
                m.pose.position.x = 0.01 * math.sin(t + k)
                m.pose.position.y = 0.01 * math.cos(t + k)
                m.pose.orientation.w = 1.0
                pub.publish(m)
            if self.heartbeat and now >= self.next_beat:
                self.next_beat = now + 0.2
                self.publish_states()
            self.executor.spin_once(timeout_sec=0.005)
        return until is not None and until()


@pytest.mark.parametrize('robot', sorted(CASES))
def test_teleop_leaves_enabled_on_a_device_fault_within_50_ms(node, robot):
    module, args, devices, setpoint, _ = CASES[robot]
    ns = f'/tt_{robot}'
    proc = spawn(module, '-r', f'__ns:={ns}', '-p', 'state_timeout_s:=1.0', *args)
    try:
        b = Bench(node, ns, devices, setpoint)
        assert b.run(30.0, lambda: b.state == 'ENABLED'), f'never ENABLED: {b.states}'
        delays = []
        for i in range(6):
            dev = devices[i % len(devices)]
            assert b.run(0.5) is False and b.state == 'ENABLED'
            b.device_state[dev] = 'FAULT'
            t_fault = time.monotonic()
            b.publish_states(dev)
            assert b.run(2.0, lambda: b.state != 'ENABLED'), f'{dev} FAULT ignored'
            delays.append(b.states[-1][0] - t_fault)
            assert b.state == 'DISABLED'
            b.run(0.3)                                  # the hands move, the arm holds
            held = [p for t, p in b.setpoints if t > t_fault + 0.1]
            assert len(held) > 3 and np.ptp(np.array(held), axis=0).max() < 1e-9, \
                f'{robot}: the setpoint moved while {dev} was in FAULT'
            b.device_state[dev] = 'ENABLED'
            t_back = time.monotonic()
            b.publish_states(dev)
            assert b.run(2.0, lambda: b.state == 'ENABLED'), 'did not re-engage'
            b.run(0.05)
            after = [p for t, p in b.setpoints if t > t_back]
            assert after and np.abs(after[0] - held[-1]).max() < 1e-3, \
                f'{robot}: re-engaging jumped by {np.abs(after[0] - held[-1]).max()} m'
        print(f'{robot}: FAULT -> teleop DISABLED in '
              f'{", ".join(f"{1e3 * d:.1f}" for d in delays)} ms')
        assert max(delays) < 0.05, delays
        b.heartbeat = False                             # a device goes silent: stale
        t_silent = time.monotonic()
        assert b.run(5.0, lambda: b.state == 'DISABLED'), 'a stale device state ignored'
        # stale state_timeout_s (1 s) after the last heartbeat (which came up to 0.2 s and
        # the test's own steps before t_silent), not sooner
        assert b.states[-1][0] - b.last_beat > 0.95, b.states[-1][0] - b.last_beat
        assert b.states[-1][0] - t_silent < 2.0
        b.heartbeat = True
        assert b.run(5.0, lambda: b.state == 'ENABLED')
        b.command.publish(StringStamped(string='disable'))
        assert b.run(2.0, lambda: b.state == 'DISABLED')
        b.run(1.5)
        assert b.state == 'DISABLED', 'a disabled teleop re-enabled by itself'
        b.command.publish(StringStamped(string='enable'))
        assert b.run(2.0, lambda: b.state == 'ENABLED')
        b.clutch.publish(Joy(buttons=[1]))
        assert b.run(2.0, lambda: b.state == 'ALIGNING')
    finally:
        rc, out, err = stop(proc)
    assert rc == 0, err


def _speed(samples, t0, t1):
    """Median speed of the setpoint between t0 and t1 (m/s)."""
    pts = [(t, p) for t, p in samples if t0 <= t <= t1]
    v = [np.linalg.norm(b - a) / (tb - ta) for (ta, a), (tb, b) in zip(pts, pts[1:])
         if tb > ta]
    return float(np.median(v))


@pytest.mark.parametrize('robot', sorted(CASES))
def test_a_live_scale_changes_the_next_setpoints(node, robot):
    """``ros2 param set <teleop> scale`` through the parameter service, mid-motion: the
    setpoint speed doubles with it, and the arm does not jump."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    module, args, devices, setpoint, scale = CASES[robot]
    ns = f'/ts_{robot}'
    proc = spawn(module, '-r', f'__ns:={ns}', *args)
    try:
        b = Bench(node, ns, devices, setpoint)
        assert b.run(30.0, lambda: b.state == 'ENABLED'), f'never ENABLED: {b.states}'
        b.run(1.5)
        t_set = time.monotonic()
        before = _speed(b.setpoints, t_set - 1.0, t_set)
        teleop = 'teleop' if robot == 'esd' else 'trajectory'
        cli = node.create_client(SetParameters, f'{ns}/{teleop}/set_parameters')
        assert cli.wait_for_service(timeout_sec=10.0)
        old = {'esd': 0.25, 'delta': 1.0}[robot]
        fut = cli.call_async(SetParameters.Request(parameters=[
            Parameter(scale, value=2 * old).to_parameter_msg()]))
        assert b.run(5.0, fut.done) and fut.result().results[0].successful
        t_done = time.monotonic()
        b.run(1.5)
        after = _speed(b.setpoints, t_done + 0.3, t_done + 1.3)
        print(f'{robot}: setpoint speed {1e3 * before:.2f} -> {1e3 * after:.2f} mm/s '
              f'(x{after / before:.2f}) for {scale} x2')
        assert 1.7 < after / before < 2.3, (before, after)
        pts = [p for t, p in b.setpoints if t_set - 0.2 <= t <= t_done + 0.2]
        jumps = [np.linalg.norm(q - p) for p, q in zip(pts, pts[1:])]
        assert max(jumps) < 5 * np.median(jumps) + 1e-6, 'the scale change made a jump'
    finally:
        rc, out, err = stop(proc)
    assert rc == 0, err
