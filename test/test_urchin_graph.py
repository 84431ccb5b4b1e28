"""The urchin graph: bad commands and targets injected into a running graph, the silent
console, invalid gains, and a short walking experiment."""
import json
import math
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose, PoseArray, Twist
from sensor_msgs.msg import JointState

from nodekit import qos
from nodekit.testing import graph_running, spawn, spin_until
from urchin_robot import experiment
from urchin_robot.launch.urchin import graph, parser

NS = '/urchin'
LIMIT = np.tile([5.0, 5.0, 200.0], 12)


@pytest.fixture
def urchin_graph():
    with graph_running([n for n in graph(parser().parse_args([]))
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
    cmd = node.create_publisher(Twist, f'{NS}/cmd_vel', qos.STREAM)
    targets = node.create_publisher(PoseArray, f'{NS}/foot_targets', qos.STREAM)

    def walk(vx, seconds):
        t_end = time.monotonic() + seconds
        while time.monotonic() < t_end:
            m = Twist()
            m.linear.x = vx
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
