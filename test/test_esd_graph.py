"""The ESD graph under bad input: every motor command stays finite and inside its limits.

The test node plays the console: sane samples, then NaN, infinite and absurd poses,
out-of-range grippers, garbage tracker frames and NaN setpoints injected mid-chain, then
silence. It records every `servo_jp` the servo drive sends and asserts the bounds, and that
no node of the graph died.
"""
import threading
import time

import numpy as np
import pytest
from geometry_msgs.msg import Pose, PoseArray, PoseStamped
from sensor_msgs.msg import JointState, Joy

from esd_robot.actuation import Transmission
from esd_robot.launch.esd import graph, parser
from nodekit import qos
from nodekit.conversions import joint_state
from nodekit.launcher import Launcher
from nodekit.testing import spin_until

NS = '/esd'


@pytest.fixture(scope='module')
def esd_graph():
    # real time: the test node plays the console and injects at its own pace; each node its
    # own process, so that setpoints can be injected mid-chain (a composed node hears its
    # in-process topics only from inside: nodekit.container)
    nodes = [n for n in graph(parser().parse_args(['--clock', 'realtime', '--no-compose']))
             if n.name != 'master_console']
    lines = []
    launcher = Launcher(nodes, out=lines.append)
    t = threading.Thread(target=launcher.run)
    t.start()
    yield launcher, lines
    launcher.request_stop()
    t.join(timeout=60)


def _pose(x, y, z):
    m = PoseStamped()
    m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z
    m.pose.orientation.w = 1.0
    return m


def test_bad_input_never_reaches_the_motors(esd_graph, node):
    launcher, lines = esd_graph
    cmds = {'lifter': [], 'dissector': []}
    for arm in cmds:
        node.create_subscription(JointState, f'{NS}/{arm}/actuators/servo_jp',
                                 lambda m, a=arm: cmds[a].append(np.array(m.position)),
                                 qos.STREAM)
    pose_pub = {h: node.create_publisher(PoseStamped, f'{NS}/console/{h}/measured_cp',
                                         qos.STREAM) for h in ('left', 'right')}
    grip_pub = {h: node.create_publisher(JointState, f'{NS}/console/{h}/gripper/measured_js',
                                         qos.STREAM) for h in ('left', 'right')}
    present = node.create_publisher(Joy, f'{NS}/console/operator_present', qos.STATE)
    clutch = node.create_publisher(Joy, f'{NS}/console/clutch', qos.STATE)
    markers = node.create_publisher(PoseArray, f'{NS}/lifter/tracker/markers', qos.STREAM)
    setpoint = node.create_publisher(JointState, f'{NS}/lifter/actuators/setpoint_js',
                                     qos.STREAM)
    present.publish(Joy(buttons=[1]))
    clutch.publish(Joy(buttons=[0]))
    assert spin_until(node, lambda: cmds['lifter'] and cmds['dissector'], 60.0), \
        'the servo drive never commanded the motors'

    bad_poses = [(np.nan, 0.0, 0.0), (np.inf, 0.0, 0.0), (0.0, -np.inf, 0.0),
                 (1e9, 1e9, 1e9), (-0.4, 0.0, 0.0), (0.0, 0.0, 1e3)]      # m
    t_end = time.monotonic() + 8.0
    k = 0
    while time.monotonic() < t_end:
        stamp = node.get_clock().now().to_msg()
        for h in ('left', 'right'):
            x = bad_poses[k % len(bad_poses)] if k % 3 else (0.005 * np.sin(k / 20), 0.0, 0.0)
            m = _pose(*x)
            m.header.stamp = stamp
            pose_pub[h].publish(m)
            grip_pub[h].publish(joint_state(['gripper'], [(-1.0, 0.2, 10.0, np.nan)[k % 4]],
                                            stamp))
        if k % 5 == 0:       # garbage tracker frames: too few markers, NaN, collinear
            arr = PoseArray()
            arr.header.stamp = stamp
            arr.poses = [Pose() for _ in range(k % 4)]
            markers.publish(arr)
            setpoint.publish(joint_state(['insertion', 'bend_x', 'bend_y'],
                                         [np.nan, 1e9, -np.inf], stamp))
        k += 1
        spin_until(node, lambda: False, 0.02)
    spin_until(node, lambda: False, 2.0)      # then silence: the chain must hold

    tr = Transmission()
    lo = np.array([tr.motor_from_insertion(0.0), -tr.motor_from_pair(5.3),
                   -tr.motor_from_pair(5.3)])
    hi = np.array([tr.motor_from_insertion(60.0), tr.motor_from_pair(5.3),
                   tr.motor_from_pair(5.3)])
    for arm, seq in cmds.items():
        a = np.array(seq)
        assert len(a) > 50, f'{arm}: too few commands observed'
        assert np.all(np.isfinite(a)), f'{arm}: a non-finite motor command'
        assert np.all(a[:, :3] >= lo - 1e-9) and np.all(a[:, :3] <= hi + 1e-9), arm
        assert np.all(np.abs(a[:, 3:]) <= 1.1 + 1e-9), arm
        last = a[-20:]
        assert np.ptp(last, axis=0).max() < 1e-6, f'{arm}: motors not held after silence'
    dead = [p.spec.name for p in launcher.procs if p.popen.poll() is not None]
    assert not dead, f'nodes died: {dead}\n' + '\n'.join(lines[-40:])
