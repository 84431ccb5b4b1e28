"""Nodes as real processes over DDS: custom messages, parameter errors, clean shutdown."""
import signal

import pytest
from lab_robots_msgs.msg import OperatingState, StringStamped
from sensor_msgs.msg import JointState

from nodekit import qos
from nodekit.testing import saying, spawn, spin_until, stop


def test_custom_messages_between_processes(node, tmp_path):
    """demo_device (own process) and this test's node exchange lab_robots_msgs over DDS."""
    dev = spawn('nodekit.demo.device', '-r', '__ns:=/t1', '-p', 'rate_hz:=200.0')
    try:
        states = []
        js = []
        node.create_subscription(OperatingState, '/t1/demo_device/operating_state',
                                 lambda m: states.append(m), qos.STATE)
        node.create_subscription(JointState, '/t1/measured_js', lambda m: js.append(m),
                                 qos.STREAM)
        assert spin_until(node, lambda: states and js, 20.0), 'no data from demo_device'
        assert states[-1].state == OperatingState.DISABLED
        cmd_pub = node.create_publisher(StringStamped, '/t1/demo_device/state_command', qos.STATE)
        servo = node.create_publisher(JointState, '/t1/servo_jp', qos.STREAM)
        def said(word, state):
            return saying(lambda: cmd_pub.publish(StringStamped(string=word)),
                          lambda: states[-1].state == state)
        assert spin_until(node, said('enable', OperatingState.ENABLED), 10.0)
        assert states[-1].reason == 'commanded enable'
        assert states[-1].header.stamp.sec > 0

        def moved():
            servo.publish(JointState(name=['joint'], position=[0.8]))
            return js and abs(js[-1].position[0] - 0.8) < 0.01
        assert spin_until(node, moved, 10.0), 'device did not follow servo_jp'
        assert spin_until(node, said('pause', OperatingState.PAUSED), 10.0)
    finally:
        rc, out, err = stop(dev)
    assert rc == 0, err


def _bad_yaml(tmp_path, body):
    f = tmp_path / 'bad.yaml'
    f.write_text('/**:\n  ros__parameters:\n' + body)
    return str(f)


@pytest.mark.parametrize('body, expect', [
    ('    rate_hz: 5000.0\n', ["'rate_hz'", '5000.0', 'in [1.0, 1000.0]']),
    ('    rate_hz: 100\n', ["'rate_hz'", '100', 'double']),
    ('    noise_rad: -1.0\n', ["'noise_rad'", '-1.0', 'in [0.0, 0.1]']),
])
def test_bad_parameter_in_yaml_exits_nonzero(tmp_path, body, expect):
    proc = spawn('nodekit.demo.device', '--params-file', _bad_yaml(tmp_path, body))
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 2
    for word in expect:
        assert word in err, err
    assert 'Traceback' not in err


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_clean_shutdown_on_signal(node, sig):
    dev = spawn('nodekit.demo.device', '-r', '__ns:=/t2')
    got = []
    node.create_subscription(JointState, '/t2/measured_js', lambda m: got.append(m), qos.STREAM)
    assert spin_until(node, lambda: got, 20.0)
    rc, out, err = stop(dev, sig)
    assert rc == 0, err
    assert 'Traceback' not in err and 'Traceback' not in out
