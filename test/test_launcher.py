"""The launcher: prefixes, stop on a required node's death, survival of optional nodes,
discovery closed by default."""
import os
import signal
import threading
import time

import pytest

from nodekit.launcher import Launcher, NodeSpec
from nodekit.transport import THIS_HOST_PROFILE, dds_environment


def _run(launcher):
    result = {}
    t = threading.Thread(target=lambda: result.setdefault('rc', launcher.run()))
    t.start()
    return t, result


def _wait_started(launcher, timeout=20.0):
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if all(p.popen is not None for p in launcher.procs):
            return
        time.sleep(0.05)
    raise AssertionError('graph did not start')


def test_required_node_death_stops_graph():
    lines = []
    nodes = [NodeSpec('dev_a', 'nodekit.demo.device', namespace='/l1'),
             NodeSpec('dev_b', 'nodekit.demo.device', namespace='/l1b')]
    launcher = Launcher(nodes, out=lines.append, grace_s=5.0)
    t, result = _run(launcher)
    _wait_started(launcher)
    time.sleep(3.0)
    os.kill(launcher.procs[0].popen.pid, signal.SIGKILL)
    t.join(timeout=30)
    assert not t.is_alive()
    assert result['rc'] == 1
    assert any('required node dev_a died' in line for line in lines), lines
    assert launcher.procs[1].popen.returncode == 0     # the other one was stopped cleanly


def test_optional_node_death_leaves_graph_running_and_prefixes_output():
    lines = []
    nodes = [NodeSpec('dev', 'nodekit.demo.device', namespace='/l2'),
             NodeSpec('mon', 'nodekit.demo.monitor', namespace='/l2', required=False,
                      params={'device': 'dev'})]
    launcher = Launcher(nodes, out=lines.append, duration_s=12.0)
    t, result = _run(launcher)
    _wait_started(launcher)
    t_end = time.monotonic() + 15
    while time.monotonic() < t_end and not any(l.startswith('[mon] ') and 'ENABLED' in l
                                               for l in lines):
        time.sleep(0.1)
    os.kill(launcher.procs[1].popen.pid, signal.SIGKILL)
    time.sleep(1.0)
    assert launcher.procs[0].popen.poll() is None        # device still runs
    t.join(timeout=40)
    assert result['rc'] == 0
    assert any('mon died' in l and 'not required' in l for l in lines), lines
    assert any(l.startswith('[dev] ') and 'DISABLED -> ENABLED' in l for l in lines), lines


def test_launch_script_demo_runs_and_exits_zero():
    from nodekit.demo.launch import main
    assert main(['--run-s', '3', '--duration', '40']) == 0


def test_experiment_parameter_overrides():
    from nodekit.experiment import set_params
    nodes = [NodeSpec('servo_drive', 'x.nodes.servo_drive', params={'kp': 40.0}),
             NodeSpec('ik', 'x.nodes.ik')]
    set_params(nodes, ['servo_drive.kp=60', 'servo_drive.mode=pid', 'ik.limits=[1, 2.5]'])
    assert nodes[0].params == {'kp': 60, 'mode': 'pid'} and nodes[1].params == {'limits': [1, 2.5]}
    for bad in ('servo_drive.kp', 'nobody.kp=1', 'kp=1'):
        with pytest.raises(ValueError, match='NODE.PARAM=VALUE'):
            set_params(nodes, [bad])


def test_transport_is_this_host_only_unless_asked(monkeypatch):
    closed = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
              'FASTRTPS_DEFAULT_PROFILES_FILE': str(THIS_HOST_PROFILE)}
    assert THIS_HOST_PROFILE.is_file()
    assert dds_environment({}) == closed
    assert dds_environment({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}) == closed
    assert dds_environment({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}) == {}
    assert dds_environment({'ROS_STATIC_PEERS': '192.168.1.7'}) == {}
    assert dds_environment({'FASTDDS_DEFAULT_PROFILES_FILE': '/etc/mine.xml'}) == {}
    assert dds_environment({'FASTRTPS_DEFAULT_PROFILES_FILE': '/etc/mine.xml'}) == {}
    monkeypatch.delenv('ROS_AUTOMATIC_DISCOVERY_RANGE', raising=False)   # a user's shell
    launcher = Launcher([NodeSpec('dev', 'nodekit.demo.device', namespace='/l3')],
                        out=lambda line: None, duration_s=20.0)
    t, result = _run(launcher)
    try:
        _wait_started(launcher)
        env = open(f'/proc/{launcher.procs[0].popen.pid}/environ', 'rb').read().split(b'\0')
        assert b'ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST' in env
        assert f'FASTRTPS_DEFAULT_PROFILES_FILE={THIS_HOST_PROFILE}'.encode() in env
    finally:
        launcher.request_stop()
        t.join(timeout=40)
    assert result['rc'] == 0


