"""The Foxglove bridge (nodekit.foxglove_bridge) against clients it did not expect: a real
bridge process serving a small graph (the demo device and this test's node), driven by a
real WebSocket client of the protocol (nodekit.foxglove_client).

What Lichtblick's Teleop panel sends (a schema name and no schema), unknown and mismatched
types, malformed messages and frames, a fuzzed stream of requests: each is answered with a
status and the bridge stays up and serving. A second client gets the latched topics, the
first parameter request is answered in full, a set is refused with a reason, a client's
publishers go with it, and the graph's clock is sent as the ``time`` capability."""
import json
import struct
import time

import pytest
from websockets.exceptions import ConnectionClosed

from nodekit.testing import free_port, spawn, spin_until, stop

NS = '/fx'


def _client(port, timeout=30.0):
    from nodekit.foxglove_client import FoxgloveClient
    t_end = time.monotonic() + timeout
    while True:
        try:
            return FoxgloveClient(f'ws://127.0.0.1:{port}')
        except OSError:
            if time.monotonic() > t_end:
                raise
            time.sleep(0.3)


def _until(pred, timeout=10.0):
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if pred():
            return True
        time.sleep(0.05)
    return False


@pytest.fixture
def bridge(ros, node):
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage

    from nodekit import qos
    port = free_port()
    dev = spawn('nodekit.demo.device', '-r', f'__ns:={NS}', '-r', '__node:=device')
    br = spawn('nodekit.foxglove_bridge', '-r', f'__ns:={NS}', '-p', f'port:={port}',
               '-p', f"client_publish_topics:=['{NS}/cmd_vel','{NS}/servo_jp','{NS}/free']",
               '-p', 'discovery_period_s:=0.5')
    static = node.create_publisher(TFMessage, '/tf_static', qos.latched(1))
    ts = TransformStamped(child_frame_id='fx_child')
    ts.header.frame_id = 'world'
    ts.transform.rotation.w = 1.0
    static.publish(TFMessage(transforms=[ts]))
    try:
        yield port, br
    finally:
        alive = br.poll() is None
        rc, out, err = stop(br)
        stop(dev)
        node.destroy_publisher(static)
        assert alive, f'the bridge died (exit {br.returncode})\n{err[-3000:]}'


def _errors(client):
    with client.lock:
        return [s['message'] for s in client.statuses if s['level'] == 2]


def test_what_a_teleop_panel_and_bad_clients_send_is_answered_and_the_bridge_stays(bridge,
                                                                                  node):
    from geometry_msgs.msg import Twist
    from rclpy.serialization import serialize_message
    port, br = bridge
    heard = []
    node.create_subscription(Twist, f'{NS}/cmd_vel', lambda m: heard.append(m.linear.x), 10)
    c = _client(port)
    try:
        assert c.wait_channel(f'{NS}/measured_js', 20.0), 'the graph is not served'
        # Lichtblick's Teleop panel: the short type name, no schema (it took the bridge down)
        teleop = c.advertise(f'{NS}/cmd_vel', 'geometry_msgs/Twist')
        good = serialize_message(_twist(0.25))
        assert spin_until(node, lambda: (c.publish(teleop, good), 0.25 in heard)[1], 10.0), \
            'the teleop panel\'s message did not reach the graph'
        # a malformed message: dropped, said
        c.publish(teleop, b'\x00\x01\x00\x00\x07')
        assert _until(lambda: any('not a valid Twist' in m for m in _errors(c))), _errors(c)
        # an unknown type, a type the graph does not carry there, a schema name that is none
        c.advertise(f'{NS}/free', 'nope_msgs/Foo')
        c.advertise(f'{NS}/servo_jp', 'std_msgs/msg/String')
        c.advertise(f'{NS}/cmd_vel', '../../etc')
        assert _until(lambda: len([m for m in _errors(c) if 'refused' in m]) >= 3), _errors(c)
        text = ' | '.join(_errors(c))
        assert 'no message type nope_msgs/msg/Foo' in text, text
        assert 'the graph carries sensor_msgs/msg/JointState there' in text, text
        assert 'is not a ROS message type' in text, text
        # frames that are no request at all, and a fuzzed stream of them: the SDK may drop
        # a client that breaks the protocol (then the next frames go on a new connection);
        # the bridge must stay up
        dropped = 0
        for frame in _fuzz_frames(300):
            try:
                c.send_raw(frame)
            except (OSError, ConnectionClosed):
                dropped += 1
                c.close()
                c = _client(port)
        time.sleep(1.0)
        assert br.poll() is None, 'the bridge died'
        print(f'{dropped} connections dropped by the server during the fuzz')
    finally:
        c.close()
    c2 = _client(port)               # still serving
    try:
        assert c2.wait_channel(f'{NS}/measured_js', 10.0)
    finally:
        c2.close()


