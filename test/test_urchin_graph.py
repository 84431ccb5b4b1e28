"""The urchin graph: bad commands and targets injected into a running graph, the silent
console, invalid gains, and a short walking experiment."""
import json
import math
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose, PoseArray, TwistStamped
from sensor_msgs.msg import JointState

from nodekit import qos
from nodekit.testing import graph_running, spawn, spin_until, stop
from urchin_robot import experiment
from urchin_robot.launch.urchin import graph, parser
from urchin_robot.parameters import JOINTS

NS = '/urchin'
LIMIT = np.tile([5.0, 5.0, 200.0], 12)


@pytest.fixture
def urchin_graph():
    # real time, each node its own process: the test plays the console and injects foot
    # targets mid-chain at its own pace
    with graph_running([n for n in graph(parser().parse_args(['--clock', 'realtime',
                                                              '--no-compose']))
                        if n.name != 'master_console']) as g:
        yield g


def test_bad_commands_and_the_silent_console(urchin_graph, node):
    launcher, lines = urchin_graph
    efforts, setpoints = [], []
    node.create_subscription(JointState, f'{NS}/servo_jf',
                             lambda m: efforts.append(np.array(m.effort)), qos.STREAM)
    node.create_subscription(JointState, f'{NS}/setpoint_js',
                             lambda m: setpoints.append(np.array(m.position)), qos.STREAM)
    diag = {}
    node.create_subscription(DiagnosticArray, '/diagnostics', lambda m: diag.update(
        {s.name: {kv.key: kv.value for kv in s.values} | {'_msg': s.message}
         for s in m.status}), qos.DIAGNOSTICS)
    cmd = node.create_publisher(TwistStamped, f'{NS}/cmd_vel', qos.STREAM)
    targets = node.create_publisher(PoseArray, f'{NS}/foot_targets', qos.STREAM)

    def walk(vx, seconds):
        t_end = time.monotonic() + seconds
        while time.monotonic() < t_end:
            m = TwistStamped()
            m.header.stamp = node.get_clock().now().to_msg()
            m.twist.linear.x = vx
            cmd.publish(m)
            spin_until(node, lambda: False, 0.05)

    walk(0.004, 1.0)
    assert spin_until(node, lambda: len(efforts) > 50, 60.0), 'the controller never commanded'
    walk(0.004, 4.0)
    assert diag.get(f'{NS}/gait: gait', {}).get('_msg') == 'walking'
    walk(float('nan'), 1.0)                                      # rejected
    assert int(diag[f'{NS}/gait: gait']['rejected_commands']) > 0
    # unreachable and NaN foot targets straight into the IK
    bad = PoseArray()
    bad.poses = [Pose() for _ in range(12)]
    for i, p in enumerate(bad.poses):
        p.position.x = (float('nan'), 5.0)[i % 2]
    for _ in range(20):
        bad.header.stamp = node.get_clock().now().to_msg()
        targets.publish(bad)
        spin_until(node, lambda: False, 0.02)
    # silence: the walk stops with every lower spike in stance
    assert spin_until(node, lambda: diag.get(f'{NS}/gait: gait', {}).get('_msg') == 'standing'
                      and diag[f'{NS}/gait: gait'].get('in_stance') == '6', 40.0)
    assert spin_until(node, lambda: int(diag.get(f'{NS}/ik: ik', {}).get('refused_targets', 0))
                      > 0, 5.0)
    u = np.array(efforts)
    assert np.all(np.isfinite(u)) and np.all(np.abs(u) <= LIMIT + 1e-9)
    assert np.all(np.isfinite(np.array(setpoints)))
    assert not [line for line in lines if 'died' in line or 'Traceback' in line]


def test_the_mock_drives_apply_a_command_only_for_its_timeout(node):
    """One torque command, then silence: the upper spikes (off the ground) turn for the
    drives' command timeout (0.02 s of simulated time) and the brakes hold them after, even
    if the mock's next tick comes late. Driven for the old 0.1 s, theta_1 would turn about
    0.5 * (1 N m / 0.2 kg m^2) * 0.1^2 = 0.025 rad."""
    proc = spawn('urchin_robot.nodes.mock_urchin', '-p', 'angle_noise_rad:=0.0',
                 '-p', 'linear_noise_m:=0.0')
    try:
        raw = []
        node.create_subscription(JointState, 'joint_sensors/raw',
                                 lambda m: raw.append(np.array(m.position)), qos.STREAM)
        cmd = node.create_publisher(JointState, 'servo_jf', qos.STREAM)
        assert spin_until(node, lambda: len(raw) > 10 and cmd.get_subscription_count() > 0,
                          30.0)
        tau = np.zeros((12, 3))
        tau[6:, 0] = 1.0                                   # theta_1 of the upper spikes
        msg = JointState(name=JOINTS, effort=tau.ravel().tolist())
        # best effort, and a command that arrives later than the timeout after its stamp
        # is refused (stale): under load one may not be taken; the next one is sent 0.3 s
        # after (the brakes have long held by then)
        for _ in range(5):
            before = raw[-1].copy()
            msg.header.stamp = node.get_clock().now().to_msg()
            cmd.publish(msg)
            spin_until(node, lambda: False, 0.3)
            held = raw[-1].copy()
            turned = (held - before).reshape(12, 3)[6:, 0] * 2 * np.pi / 65536
            if np.any(turned > 0):
                break
        spin_until(node, lambda: False, 0.5)
        assert np.all(turned > 0), 'the command did not drive the joints'
        assert np.all(turned < 0.005), f'driven too long: {turned} rad'
        assert np.array_equal(raw[-1], held), 'the brakes did not hold'
    finally:
        stop(proc)


@pytest.mark.parametrize('param', ['kp:=[10.0,-1.0,10000.0]', 'mode:=fuzzy'])
def test_invalid_gains_stop_the_controller_naming_them(param):
    proc = spawn('urchin_robot.nodes.controller', '-p', param)
    _, err = proc.communicate(timeout=60)            # it exits by itself
    assert proc.returncode == 2 and f"'{param.split(':=')[0]}'" in err


def test_walking_experiment_short_run(tmp_path):
    code = experiment.main(['--walk-s', '10', '--bags', str(tmp_path / 'bags'),
                            '--out', str(tmp_path / 'results')])
    assert code == 0
    data = json.loads((tmp_path / 'results' / 'urchin_tracking.json').read_text())
    for c in ('pid', 'stiffness'):
        joints = data['controllers'][c]
        assert set(joints) == {'theta_1', 'theta_2', 'd_3'}
        assert joints['theta_1']['rms'] < 0.1 and joints['d_3']['rms'] < 0.005   # both track
        assert data['walked_m'][c] > 0.0 and math.isfinite(data['commanded_m'][c])
    y = data['stance_y_deflection_mm']
    assert y['stiffness'] > y['pid']              # more compliant in y
