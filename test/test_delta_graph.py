"""The Delta graph: bad input injected into a running graph, serial faults, the experiment.

Every valve command stays finite and inside 0-10 V; unreachable and NaN poses are refused and
the last reachable setpoint holds; corrupt frames are counted and dropped; an unplugged port
is retried without a crash; a stuck encoder drives the servo to FAULT.
"""
import json
import os
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from lab_robots_msgs.msg import OperatingState, StringStamped
from sensor_msgs.msg import JointState

from delta_robot import experiment
from delta_robot.kinematics import Q1_LIMITS
from delta_robot.launch.delta import graph, parser
from delta_robot.pose import pose_msg
from delta_robot.trajectories import NOMINAL
from nodekit import qos
from nodekit.launcher import failure_lines
from nodekit.testing import graph_running, saying, spawn, spin_until, stop

NS = '/delta'


def nodes(args, drop=(), params=None):
    """The launch script's graph without the nodes ``drop``, with ``params`` (node name ->
    overrides) on the nodes, composed ones included."""
    out = [n for n in graph(parser().parse_args(args)) if n.name not in drop]
    for n in out:
        for leaf in n.leaves():
            leaf.params.update((params or {}).get(leaf.name, {}))
    return out


class Diagnostics:
    def __init__(self, node):
        self.values = {}
        node.create_subscription(DiagnosticArray, '/diagnostics', self.on, qos.DIAGNOSTICS)

    def on(self, msg):
        for st in msg.status:
            self.values[st.name] = {kv.key: kv.value for kv in st.values} | {'_msg': st.message}

    def get(self, name, key):
        return self.values.get(name, {}).get(key)


@pytest.fixture
def delta_graph():
    """The graph without its trajectory node (the test plays it), frames with faults; one
    graph at a time in the test domain: it is stopped when the test ends. The valve
    controller's communication watchdog is given 0.1 s (default 20 ms): on a VM that cannot
    hold the graph's 250 Hz (bench/bench_delta.py: 180-220 Hz on some days, CPU 97-103 %)
    its relaxations made the arm sag and this test about bad input fail; the watchdog has
    its own tests (test_device_states, test_faults)."""
    with graph_running(nodes(['--mode', 'hold', '--clock', 'realtime'], drop=('trajectory',),
                             params={'mock_delta': {'frame_corrupt_prob': 0.02,
                                                    'frame_truncate_prob': 0.01,
                                                    'command_timeout_s': 0.1}})) as g:
        yield g


def test_bad_poses_and_frames_never_reach_the_valves(delta_graph, node):
    launcher, lines = delta_graph
    valves, setpoints, measured = [], [], []
    node.create_subscription(JointState, f'{NS}/valves/command',
                             lambda m: valves.append(np.array(m.effort)), qos.STREAM)
    node.create_subscription(JointState, f'{NS}/actuators/setpoint_js',
                             lambda m: setpoints.append(np.array(m.position)), qos.STREAM)
    node.create_subscription(JointState, f'{NS}/actuators/measured_js',
                             lambda m: measured.append(np.array(m.position)), qos.STREAM)
    diag = Diagnostics(node)
    pub = node.create_publisher(PoseStamped, f'{NS}/setpoint_cp', qos.STREAM)

    def send(p):
        m = pose_msg(np.asarray(p, float), node.get_clock().now().to_msg())
        if not np.all(np.isfinite(p)):
            m.pose.position.x = float('nan')
        pub.publish(m)

    t_end = time.monotonic() + 60
    while not valves and time.monotonic() < t_end:
        send(NOMINAL)
        spin_until(node, lambda: bool(valves), 0.05)
    assert valves, 'the servo drive never commanded the valves'
    bad = [np.array([0, 0, 500, 0, 0, 0.0]) + d for d in
           ([np.nan, 0, 0, 0, 0, 0], [900, 0, 0, 0, 0, 0], [0, 0, 5000, 0, 0, 0],
            [-900, 0, 0, 0, 0, 0], [0, 0, -700, 0, 0, 0])]
    t_end = time.monotonic() + 6.0
    k = 0
    while time.monotonic() < t_end:
        send(bad[k % len(bad)] if k % 2 else NOMINAL + [20 * np.sin(k / 30), 0, 0, 0, 0, 0])
        spin_until(node, lambda: False, 0.01)
        k += 1
    t_end = time.monotonic() + 4.0
    while time.monotonic() < t_end:          # then sane again: the arm settles and holds
        send(NOMINAL)
        spin_until(node, lambda: False, 0.02)
    spin_until(node, lambda: diag.get(f'{NS}/ik: ik', 'unreachable') not in (None, '0'), 5.0)
    u = np.array(valves)
    assert np.all(np.isfinite(u)) and u.min() >= 0.0 and u.max() <= 10.0
    sp = np.array(setpoints)
    assert np.all(np.isfinite(sp)) and sp.min() >= Q1_LIMITS[0] and sp.max() <= Q1_LIMITS[1]
    q = np.array(measured[-100:])
    assert np.abs(q - setpoints[-1]).max() < 0.05, 'the arm did not hold the reachable setpoint'
    assert int(diag.get(f'{NS}/ik: ik', 'non_finite') or 0) > 0
    assert int(diag.get(f'{NS}/ik: ik', 'unreachable') or 0) + \
        int(diag.get(f'{NS}/ik: ik', 'limits') or 0) > 0
    spin_until(node, lambda: int(diag.get(f'{NS}/encoder_driver: serial', 'corrupt_frames')
                                 or 0) > 0, 5.0)
    assert int(diag.get(f'{NS}/encoder_driver: serial', 'corrupt_frames')) > 0
    assert not [line for line in lines if 'died' in line or 'Traceback' in line]


