"""Seeing the robots: the shape from the kinematics, /tf with the real tf2_msgs, the
Foxglove bridge with a real WebSocket client (nodekit.foxglove_client), the layouts.

The pure tests build each robot's shape at a known configuration, through the messages the
shape node publishes (MarkerArray, TFMessage), check the geometry against the kinematics and
render a PNG. The graph test runs the ESD graph with ``--view``, connects as Foxglove does,
decodes /tf, the markers and a lab_robots_msgs message against the advertised schemas, and
checks that a client may publish only where the bridge allows it.
"""
import json
import time
from pathlib import Path

import numpy as np
import pytest

from nodekit.shape import marker_array, marker_points, render_png, tf_message, tf_tree

REPO = Path(__file__).resolve().parent.parent
MM = 1e-3


def _stamp():
    from builtin_interfaces.msg import Time
    return Time(sec=1, nanosec=0)


def _markers(arr, ns):
    return [m for m in arr.markers if m.ns == ns]


def test_tf2_msgs_is_the_upstream_type_with_its_hash():
    """interfaces/tf2_msgs, built by rosidl here, has the RIHS01 hash of ROS 2 Jazzy's
    tf2_msgs/msg/TFMessage (rosbags' Jazzy store): Foxglove, rosbags and a full ROS 2
    install see the same type."""
    import os
    from rosbags.typesys import Stores, get_typestore
    prefix = Path(os.environ['AMENT_PREFIX_PATH'].split(':')[0])
    desc = json.loads((prefix / 'share/tf2_msgs/msg/TFMessage.json').read_text())
    ours = next(h['hash_string'] for h in desc['type_hashes']
                if h['type_name'] == 'tf2_msgs/msg/TFMessage')
    assert ours == get_typestore(Stores.ROS2_JAZZY).hash_rihs01('tf2_msgs/msg/TFMessage')


def test_esd_shape_tip_is_the_kinematics_tip(tmp_path):
    from esd_robot import kinematics as kin
    from esd_robot import shape
    s, theta, d_ins = 30.0, np.array([0.6, -0.9]), 22.0
    frames = shape.static_frames() + [shape.tip_frame('lifter', theta, d_ins, s)]
    prims = shape.carrier_shape() + shape.arm_shape('lifter', theta, d_ins, np.array([0.3, 0.2]),
                                                    s)
    prims += shape.arm_shape('dissector', np.array([-0.4, 0.2]), 15.0, np.array([0.5]), s)
    arr = marker_array({'measured': prims}, _stamp())
    tree = tf_tree([tf_message(frames, _stamp())])
    tip = marker_points(_markers(arr, 'measured/lifter/tip')[0], tree, 'lifter_base')[0]
    assert np.linalg.norm(tip / MM - kin.tip_position(theta, s, d_ins)) < 0.1   # mm
    # the backbone: length s + insertion, ending at the tip, seen from esd_base
    bb = marker_points(_markers(arr, 'measured/lifter/backbone')[0], tree, 'esd_base') / MM
    assert np.linalg.norm(bb[-1] - (kin.tip_position(theta, s, d_ins) + [6.0, 0, 0])) < 0.1
    assert abs(np.linalg.norm(np.diff(bb, axis=0), axis=1).sum() - (s + d_ins)) < 0.2
    # the measured pose -> configuration -> shape round trip (the shape node's path)
    th2, d2 = shape.configuration_from_tip(kin.tip_position(theta, s, d_ins),
                                           kin.rotation(theta), s)
    assert np.allclose(th2, theta, atol=1e-9) and abs(d2 - d_ins) < 1e-9
    png = tmp_path / 'esd.png'
    render_png(arr, [tf_message(frames, _stamp())], 'esd_base', png, 'ESD')
    assert png.stat().st_size > 10_000


def test_delta_shape_links_have_the_link_length(tmp_path):
    from delta_robot import kinematics as kin
    from delta_robot import shape
    from delta_robot.parameters import default_geometry
    g = default_geometry()
    pose = np.array([30.0, -20.0, 520.0, 0.05, -0.04, 0.1])     # near NOMINAL
    r = kin.ik(g, pose)
    assert r.ok.all()
    q1 = r.q1
    arr = marker_array({'measured': shape.base_shape(g) + shape.moving_shape(g, q1, pose)},
                       _stamp())
    tree = tf_tree([tf_message([shape.platform_frame(pose)], _stamp())])
    links = marker_points(_markers(arr, 'measured/links')[0], tree, 'delta_base') / MM
    lengths = np.linalg.norm(links[1::2] - links[0::2], axis=1)
    assert np.allclose(lengths, g.l2, atol=1e-6)                    # eq. 6
    centre = marker_points(_markers(arr, 'measured/platform/centre')[0], tree,
                           'delta_base')[0] / MM
    assert np.allclose(centre, pose[:3], atol=1e-9)
    png = tmp_path / 'delta.png'
    render_png(arr, [tf_message([shape.platform_frame(pose)], _stamp())], 'delta_base', png,
               'Delta')
    assert png.stat().st_size > 10_000


