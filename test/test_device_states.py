"""CRTK states act on every mock device: ``disable`` turns the actuators off at once (before
the next bus tick), commands are not taken while disabled, ``enable`` re-arms without a
jump. The mock nodes run in this process on their own real-time bus clock; the state
commands and actuator commands reach them over DDS from the test node."""

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

from nodekit import qos
from nodekit.node import stamp_from_ns
from nodekit.testing import NodeRig


@pytest.fixture
def rig(ros, node):
    made = []

    def make(cls):
        r = NodeRig(node, cls())
        made.append(r)
        assert r.spin(5.0, lambda: r.states and r.states[-1] == 'ENABLED')
        return r
    yield make
    for r in made:
        r.close()


def test_mock_delta_disable_relaxes_every_valve_pair(rig, node):
    from delta_robot.nodes.mock_delta import MockDelta
    from delta_robot.parameters import MUSCLES
    r = rig(MockDelta)
    dev = r.dev
    pub = node.create_publisher(JointState, '/valves/command', qos.STREAM)
    u = np.tile([7.0, 3.0], 6)                           # a net torque on every drive

    def send(v):
        m = JointState(name=MUSCLES, effort=list(v))
        m.header.stamp = node.get_clock().now().to_msg()
        pub.publish(m)
    assert r.spin(5.0, lambda: (send(u), np.allclose(dev.u, u))[1]), 'command not taken'
    r.command('disable', 'DISABLED')
    np.testing.assert_allclose(dev.u, 5.0)               # at once: every pair at its mean
    send(np.tile([10.0, 0.0], 6))
    r.spin(0.1)
    np.testing.assert_allclose(dev.u, 5.0)               # commands not taken
    r.command('enable', 'ENABLED')
    r.spin(0.05)
    np.testing.assert_allclose(dev.u, 5.0)               # re-armed: no jump to old commands
    assert r.spin(5.0, lambda: (send(u), np.allclose(dev.u, u))[1]), 'not re-armed'


def test_mock_urchin_disable_brakes_the_drives(rig, node):
    from urchin_robot.nodes.mock_urchin import MockUrchin
    from urchin_robot.parameters import JOINTS
    r = rig(MockUrchin)
    dev = r.dev
    pub = node.create_publisher(JointState, '/servo_jf', qos.STREAM)
    tau = np.full(36, 0.05)

    def send(v):
        m = JointState(name=JOINTS, effort=list(v))
        m.header.stamp = node.get_clock().now().to_msg()
        pub.publish(m)
    assert r.spin(5.0, lambda: (send(tau), not dev.braked)[1]), 'command not taken'
    r.command('disable', 'DISABLED')
    assert dev.braked and not dev.tau.any() and not dev.plant.qd.any()   # at once
    q = dev.plant.q.copy()
    for _ in range(20):
        send(tau)
        r.spin(0.01)
    assert dev.braked and np.array_equal(dev.plant.q, q)    # commands not taken: nothing moves
    r.command('enable', 'ENABLED')
    m = JointState(name=JOINTS, effort=list(tau))       # stamped 1 ms before the enable,
    armed = dev.drives.watchdogs['joints'].armed_ns
    m.header.stamp = stamp_from_ns(armed - 1_000_000)     # fresh (< 20 ms)
    pub.publish(m)                                       # ... and delivered after it
    r.spin(0.05)
    assert dev.braked and np.array_equal(dev.plant.q, q)    # re-armed: braked until a command
    assert dev.drives.refused >= 1                        # stamped before the enable
    assert r.spin(5.0, lambda: (send(tau), not dev.braked)[1]), 'not re-armed'