def test_unplugged_port_is_retried(node, tmp_path):
    link = str(tmp_path / 'converter')
    measured = []
    node.create_subscription(JointState, f'{NS}/actuators/measured_js',
                             lambda m: measured.append(m), qos.STREAM)
    diag = Diagnostics(node)
    drv = spawn('delta_robot.nodes.encoder_driver', '-r', f'__ns:={NS}', '-p', f'port:={link}',
                '-p', 'retry_s:=0.2')
    try:
        assert spin_until(node, lambda: int(diag.get(f'{NS}/encoder_driver: serial',
                                                     'open_errors') or 0) >= 2, 20.0)
        assert drv.poll() is None
        assert diag.get(f'{NS}/encoder_driver: serial', 'connected') == 'False'
        mock = spawn('delta_robot.nodes.mock_delta', '-r', f'__ns:={NS}',
                     '-p', f'serial_link:={link}')
        try:
            n0 = len(measured)
            assert spin_until(node, lambda: diag.get(f'{NS}/encoder_driver: serial',
                                                     'connected') == 'True', 20.0)
            frames0 = int(diag.get(f'{NS}/encoder_driver: serial', 'frames') or 0)
            assert spin_until(node, lambda: int(diag.get(f'{NS}/encoder_driver: serial',
                                                         'frames') or 0) > frames0 + 500, 10.0)
            assert len(measured) > n0
        finally:
            code, _, err = stop(mock)
            assert code == 0, err
        # unplugged while running: reported, retried, no crash
        assert spin_until(node, lambda: diag.get(f'{NS}/encoder_driver: serial',
                                                 'connected') == 'False', 10.0)
        assert drv.poll() is None
    finally:
        code, _, err = stop(drv)
    assert code == 0, err


def test_stuck_encoder_faults_the_servo(node):
    states = []
    node.create_subscription(OperatingState, f'{NS}/servo_drive/operating_state',
                             lambda m: states.append(m), qos.STATE)
    with graph_running(nodes(['--mode', 'tracking', '--trajectories', '1d_x_alpha'],
                             params={'mock_delta': {'stuck_channel': 0},
                                     'trajectory': {'start_s': 1.0, 'move_s': 1.0}})):
        assert spin_until(node, lambda: any(s.state == 'FAULT' for s in states), 60.0), \
            'a stuck encoder did not fault the servo drive'
        assert 'tracking error' in [s for s in states if s.state == 'FAULT'][-1].reason


def test_invalid_gain_stops_the_servo_naming_it():
    proc = spawn('delta_robot.nodes.servo_drive', '-p', 'kp:=-1.0')
    _, err = proc.communicate(timeout=60)            # it exits by itself
    assert proc.returncode == 2 and "'kp'" in err


def test_tracking_experiment_short_run(tmp_path):
    code = experiment.main(['tracking', '--trajectories', '1d_z_gamma', '--periods', '1',
                            '--loads', '0', '--bags', str(tmp_path / 'bags'),
                            '--out', str(tmp_path / 'results')])
    assert code == 0
    data = json.loads((tmp_path / 'results' / 'delta_tracking.json').read_text())
    (row,) = data['trajectories']
    assert row['name'] == '1d_z_gamma' and row['load_kg'] == 0.0
    assert set(row['e_mm']) == {'x', 'y', 'z'} and set(row['e_rad']) == {'alpha', 'beta', 'gamma'}
    # lockstep (the experiment's default): the graph cannot fall behind the simulated
    # robot on a loaded runner, so the seed's bar holds here too (1-D without load: 1.1 mm)
    assert data['runs'][str(tmp_path / 'bags' / 'delta_tracking_0kg')]['clock'] == 'lockstep'
    assert row['l_mm'] < 1.1, row['l_mm']
    assert os.path.exists(tmp_path / 'results' / 'delta_tracking.png')