def test_urchin_shape_feet_at_the_contact_points_and_on_the_ground(tmp_path):
    from urchin_robot import kinematics as kin
    from urchin_robot import shape
    r_s = 0.1
    stand = np.tile([0.10, shape.GROUND_Y, 0.0], (12, 1))       # mock_urchin's start
    q, ok = kin.ik(stand)
    assert ok.all()
    frames = shape.spike_frames(r_s) + [shape.odom_frame(0.2, -0.1, 0.3, r_s)] + \
        shape.foot_frames(q, kin.R_CONTACT, kin.K_PRISM)
    arr = marker_array({'measured': shape.spikes_shape(q, r_s, kin.R_CONTACT, kin.K_PRISM)},
                       _stamp())
    feet_m = _markers(arr, 'measured/feet')[0]
    tree = tf_tree([tf_message(frames, _stamp())])
    feet = marker_points(feet_m, tree, 'odom')
    # the lower feet on the ground plane (z = 0 in odom), and where the foot frames are
    assert np.allclose(feet[:6, 2], 0.0, atol=1e-9)
    for i, name in enumerate(shape.SPIKES):
        R, t = np.eye(3), np.zeros(3)
        f = f'foot_{name}'
        while f != 'odom':
            parent, Rp, tp = tree[f]
            R, t, f = Rp @ R, Rp @ t + tp, parent
        assert np.allclose(t, feet[i], atol=1e-9)
    green = np.array([[c.r, c.g, c.b] for c in feet_m.colors])
    assert np.allclose(green[:6], shape.FOOT_GROUND[:3]) and \
        np.allclose(green[6:], shape.FOOT_AIR[:3])
    png = tmp_path / 'urchin.png'
    render_png(arr, [tf_message(frames, _stamp())], 'odom', png, 'urchin')
    assert png.stat().st_size > 10_000


def test_a_marker_no_longer_drawn_is_deleted_once_then_dropped():
    from visualization_msgs.msg import Marker
    from nodekit.shape import Lines, MarkerCache, Spheres
    seg = Lines('link', 'base', np.zeros((2, 3)), (1, 1, 1, 1), 0.001)
    ball = Spheres('tip', 'base', np.zeros((1, 3)), 0.01, (1, 0, 0, 1))
    cache = MarkerCache()
    arr = cache.update({'measured': [seg, ball], 'setpoint': [seg]}, _stamp())
    first = [(m.ns, m.id, m.action) for m in arr.markers]
    assert len(first) == 3 and all(a == Marker.ADD for _, _, a in first)
    arr = cache.update({'measured': [seg]}, _stamp())        # the tip and the ghost gone
    acts = {(m.ns, m.id): m.action for m in arr.markers}
    assert acts == {('measured/link', 0): Marker.ADD, ('measured/tip', 1): Marker.DELETE,
                    ('setpoint/link', 0): Marker.DELETE}
    arr = cache.update({'measured': [seg]}, _stamp())
    assert [(m.ns, m.action) for m in arr.markers] == [('measured/link', Marker.ADD)]
    arr = cache.update({'measured': [seg], 'setpoint': [seg]}, _stamp())   # back: ADD
    assert sorted((m.ns, m.action) for m in arr.markers) == [
        ('measured/link', Marker.ADD), ('setpoint/link', Marker.ADD)]


def test_layouts_name_topics_of_the_graphs():
    """Every topic a shipped Foxglove layout shows is one its graph publishes."""
    from nodekit.robots import ROBOTS
    from nodekit.topic_table import table
    for robot in ROBOTS:
        layout = json.loads((REPO / 'config' / 'foxglove' / f'{robot}.json').read_text())
        known = set(table(robot).expanded())
        text = json.dumps(layout['configById'])
        topics = {t.split('.')[0] for t in
                  __import__('re').findall(r'"(/[a-z_/]+)(?:\.[^"]*)?"', text)}
        assert topics and topics <= known, (robot, topics - known)



@pytest.fixture
def esd_view(ros):
    from nodekit.robots import ROBOTS
    from nodekit.testing import free_port, graph_running
    port = free_port()
    nodes = ROBOTS['esd'].moving_graph('--view', '--view-port', str(port),
                                       '--view-publish', '/esd/view_test')
    with graph_running(nodes) as (launcher, lines):
        yield port, lines