def test_mock_arm_disable_turns_the_drives_off(rig, node):
    from esd_robot.nodes.mock_arm import MockArm
    r = rig(MockArm)
    dev = r.dev
    model = dev.arms['lifter']
    pub = node.create_publisher(JointState, '/lifter/actuators/servo_jp', qos.STREAM)
    home = model.motors.phi.copy()

    def send(phi):
        m = JointState(name=model.names, position=list(phi))
        m.header.stamp = node.get_clock().now().to_msg()
        pub.publish(m)
    target = home + 0.5
    assert r.spin(5.0, lambda: (send(target), abs(model.motors.phi[1] - target[1]) < 0.02)[1])
    r.command('disable', 'DISABLED')
    phi = model.motors.phi.copy()
    for _ in range(30):
        send(home)                                      # commands not taken: no motion
        r.spin(0.01)
    assert np.abs(model.motors.phi - phi).max() < 0.01
    r.command('enable', 'ENABLED')
    np.testing.assert_allclose(dev.phi_cmd['lifter'], model.motors.phi)  # holds: no jump
    r.spin(0.2)
    assert np.abs(model.motors.phi - phi).max() < 0.01
    assert r.spin(5.0, lambda: (send(home), abs(model.motors.phi[1] - home[1]) < 0.02)[1])


def test_master_console_disable_renders_no_force(rig, node):
    from console.nodes.master_console import MasterConsole
    r = rig(MasterConsole)
    dev = r.dev
    pub = node.create_publisher(WrenchStamped, '/console/left/servo_cf', qos.STREAM)

    def send(fx):
        m = WrenchStamped()
        m.wrench.force.x = fx
        pub.publish(m)
    assert r.spin(5.0, lambda: (send(3.0), dev.rendered['left'][0] == 3.0)[1])
    r.command('disable', 'DISABLED')
    assert not dev.rendered['left'].any()
    for _ in range(10):
        send(3.0)
        r.spin(0.01)
    assert not dev.rendered['left'].any()
    r.command('enable', 'ENABLED')
    assert r.spin(5.0, lambda: (send(3.0), dev.rendered['left'][0] == 3.0)[1])


def _command_for(kind):
    """(device class, command topic, a valid command's JointState fields, watchdogs)."""
    if kind == 'esd':
        from esd_robot.nodes.mock_arm import MockArm
        from esd_robot.joints import ARMS

        def fields(dev):
            m = dev.arms['lifter']
            return dict(name=m.names, position=m.motors.phi.tolist())
        return (MockArm, '/lifter/actuators/servo_jp', fields,
                lambda d: [d.drives.watchdogs[ARMS[0]]])
    if kind == 'delta':
        from delta_robot.nodes.mock_delta import MockDelta
        from delta_robot.parameters import MUSCLES
        return (MockDelta, '/valves/command',
                lambda dev: dict(name=MUSCLES, effort=list(dev.u)),
                lambda d: [d.drives.watchdogs['valves']])
    from urchin_robot.nodes.mock_urchin import MockUrchin
    from urchin_robot.parameters import JOINTS
    return (MockUrchin, '/servo_jf', lambda dev: dict(name=JOINTS, effort=[0.0] * 36),
            lambda d: [d.drives.watchdogs['joints']])


@pytest.mark.parametrize('kind', ['esd', 'delta', 'urchin'])
def test_drive_watchdog_holds_quick_stops_and_needs_an_enable(rig, node, kind):
    """The device's communication watchdog over DDS: commands stop -> is_busy false,
    stamped within the timeout (+ two bus cycles) of the cycle the last command taken aged
    from, and that command one of the last sent; quick_stop_s later FAULT, and commands are
    refused until enable; a command stamped in the future is refused."""
    cls, topic, fields, watchdogs = _command_for(kind)
    r = rig(cls)
    dev = r.dev
    wd = watchdogs(dev)[0]
    pub = node.create_publisher(JointState, topic, qos.STREAM)
    last = {}

    def send(ahead_s=0.0):
        # a command answering the device's present cycle (as the drive would)
        m = JointState(**fields(dev))
        t = dev.now_ns() + int(ahead_s * 1e9)
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(t, 1_000_000_000)
        last['t'] = t
        pub.publish(m)
    assert r.spin(5.0, lambda: (send(), wd.live)[1]), 'commands not taken'
    assert r.spin(2.0, lambda: r.messages and r.messages[-1].is_busy), 'is_busy never true'
    for _ in range(20):
        send()
        r.spin(0.005)
    t_last, n = last['t'], len(r.messages)
    assert r.spin(2.0, lambda: any(not m.is_busy for m in r.messages[n:])), 'never held'
    held = next(m for m in r.messages[n:] if not m.is_busy)
    aged = wd.last_ns                         # a command ages from the cycle it came in
    after_ms = (held.header.stamp.sec * 1e9 + held.header.stamp.nanosec - aged) / 1e6
    timeout_ms = dev.p.command_timeout_s * 1e3
    period_ms = 1e3 / dev.p.rate_hz
    assert timeout_ms - 1 <= after_ms <= timeout_ms + 2 * period_ms + 5, after_ms
    # the device took the stream to its end (its own cycles may lag the sender's clock on a
    # loaded machine, by less than the 5 ms between the last sends)
    assert t_last - aged < 5e6 + 2 * period_ms * 1e6, (t_last - aged) / 1e6
    assert dev.device_state.state == 'ENABLED'           # held, not yet quick-stopped
    assert r.spin(3.0, lambda: dev.device_state.state == 'FAULT'), 'no quick stop'
    assert 'quick stop' in dev.device_state.reason
    for _ in range(5):
        send()
        r.spin(0.01)
    assert not wd.live                                   # FAULT: not taken until enable
    r.command('enable', 'ENABLED')
    refused = wd.refused
    send(ahead_s=5.0)                                    # stamped 5 s ahead: refused
    assert r.spin(1.0, lambda: wd.refused == refused + 1) and not wd.live
    assert r.spin(5.0, lambda: (send(), wd.live)[1]), 'not re-armed by enable'


