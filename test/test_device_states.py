"""CRTK states act on every mock device: ``disable`` turns the actuators off at once (before
the next bus tick), commands are not taken while disabled, ``enable`` re-arms without a
jump. The mock nodes run in this process on their own real-time bus clock; the state
commands and actuator commands reach them over DDS from the test node."""

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

from nodekit import qos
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
    r.spin(0.05)
    assert dev.braked and np.array_equal(dev.plant.q, q)    # re-armed: braked until a command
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
    from esd_robot.nodes.master_console import MasterConsole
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