def _wait_line(lines, pred, timeout=20.0):
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if any(pred(line) for line in lines):
            return True
        time.sleep(0.05)
    return False


def test_respawn_names_the_signal_and_a_stopped_node_is_reported():
    """A respawning node killed after it ran is restarted respawn_delay_s later, its death
    named with the signal; one dying at its start is not restarted; a SIGSTOPped node is
    reported stopped and running again, and a stopped node does not block the shutdown."""
    lines = []
    nodes = [NodeSpec('dev', 'nodekit.demo.device', namespace='/l3'),
             NodeSpec('mon', 'nodekit.demo.monitor', namespace='/l3', required=False,
                      respawn=True, respawn_delay_s=0.5, params={'device': 'dev'}),
             NodeSpec('broken', 'nodekit.no_such_module', namespace='/l3', required=False,
                      respawn=True)]
    launcher = Launcher(nodes, out=lines.append, duration_s=60.0, grace_s=3.0)
    t, result = _run(launcher)
    _wait_started(launcher)
    mon = launcher.procs[1]
    assert _wait_line(lines, lambda l: 'broken died (exit code 1); not respawned' in l), lines
    time.sleep(max(0.0, 3.2 - (time.monotonic() - mon.started_at)))     # past the min uptime
    first = mon.popen.pid
    os.kill(first, signal.SIGKILL)
    assert _wait_line(lines, lambda l: 'mon died (killed by SIGKILL); respawning in 0.5 s' in l)
    assert _wait_line(lines, lambda l: 'respawned mon' in l), lines
    assert mon.popen.pid != first and mon.popen.poll() is None
    dev = launcher.procs[0]
    os.kill(dev.popen.pid, signal.SIGSTOP)
    assert _wait_line(lines, lambda l: 'dev' in l and 'is stopped' in l, 5.0), lines
    os.kill(dev.popen.pid, signal.SIGCONT)
    assert _wait_line(lines, lambda l: 'dev' in l and 'runs again' in l, 5.0), lines
    os.kill(dev.popen.pid, signal.SIGSTOP)
    t_end = time.monotonic() + 5.0
    while sum('dev (pid' in l and 'is stopped' in l for l in lines) < 2:
        assert time.monotonic() < t_end, lines
        time.sleep(0.05)
    t0 = time.monotonic()
    launcher.request_stop()
    t.join(timeout=30)
    assert not t.is_alive() and result['rc'] == 0
    assert dev.popen.returncode == 0, 'the stopped device was not resumed to end by itself'
    assert time.monotonic() - t0 < 10.0


def test_experiment_overrides_are_checked_against_the_nodes_declarations():
    """A name the node does not declare stops the experiment before it runs (a node ignores
    an undeclared override), naming the near ones, and so does a value the node would
    refuse; an integer for a double is a double."""
    from nodekit.experiment import set_params
    nodes = [NodeSpec('servo_drive', 'delta_robot.nodes.servo_drive')]
    set_params(nodes, ['servo_drive.ki_hold=100', 'servo_drive.use_sim_time=true'])
    assert nodes[0].params == {'ki_hold': 100.0, 'use_sim_time': True}
    assert type(nodes[0].params['ki_hold']) is float
    with pytest.raises(ValueError, match="no parameter 'ki_hld' .*ki_hold"):
        set_params(nodes, ['servo_drive.ki_hld=1'])
    with pytest.raises(ValueError, match="'servo_drive.kp': value -1.0 is not allowed"):
        set_params(nodes, ['servo_drive.kp=-1'])             # the node's own check, before