def test_a_sample_stamped_in_the_far_future_does_not_stop_the_servo_loop(rig, node):
    """A loop that answers each encoder sample refuses samples at or before the last it
    answered: one sample stamped 11 days ahead (tools/fuzz_inputs.py sent such) would make
    it refuse every real sample after. It is refused itself (LabNode.stamp_plausible)."""
    from esd_robot.nodes.servo_drive import ServoDrive
    from esd_robot.joints import motor_names
    r = rig(ServoDrive)
    names = motor_names('lifter')
    answers = []
    node.create_subscription(JointState, '/lifter/actuators/servo_jp',
                             lambda m: answers.append(m.header.stamp.sec), qos.STREAM)
    pub = node.create_publisher(JointState, '/lifter/actuators/measured_js', qos.STREAM)

    def sample(ahead_s=0.0):
        m = JointState(name=names, position=[0.0] * len(names))
        t = r.dev.now_ns() + int(ahead_s * 1e9)
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(t, 1_000_000_000)
        pub.publish(m)
    assert r.spin(5.0, lambda: (sample(), r.spin(0.005), bool(answers))[2]), 'no answer'
    sample(ahead_s=1e6)
    r.spin(0.05)
    assert max(answers) < r.dev.now_ns() // 1_000_000_000 + 10, 'the future sample answered'
    n = len(answers)
    for _ in range(10):
        sample()
        r.spin(0.005)
    assert len(answers) >= n + 5, 'the loop stopped answering after a future sample'


def _hardware_reporter(node, device: str):
    """report(state, t_ns): publish ``device``'s operating_state as the hardware would,
    stamped ``t_ns``."""
    from lab_robots_msgs.msg import OperatingState
    pub = node.create_publisher(OperatingState, f'/{device}/operating_state', qos.STATE)

    def report(state: str, t_ns: int) -> None:
        m = OperatingState(state=state, is_homed=True, is_busy=state == 'ENABLED')
        m.header.stamp = stamp_from_ns(t_ns)
        pub.publish(m)
    return report