def _twist(x):
    from geometry_msgs.msg import Twist
    t = Twist()
    t.linear.x = x
    return t


def _fuzz_frames(n):
    """Text and binary frames drawn by hypothesis (derandomized: the same every run)."""
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st
    scalars = st.one_of(st.none(), st.booleans(), st.integers(-2**40, 2**40),
                        st.floats(allow_nan=True), st.text(max_size=20))
    values = st.recursive(scalars, lambda kids: st.one_of(
        st.lists(kids, max_size=4), st.dictionaries(st.text(max_size=8), kids, max_size=4)),
        max_leaves=10)
    ops = st.sampled_from(['subscribe', 'unsubscribe', 'advertise', 'unadvertise',
                           'getParameters', 'setParameters', 'subscribeParameterUpdates',
                           'unsubscribeParameterUpdates', 'callService', 'fetchAsset',
                           'subscribeConnectionGraph', 'nope'])
    request = st.builds(lambda op, body: json.dumps({'op': op, **body}), ops,
                        st.dictionaries(st.sampled_from(
                            ['id', 'channels', 'channelIds', 'subscriptions', 'parameters',
                             'parameterNames', 'subscriptionIds', 'topic', 'schemaName']),
                            values, max_size=4))
    binary = st.builds(lambda op, rest: struct.pack('<B', op) + rest,
                       st.integers(0, 255), st.binary(max_size=64))
    frames = []

    @settings(max_examples=n, derandomize=True, database=None, deadline=None,
              suppress_health_check=list(HealthCheck))
    @given(st.one_of(request, binary, st.text(max_size=40)))
    def collect(frame):
        frames.append(frame)
    collect()
    return frames


def test_a_second_client_gets_the_latched_topics(bridge):
    port, _ = bridge
    first, second = _client(port), _client(port)
    try:
        ch = first.wait_channel('/tf_static', 20.0)
        assert ch, 'no /tf_static channel'
        sid = first.subscribe(ch['id'])
        assert _until(lambda: first.counts.get(sid, 0) >= 1), 'the first client got nothing'
        assert second.wait_channel('/tf_static', 10.0)
        sid2 = second.subscribe(ch['id'])
        assert _until(lambda: second.counts.get(sid2, 0) >= 1), \
            'a client subscribing while another is did not get /tf_static'
    finally:
        first.close()
        second.close()


def test_parameters_on_the_first_request_and_a_set_refused_with_a_reason(bridge):
    port, _ = bridge
    c = _client(port)
    try:
        assert c.wait_channel(f'{NS}/measured_js', 20.0)
        c.get_parameters()
        assert _until(lambda: c.parameter_answers), 'no answer to getParameters'
        names = {p['name'] for p in c.parameter_answers[0]['parameters']}
        assert f'{NS}/device.rate_hz' in names, sorted(names)[:20]
        c.set_parameters({f'{NS}/device.rate_hz': 5.0})
        assert _until(lambda: any('read-only through the bridge' in s['message']
                                  for s in c.statuses)), c.statuses
        c.subscribe_parameters([f'{NS}/device.rate_hz'])
        assert _until(lambda: any(p['name'] == f'{NS}/device.rate_hz' for a in
                                  c.parameter_answers[1:] for p in a['parameters'])), \
            'a parameter subscription was not served'
    finally:
        c.close()


def test_a_clients_publisher_goes_with_it_and_the_time_is_sent(bridge, node):
    port, _ = bridge
    c = _client(port)
    try:
        assert 'time' in c.server_info.get('capabilities', []) or _until(
            lambda: 'time' in c.server_info.get('capabilities', [])), c.server_info
        assert _until(lambda: len(c.times_ns) > 3), 'no time messages'
        assert abs(c.times_ns[-1] * 1e-9 - time.time()) < 5.0      # a real-time graph: wall
        cid = c.advertise(f'{NS}/cmd_vel', 'geometry_msgs/msg/Twist')
        assert spin_until(node, lambda: node.count_publishers(f'{NS}/cmd_vel') == 1, 10.0)
        c.unadvertise(cid)
        assert spin_until(node, lambda: node.count_publishers(f'{NS}/cmd_vel') == 0, 10.0), \
            'an unadvertised channel kept its publisher'
        c.advertise(f'{NS}/cmd_vel', 'geometry_msgs/msg/Twist')
        assert spin_until(node, lambda: node.count_publishers(f'{NS}/cmd_vel') == 1, 10.0)
    finally:
        c.close()
    assert spin_until(node, lambda: node.count_publishers(f'{NS}/cmd_vel') == 0, 10.0), \
        'a client that left kept its publisher'
