"""Parameters act or refuse, through the real parameter service (rcl_interfaces
SetParameters over DDS), for every node of the three robots and the demo.

Each node class runs in this process; a client node calls its ``set_parameters`` service.
A read-only parameter is refused with a reason; a live one is accepted, lands in the node's
values and its ``on_parameters`` hook; an out-of-range value of a live one is refused with
the parameter's name and leaves the old value.
"""
import importlib
import time

import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

NODES = {
    'console.nodes.master_console': 'MasterConsole',
    'esd_robot.nodes.teleop': 'Teleop',
    'esd_robot.nodes.ik': 'Ik',
    'esd_robot.nodes.feedback_controller': 'FeedbackController',
    'esd_robot.nodes.servo_drive': 'ServoDrive',
    'esd_robot.nodes.tracker_driver': 'TrackerDriver',
    'esd_robot.nodes.mock_arm': 'MockArm',
    'delta_robot.nodes.trajectory': 'Trajectory',
    'delta_robot.nodes.ik': 'Ik',
    'delta_robot.nodes.servo_drive': 'ServoDrive',
    'delta_robot.nodes.force_driver': 'ForceDriver',
    'delta_robot.nodes.fk': 'Fk',
    'delta_robot.nodes.mock_delta': 'MockDelta',
    'urchin_robot.nodes.master_console': 'MasterConsole',
    'urchin_robot.nodes.gait': 'Gait',
    'urchin_robot.nodes.ik': 'Ik',
    'urchin_robot.nodes.controller': 'Controller',
    'urchin_robot.nodes.encoder_driver': 'EncoderDriver',
    'urchin_robot.nodes.mock_urchin': 'MockUrchin',
    'nodekit.demo.device': 'DemoDevice',
    'nodekit.demo.monitor': 'DemoMonitor',
}


def _other_value(p):
    """A valid value of ``p`` different from its default."""
    d = p.default
    if p.is_array:
        return [_other_scalar(p, v) for v in d]
    return _other_scalar(p, d)


def _other_scalar(p, v):
    if isinstance(v, bool):
        return not v
    if isinstance(v, str):
        return next(c for c in p.choices if c != v) if p.choices else v + '_x'
    lo, hi = p.range if p.range else (-1e9, 1e9)
    if isinstance(v, int):
        return v + 1 if v + 1 <= hi else v - 1
    new = v * 1.5 if v else hi / 2
    return new if lo <= new <= hi else (v + hi) / 2


def _bad_value(p):
    d = p.default
    lo, hi = p.range
    bad = hi * 2 + 1 if hi > 0 else hi + 1
    bad = type(d[0] if p.is_array else d)(bad)
    return [bad] * len(d) if p.is_array else bad


def _call(client_node, ex, service, name, value):
    cli = client_node.create_client(SetParameters, service)
    assert cli.wait_for_service(timeout_sec=10.0), service
    req = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
    fut = cli.call_async(req)
    t_end = time.monotonic() + 10.0
    while not fut.done() and time.monotonic() < t_end:
        ex.spin_once(timeout_sec=0.01)
    client_node.destroy_client(cli)
    assert fut.done(), f'{service}: no answer'
    return fut.result().results[0]


@pytest.mark.parametrize('module', sorted(NODES))
def test_parameters_act_or_refuse(ros, node, module):
    cls = getattr(importlib.import_module(module), NODES[module])
    dev = cls()
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    ex.add_node(dev)
    hooked = []
    dev.on_parameters = lambda names, f=dev.on_parameters: (hooked.append(names), f(names))
    service = f'{dev.get_fully_qualified_name()}/set_parameters'
    try:
        fixed = [n for n, p in cls.PARAMS.items() if not p.live]
        live = [n for n, p in cls.PARAMS.items() if p.live]
        assert fixed, 'every node has settings fixed at start'
        for name in fixed[:3]:
            r = _call(node, ex, service, name, cls.PARAMS[name].default)
            assert not r.successful and 'read-only' in r.reason and name in r.reason, r.reason
        for name in live:
            p = cls.PARAMS[name]
            value = _other_value(p)
            r = _call(node, ex, service, name, value)
            assert r.successful, f'{name}={value}: {r.reason}'
            got = getattr(dev.p, name.replace('.', '_'))
            assert got == value, (name, got, value)
            assert hooked and name in hooked[-1], f'{name}: on_parameters not called'
            if p.range is not None:
                r = _call(node, ex, service, name, _bad_value(p))
                assert not r.successful and name in r.reason, r.reason
                assert getattr(dev.p, name.replace('.', '_')) == value   # the old value kept
    finally:
        ex.remove_node(dev)
        ex.remove_node(node)
        dev.on_shutdown()
        dev.destroy_node()