def test_teleop_from_the_esd_console_moves_the_platform(node):
    """--mode teleop: the ESD master console's scripted left hand drives the platform (its
    setpoints stay reachable, the measured pose moves), and a NaN hand sample is rejected."""
    from delta_robot.pose import pose_from_msg
    setpoints, measured, stamps = [], [], []

    def on_setpoint(m: PoseStamped) -> None:
        setpoints.append(pose_from_msg(m))
        stamps.append(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec)
    node.create_subscription(PoseStamped, f'{NS}/setpoint_cp', on_setpoint, qos.STREAM)
    node.create_subscription(PoseStamped, f'{NS}/measured_cp',
                             lambda m: measured.append(pose_from_msg(m)), qos.STREAM)
    diag = Diagnostics(node)
    hand = node.create_publisher(PoseStamped, f'{NS}/console/left/measured_cp', qos.STREAM)
    # real time: the test injects a NaN hand sample at its own pace (best effort)
    with graph_running(nodes(['--mode', 'teleop', '--clock', 'realtime'])) as (_, lines):
        moved = lambda: setpoints and np.abs(setpoints[-1][:3] - NOMINAL[:3]).max() > 3.0  # noqa
        assert spin_until(node, moved, 60.0), (
            f'the console never moved the platform ({len(setpoints)} setpoints heard)\n'
            + '\n'.join(failure_lines(lines)[:80]))
        bad = PoseStamped()
        bad.pose.position.x = float('nan')
        bad.pose.orientation.w = 1.0

        def rejected():      # keep-last-1 best effort: the console's next sample may replace it
            hand.publish(bad)
            return int(diag.get(f'{NS}/trajectory: teleop', 'rejected_samples') or 0) > 0
        assert spin_until(node, rejected, 10.0), 'a NaN hand sample was not rejected'
        assert diag.get(f'{NS}/ik: ik', 'unreachable') in (None, '0')
        # the drive paused while the hand moves on: the held setpoint follows the measured
        # platform (not the hand), so the resume starts where the platform is
        command = node.create_publisher(StringStamped, f'{NS}/servo_drive/state_command',
                                        qos.STATE)

        def holding():
            return diag.get(f'{NS}/trajectory: teleop', 'holding_measured') == 'True'
        paused = saying(lambda: command.publish(StringStamped(string='pause')), holding)
        assert spin_until(node, paused, 10.0), 'the paused teleop did not hold the measured pose'
        spin_until(node, lambda: False, 1.0)
        gap = np.abs(setpoints[-1][:3] - measured[-1][:3]).max()
        assert gap < 0.5, f'paused: the setpoint is {gap:.2f} mm from the measured platform'
        n = len(setpoints)
        resumed = saying(lambda: command.publish(StringStamped(string='resume')),
                         lambda: not holding())
        assert spin_until(node, resumed, 10.0)
        spin_until(node, lambda: False, 1.0)
        # no jump: the hand's circle moves the setpoint ~0.25 mm per period of the trajectory
        # node's 100 Hz, so a resume that did not re-base would jump by the >= 1 s of hand
        # motion while paused (~25 mm); under load the console's samples come in bursts
        # (1.2-1.6 mm in one period beside two busy loops), and best effort drops some, so
        # the bound is per period between the setpoints heard: 3 mm
        steps = np.abs(np.diff(np.array(setpoints[n - 5:])[:, :3], axis=0)).max(axis=1)
        periods = np.maximum(np.round(np.diff(stamps[n - 5:]) * 100.0), 1.0)
        worst = int(np.argmax(steps / periods))
        assert steps[worst] / periods[worst] < 3.0, (
            f'a setpoint step of {steps[worst]:.2f} mm in {periods[worst]:.0f} period(s) on '
            'resume')
    sp = np.array([s for s in setpoints if s is not None])
    pm = np.array([m for m in measured if m is not None])
    assert np.all(np.isfinite(sp)) and len(pm) > 100
    # the platform moved with it (how well it follows a hand is not measured here: README)
    assert np.abs(pm[-1][:3] - NOMINAL[:3]).max() > 1.0