def test_after_a_gap_in_its_cycles_the_servo_drive_waits_for_the_hardware_to_report(
        rig, node):
    """A drive whose process hung (no bus cycle for longer than RESYNC_GAP_S) does not know
    whether the hardware quick-stopped meanwhile: the state message may have been lost while
    the process was stopped (a CI run: the drive took the quick-stopped arm's standstill
    for a following error and FAULTed for good). It is PAUSED until the hardware reports,
    in a message stamped after the gap; a state from before the gap does not count."""
    from esd_robot.nodes.servo_drive import ServoDrive
    from esd_robot.joints import motor_names
    from nodekit.safety.follower import RESYNC_GAP_S
    r = rig(ServoDrive)
    names = motor_names('lifter')
    answers = []
    node.create_subscription(JointState, '/lifter/actuators/servo_jp',
                             lambda m: answers.append(m), qos.STREAM)
    pub = node.create_publisher(JointState, '/lifter/actuators/measured_js', qos.STREAM)
    report = _hardware_reporter(node, 'mock_arm')


    def sample(t_ns):
        m = JointState(name=names, position=[0.0] * len(names))
        m.header.stamp = stamp_from_ns(t_ns)
        pub.publish(m)
    t0 = r.dev.now_ns()
    report('ENABLED', t0)
    assert r.spin(5.0, lambda: 'mock_arm' in r.dev.follower.heard)
    assert r.spin(5.0, lambda: (sample(r.dev.now_ns()), r.spin(0.005), bool(answers))[2])
    assert r.dev.device_state.state == 'ENABLED'
    t_gap = r.dev.now_ns() + int((RESYNC_GAP_S + 0.2) * 1e9)    # the next cycle, after a hang
    sample(t_gap)
    assert r.spin(2.0, lambda: r.dev.device_state.state == 'PAUSED'), 'not paused by the gap'
    assert 'mock_arm UNKNOWN' in r.dev.device_state.reason
    report('ENABLED', t0)                                   # from before the gap
    r.spin(0.3)
    assert r.dev.device_state.state == 'PAUSED', 'resumed on a state from before the gap'
    report('FAULT', t_gap + 1_000_000)
    assert r.spin(2.0, lambda: 'mock_arm FAULT' in r.dev.device_state.reason)
    assert r.dev.device_state.state == 'PAUSED'
    report('ENABLED', t_gap + 2_000_000)
    assert r.spin(2.0, lambda: r.dev.device_state.state == 'ENABLED'), 'did not resume'


@pytest.mark.parametrize('kind', ['esd', 'urchin'])
def test_a_loop_whose_hardware_went_silent_pauses_until_the_hardware_reports(rig, node, kind):
    """The hardware froze (its process stopped, its bus cut): no sample comes, so the loop
    clocked by its samples does not run to notice anything, and what feeds it (teleop, gait)
    would run the setpoints on without the robot (the arm jumped after the thaw). The input's
    watchdog PAUSEs the loop after its timeout, until the hardware reports a state stamped
    after the silence began."""
    if kind == 'esd':
        from esd_robot.nodes.servo_drive import ServoDrive as Loop
        from esd_robot.joints import motor_names
        names, topic, device = motor_names('lifter'), '/lifter/actuators/measured_js', 'mock_arm'
        timeout = Loop.PARAMS['encoder_timeout_s'].default
    else:
        from urchin_robot.nodes.controller import Controller as Loop
        from urchin_robot.parameters import JOINTS as names
        topic, device = '/measured_js', 'mock_urchin'
        timeout = Loop.PARAMS['measured_timeout_s'].default
    r = rig(Loop)
    pub = node.create_publisher(JointState, topic, qos.STREAM)
    report = _hardware_reporter(node, device)


    def sample():
        m = JointState(name=list(names), position=[0.0] * len(names),
                       velocity=[0.0] * len(names))
        m.header.stamp = stamp_from_ns(r.dev.now_ns())
        pub.publish(m)
    report('ENABLED', r.dev.now_ns())
    assert r.spin(5.0, lambda: device in r.dev.follower.heard)
    for _ in range(int(2 * timeout / 0.01)):              # samples: it stays ENABLED
        sample()
        r.spin(0.01)
    assert r.dev.device_state.state == 'ENABLED', r.dev.device_state.reason
    silent_ns = r.dev.now_ns()
    assert r.spin(2.0, lambda: r.dev.device_state.state == 'PAUSED'), 'not paused by silence'
    assert f'{device} UNKNOWN' in r.dev.device_state.reason
    assert (r.dev.now_ns() - silent_ns) * 1e-9 < timeout + 0.2
    report('ENABLED', silent_ns - 1_000_000)               # from before: does not count
    r.spin(0.3)
    assert r.dev.device_state.state == 'PAUSED'
    report('FAULT', r.dev.now_ns())                         # it thawed and quick-stopped
    assert r.spin(2.0, lambda: f'{device} FAULT' in r.dev.device_state.reason)
    report('ENABLED', r.dev.now_ns())                       # enabled again: resumes
    assert r.spin(2.0, lambda: r.dev.device_state.state == 'ENABLED'), 'did not resume'


