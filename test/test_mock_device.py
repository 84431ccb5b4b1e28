"""nodekit.mock_device: every robot's mock obeys one device contract (the conformance test).

Each mock is built in this process and driven by hand, cycle by cycle (``cycle``) and command
by command (its subscription callback), never spun: the device's own clock is the test's.
For each robot:
- disable: the actuators are safe before the next cycle (ESD drives off, Delta every valve
  pair at its mean, urchin brakes on and no effort);
- while disabled, commands are refused;
- enable: nothing moves until a command comes (no jump), and a command stamped before the
  enable is refused;
- the drives hold at the first cycle more than ``command_timeout_s`` after the last command's
  cycle, and the device FAULTs at the first one more than ``command_timeout_s +
  quick_stop_s`` after it.
"""
from __future__ import annotations

import numpy as np
import pytest
from lab_robots_msgs.msg import StringStamped
from sensor_msgs.msg import JointState

from nodekit.container import node_class
from nodekit.node import stamp_from_ns
from nodekit.safety.operating_state import DISABLED, ENABLED, FAULT
from nodekit.safety.watchdog import DriveState


def _stamped(msg, t_ns):
    msg.header.stamp = stamp_from_ns(t_ns)
    return msg


class Arm:
    """The ESD arms; commands to the lifter, whose drives are watched like the dissector's."""

    MODULE, CHANNEL = 'esd_robot.nodes.mock_arm', 'lifter'

    @staticmethod
    def send(node, t_ns, shift):
        names = node.arms['lifter'].names
        q = node.arms['lifter'].motors.phi + shift
        msg = JointState(name=names, position=q.tolist(), velocity=[0.0] * len(names))
        node.on_command('lifter', _stamped(msg, t_ns))
        return np.clip(q, -node.p.motor_limit_rad, node.p.motor_limit_rad)

    @staticmethod
    def driven_by(node, cmd):
        return node.device_state.enabled and np.allclose(node.phi_cmd['lifter'], cmd)

    @staticmethod
    def safe(node, cmd):
        if not node.device_state.enabled:
            return True                     # the drives are off (ArmModel.step, enabled False)
        return not np.allclose(node.phi_cmd['lifter'], cmd) and \
            not np.any(node.omega_cmd['lifter'])


class Delta:
    """The Delta's valve block."""

    MODULE, CHANNEL = 'delta_robot.nodes.mock_delta', 'valves'

    @staticmethod
    def send(node, t_ns, shift):
        from delta_robot.parameters import MUSCLES
        u = np.clip(node.u + shift * np.tile([1.0, -1.0], 6), 0.0, 10.0)
        msg = JointState(name=list(MUSCLES), effort=u.tolist())
        node.on_command(_stamped(msg, t_ns))
        return u

    @staticmethod
    def driven_by(node, cmd):
        return any(np.array_equal(u, cmd) for _, u in node.pending) or \
            np.allclose(node.u, cmd)

    @staticmethod
    def safe(node, cmd):
        return not node.pending and np.allclose(node.u[0::2], node.u[1::2])


class Urchin:
    """The urchin's 36 joint drives."""

    MODULE, CHANNEL = 'urchin_robot.nodes.mock_urchin', 'joints'

    @staticmethod
    def send(node, t_ns, shift):
        from urchin_robot.parameters import JOINTS
        tau = np.full(36, 0.1 * shift)
        msg = JointState(name=list(JOINTS), effort=tau.tolist())
        node.on_command(_stamped(msg, t_ns))
        return tau.reshape(12, 3)

    @staticmethod
    def driven_by(node, cmd):
        return not node.braked and np.allclose(node.tau, cmd)

    @staticmethod
    def safe(node, cmd):
        return node.braked and (node.device_state.enabled or not np.any(node.tau))


ROBOTS = {'esd': Arm, 'delta': Delta, 'urchin': Urchin}


@pytest.fixture(params=sorted(ROBOTS))
def device(request, ros):
    robot = ROBOTS[request.param]
    node = node_class(robot.MODULE)()
    yield robot, node
    node.destroy_node()


def _state(node, command):
    node._on_state_command(StringStamped(string=command))


def test_disable_enable_and_the_drive_watchdog_are_the_same_contract_on_every_robot(device):
    robot, node = device
    p = node.p
    period = int(round(1e9 / p.rate_hz))
    t = node.now_ns() - 10**9 - 2000 * period     # device cycles in the past of the enable
    node.cycle(t)
    cmd = robot.send(node, t, 0.3)
    assert robot.driven_by(node, cmd) and node.drives.live(robot.CHANNEL)
    t += period
    node.cycle(t)

    # disable: safe at once, before the next cycle; commands refused while disabled
    _state(node, 'disable')
    assert node.device_state.state == DISABLED and robot.safe(node, cmd)
    refused = node.drives.refused
    cmd2 = robot.send(node, t, -0.3)
    assert robot.safe(node, cmd2) and not robot.driven_by(node, cmd2)
    t += period
    node.cycle(t)
    assert robot.safe(node, cmd2) and not node.device_state.enabled
    assert node.drives.refused == refused       # not the watchdog's: the drives are off

    # enable: nothing moves by itself; a command stamped before the enable is refused
    _state(node, 'enable')
    assert node.device_state.state == ENABLED
    assert node.drives.state(robot.CHANNEL) == DriveState.IDLE
    t += period
    node.cycle(t)
    assert robot.safe(node, cmd2)
    late = robot.send(node, t, 0.2)               # stamped at a cycle before the enable
    assert not robot.driven_by(node, late) and node.drives.refused == refused + 1

    # the next cycles on the wall clock's side of the enable: commands drive again
    t = node.now_ns()
    node.cycle(t)
    cmd3 = robot.send(node, t, 0.2)
    assert robot.driven_by(node, cmd3) and node.drives.live()
    last = t

    # silence: hold after command_timeout_s, quick stop after command_timeout_s + quick_stop_s
    timeout, quick = int(p.command_timeout_s * 1e9), int(p.quick_stop_s * 1e9)
    held_at = fault_at = None
    while fault_at is None and t < last + timeout + quick + 10 * period:
        t += period
        node.cycle(t)
        if held_at is None and not node.drives.live():
            held_at = t
            assert robot.safe(node, cmd3) and node.device_state.state == ENABLED
        if node.device_state.state == FAULT:
            fault_at = t
    assert held_at is not None and fault_at is not None
    assert held_at - period <= last + timeout < held_at     # the first cycle past the timeout
    assert fault_at - period <= last + timeout + quick < fault_at
    assert robot.safe(node, cmd3)
    assert not robot.driven_by(node, robot.send(node, t, 0.1))     # FAULT: until enable