def test_a_foxglove_client_gets_the_shape_and_decodes_every_channel(esd_view, node):
    from std_msgs.msg import String
    from nodekit.foxglove_client import FoxgloveClient, decode
    from nodekit.testing import spin_until
    port, lines = esd_view
    t_end = time.monotonic() + 60
    client = None
    while client is None and time.monotonic() < t_end:
        try:
            client = FoxgloveClient(f'ws://127.0.0.1:{port}')
        except OSError:
            time.sleep(0.5)
    assert client is not None, 'no bridge: ' + '\n'.join(lines[-20:])
    try:
        want = ['/tf', '/esd/markers', '/esd/mock_arm/operating_state']
        for t in want:
            assert client.wait_channel(t, 30.0), (t, sorted(c['topic'] for c in
                                                            client.channels.values()))
        # every channel of the graph (the bridge looks for new topics every second): once
        # the list has stopped growing for 2 s
        n, since = -1, time.monotonic()
        while time.monotonic() - since < 2.0 and time.monotonic() < t_end:
            with client.lock:
                if len(client.channels) != n:
                    n, since = len(client.channels), time.monotonic()
            time.sleep(0.2)
        with client.lock:
            ids = list(client.channels)
        subs = {cid: client.subscribe(cid) for cid in ids}
        time.sleep(4.0)
        decoded = {}
        with client.lock:
            chans = dict(client.channels)
        for cid, sid in subs.items():
            ch = chans.get(cid)
            for payload in client.payloads(sid)[-1:]:
                decoded[ch['topic']] = decode(payload, ch['schemaName'], ch['schema'])
        print({t: client.counts.get(subs[client.channel(t)['id']], 0) for t in want})
        for t in want:
            assert t in decoded, (t, sorted(decoded))
        # a state the device can be in, decoded from the bridge's CDR (which one is the
        # machine's: a VM too slow for the watched real-time graph quick-stops the drives,
        # as it should; the rates are bench/bench_foxglove_bridge.py's)
        from nodekit.safety.operating_state import STATES
        assert decoded['/esd/mock_arm/operating_state'].state in STATES
        frames = {ts.child_frame_id for ts in decoded['/tf'].transforms}
        assert {'lifter_tip', 'dissector_tip'} <= frames, frames
        # the static frames of every latched publisher (the shape's, the console's): the
        # frame_id of the console's poses is in the tree, under the robot's root
        sid = subs[client.channel('/tf_static')['id']]
        ch = client.channel('/tf_static')
        static = {(ts.header.frame_id, ts.child_frame_id)
                  for p in client.payloads(sid)
                  for ts in decode(p, ch['schemaName'], ch['schema']).transforms}
        assert {('esd_base', 'console_left'), ('esd_base', 'console_right'),
                ('esd_base', 'lifter_base')} <= static, static
        ns = {m.ns for m in decoded['/esd/markers'].markers}
        assert {'measured/lifter/backbone', 'setpoint/lifter/backbone'} <= ns, ns
        # every channel that carried a message decoded (a wrong schema raises above); the
        # graph's 200 Hz chains and 1 Hz states among them (how many in 4 s depends on the
        # machine: bench/bench_foxglove_bridge.py counts them all)
        assert len(decoded) >= 10, sorted(decoded)
        # a client may publish only where the bridge allows it
        heard = []
        node.create_subscription(String, '/esd/view_test', lambda m: heard.append(m.data), 10)
        node.create_subscription(String, '/esd/not_allowed', lambda m: heard.append(m.data), 10)
        ok = client.advertise('/esd/view_test', 'std_msgs/msg/String')
        bad = client.advertise('/esd/not_allowed', 'std_msgs/msg/String')
        cdr = b'\x00\x01\x00\x00' + (6).to_bytes(4, 'little') + b'hello\x00'
        bad_cdr = b'\x00\x01\x00\x00' + (5).to_bytes(4, 'little') + b'evil\x00'
        assert spin_until(node, lambda: (client.publish(ok, cdr), client.publish(bad, bad_cdr),
                                         'hello' in heard)[2], 10.0), 'allowed publish lost'
        spin_until(node, lambda: False, 0.5)
        assert 'evil' not in heard
        assert any('/esd/not_allowed' in s['message'] and s['level'] == 2
                   for s in client.statuses), client.statuses
    finally:
        client.close()


def test_the_shipped_bags_carry_the_shape():
    """Opening a shipped bag in Foxglove shows the robot: /tf, /tf_static and the markers
    are in it, and the markers decode (rosbags, the bag's own schema)."""
    from rosbags.highlevel import AnyReader
    for bag in sorted((REPO / 'bags').glob('esd_circle_*')):
        with AnyReader([bag]) as reader:
            topics = {c.topic: c for c in reader.connections}
            assert {'/tf', '/tf_static', '/esd/markers'} <= set(topics), (bag, sorted(topics))
            conn = topics['/esd/markers']
            for c, _, raw in reader.messages(connections=[conn]):
                msg = reader.deserialize(raw, c.msgtype)
                assert {m.ns for m in msg.markers} >= {'measured/lifter/backbone'}
                break