DEVICES = ['esd_robot.nodes.mock_arm:MockArm', 'esd_robot.nodes.servo_drive:ServoDrive',
           'console.nodes.master_console:MasterConsole',
           'esd_robot.nodes.feedback_controller:FeedbackController',
           'delta_robot.nodes.mock_delta:MockDelta', 'delta_robot.nodes.servo_drive:ServoDrive',
           'urchin_robot.nodes.mock_urchin:MockUrchin',
           'urchin_robot.nodes.controller:Controller']


@pytest.mark.parametrize('device', DEVICES, ids=[d.split(':')[1] + '@' + d.split('.')[0]
                                                 for d in DEVICES])
def test_every_device_obeys_standard_tools_and_another_vendor(rig, node, device):
    """A state command written with the ROS default QoS (reliable, volatile, depth 10: what
    ``ros2 topic pub`` and a plain rclpy publisher use) and one from Eclipse Cyclone DDS (a
    foreign participant, nodekit.foreign_peer) are both obeyed: the devices read commands
    volatile (nodekit.qos.COMMAND)."""
    import importlib
    import json
    import os
    import subprocess
    import sys

    from lab_robots_msgs.msg import StringStamped

    from nodekit.testing import REPO, saying
    module, cls = device.split(':')
    r = rig(getattr(importlib.import_module(module), cls))
    fqn = r.dev.get_fully_qualified_name()
    plain = node.create_publisher(StringStamped, f'{fqn}/state_command', 10)
    assert r.spin(5.0, saying(lambda: plain.publish(StringStamped(string='disable')),
                              lambda: r.dev.device_state.state == 'DISABLED')), \
        'a default-QoS disable was not obeyed'
    peer = subprocess.Popen(
        [sys.executable, '-m', 'nodekit.foreign_peer', '--domain', os.environ['ROS_DOMAIN_ID'],
         '--peer', '127.0.0.1', '--interface', 'lo', '--seconds', '20', '--command', fqn,
         'enable', '--watch', fqn, '--until-state', 'ENABLED'], cwd=str(REPO),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        obeyed = r.spin(25.0, lambda: r.dev.device_state.state == 'ENABLED' and
                        peer.poll() is not None)
        out = peer.communicate(timeout=30)[0]
    finally:
        if peer.poll() is None:
            peer.kill()
    assert obeyed, f'a Cyclone DDS enable was not obeyed\n{out}'
    assert json.loads(out.strip().splitlines()[-1])['states'][-1] == 'ENABLED', out


MOCKS = ['esd_robot.nodes.mock_arm:MockArm', 'delta_robot.nodes.mock_delta:MockDelta',
         'urchin_robot.nodes.mock_urchin:MockUrchin']


@pytest.mark.parametrize('device', MOCKS, ids=[d.split(':')[1] for d in MOCKS])
def test_a_mock_reports_its_state_before_a_doubting_drive_would_see_it_quick_stop(
        rig, node, device):
    """A drive in doubt (its cycles stopped for RESYNC_GAP_S, or its hardware input went
    silent) is PAUSED until the device reports a state stamped after the doubt began; paused,
    it sends no command, so the device holds and reports no change: only its heartbeat can
    end the doubt, and it must come before the device quick-stops (with a 1 s heartbeat the
    urchin's start in CI went PAUSED, then FAULT 0.5 s later)."""
    import importlib

    from nodekit.node import stamp_ns
    from nodekit.safety.follower import RESYNC_GAP_S
    module, cls = device.split(':')
    r = rig(getattr(importlib.import_module(module), cls))
    n0 = len(r.messages)
    r.spin(1.5)
    stamps = sorted(stamp_ns(m.header.stamp) for m in r.messages[n0:])
    assert len(stamps) >= 2, f'{len(stamps)} state reports in 1.5 s'
    worst_s = max(np.diff(stamps)) * 1e-9
    held_s = r.dev.p.command_timeout_s + r.dev.p.quick_stop_s  # last command -> quick stop
    assert RESYNC_GAP_S + worst_s < held_s, (
        f'{cls}: reports {worst_s:.3f} s apart; a doubt of {RESYNC_GAP_S} s ends after the '
        f'quick stop at {held_s} s')
