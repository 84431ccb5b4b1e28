"""Recorder, player, info, recovery and report on real bags of a running graph."""
import signal
import threading
import time
from collections import defaultdict

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rclpy.node import Node
from std_srvs.srv import Trigger

from nodekit.bags import info, recover, report
from nodekit.bags.playback_clock import PlaybackClock
from nodekit.bags.reader import open_bag
from nodekit.launcher import Launcher, NodeSpec
from nodekit.testing import spawn, spin_until, stop

NS = '/bagtest'
TOPICS = {f'{NS}/measured_js', f'{NS}/servo_jp', f'{NS}/device/operating_state',
          f'{NS}/device/state_command'}


def _graph(ns):
    return Launcher([NodeSpec('device', 'nodekit.demo.device', namespace=ns),
                     NodeSpec('monitor', 'nodekit.demo.monitor', namespace=ns)],
                    out=lambda line: None)


def _record(path, regex, *extra):
    return spawn('nodekit.bags.recorder', '-p', f'output:={path}', '-p', f'regex:={regex}',
                 *extra)


def _messages(path):
    """topic -> [raw bytes] in recorded order, and the (t, topic) sequence."""
    per_topic, order = defaultdict(list), []
    with open_bag(path) as r:
        for conn, t, raw in r.messages():
            per_topic[conn.topic].append(bytes(raw))
            order.append((t, conn.topic))
    return per_topic, order


@pytest.fixture(scope='module')
def recorded(tmp_path_factory):
    """A live demo graph recorded for ~5 s by two recorders; one is SIGKILLed at ~4 s."""
    d = tmp_path_factory.mktemp('bags')
    launcher = _graph(NS)
    t = threading.Thread(target=launcher.run)
    t.start()
    full = _record(d / 'full', f'^{NS}/')
    killed = _record(d / 'killed', f'^{NS}/')
    time.sleep(8.0)           # discovery of every topic can take seconds on a loaded machine
    killed.send_signal(signal.SIGKILL)
    t_kill_ns = time.time_ns()
    killed.communicate(timeout=10)
    time.sleep(1.5)
    rc, out, err = stop(full)
    launcher.request_stop()
    t.join(timeout=30)
    assert rc == 0, err
    return {'dir': d, 'full': d / 'full', 'killed': d / 'killed', 't_kill_ns': t_kill_ns}


def test_recorded_bag_opens_with_rosbags(recorded):
    with open_bag(recorded['full']) as r:
        assert {c.topic for c in r.connections} == TOPICS
        n = 0
        for conn, t, raw in r.messages():
            msg = r.deserialize(raw, conn.msgtype)
            n += 1
            if conn.msgtype == 'lab_robots_msgs/msg/OperatingState':
                assert msg.state in ('DISABLED', 'ENABLED')
        assert n == r.message_count and n > 300
        qos = {c.topic: c.ext.offered_qos_profiles for c in r.connections}
        assert qos[f'{NS}/device/operating_state'][0].durability.name == 'TRANSIENT_LOCAL'
        assert qos[f'{NS}/measured_js'][0].reliability.name == 'BEST_EFFORT'


def test_recorded_bag_decodes_with_mcap_ros2(recorded):
    (mcap_file,) = recorded['full'].glob('*.mcap')
    types = set()
    with mcap_file.open('rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert all(ch.message_encoding == 'cdr' for ch in summary.channels.values())
        assert all(s.encoding == 'ros2msg' for s in summary.schemas.values())
        assert {c.compression for c in summary.chunk_indexes} == {'zstd'}
        n = 0
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            types.add(schema.name)
            n += 1
            if schema.name == 'lab_robots_msgs/msg/StringStamped':
                assert decoded.string == 'enable'
    assert {'lab_robots_msgs/msg/OperatingState', 'lab_robots_msgs/msg/StringStamped',
            'sensor_msgs/msg/JointState'} <= types
    assert n == sum(summary.statistics.channel_message_counts.values())


def test_sigkill_loses_at_most_the_last_second(recorded):
    killed = recorded['killed']
    assert not (killed / 'metadata.yaml').exists()
    with pytest.raises(FileNotFoundError, match='bag_recover'):
        open_bag(killed)
    target, n = recover.recover(killed)
    assert n > 0
    got, _ = _messages(target)
    ref = defaultdict(list)
    with open_bag(recorded['full']) as r:
        for conn, t, raw in r.messages():
            if t < recorded['t_kill_ns'] - 1_000_000_000:
                ref[conn.topic].append(bytes(raw))
    checked = {}
    for topic, msgs in ref.items():
        have = set(got[topic])
        # from the first message the killed recorder got on this topic (it may have
        # discovered the topic later than the reference recorder) up to kill - 1 s
        first = next((i for i, m in enumerate(msgs) if m in have), None)
        if first is None:
            continue          # subscribed only in the last second: nothing to check
        missing = [m for m in msgs[first:] if m not in have]
        assert not missing, (f'{topic}: {len(missing)} of {len(msgs) - first} messages older '
                             'than 1 s lost')
        checked[topic] = len(msgs) - first
    assert checked.get(f'{NS}/measured_js', 0) > 100, checked   # the 100 Hz stream, seconds of it


def test_info_reports_topics_counts_and_rates(recorded):
    s = info.summary(recorded['full'])
    assert set(s['topics']) == TOPICS
    js = s['topics'][f'{NS}/measured_js']
    assert js['type'] == 'sensor_msgs/msg/JointState'
    assert 80.0 < js['rate_hz'] < 110.0         # demo_device publishes at 100 Hz
    text = info.format_summary(s)
    assert f"Count: {js['count']}" in text and 'Storage id:        mcap' in text


def test_replay_then_record_gives_the_same_messages(recorded, tmp_path):
    again = tmp_path / 'again'
    rec = _record(again, f'^{NS}/')
    # reliable override: best-effort streams may drop a sample under load, which would make
    # "the same messages" a property of the machine's load rather than of the player
    player = spawn('nodekit.bags.player', '-p', f'bag:={recorded["full"]}', '-p', 'delay_s:=2.0',
                   '-p', 'reliable:=true')
    out, err = player.communicate(timeout=60)
    assert player.returncode == 0, err
    time.sleep(0.5)
    rc, _, err = stop(rec)
    assert rc == 0, err
    orig, orig_order = _messages(recorded['full'])
    back, back_order = _messages(again)
    for topic in TOPICS:
        a, b = orig[topic], back[topic]
        first = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), None)
        assert len(a) == len(b) and first is None, (
            f'{topic}: replay differs: {len(a)} recorded, {len(b)} replayed, '
            f'first difference at {first}')
    # and with the recorded timing: each stream spans what it spanned when recorded (the
    # order across topics is not compared: the recorder stamps each topic when its own
    # callback runs, and latched topics deliver their history at discovery)
    for topic in (f'{NS}/measured_js', f'{NS}/servo_jp'):
        span_o = _span(orig_order, topic)
        span_b = _span(back_order, topic)
        assert abs(span_b - span_o) < 0.05 + 0.01 * span_o, (topic, span_o, span_b)


def _span(order, topic):
    ts = [t for t, tp in order if tp == topic]
    return (max(ts) - min(ts)) / 1e9


def test_player_pause_step_resume(recorded, node: Node):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    got = []
    # a queue deep enough to keep every stepped message (STREAM keeps only the latest)
    node.create_subscription(JointState, f'{NS}/measured_js', lambda m: got.append(m),
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT))
    player = spawn('nodekit.bags.player', '-p', f'bag:={recorded["full"]}',
                   '-p', 'start_paused:=true', '-p', 'delay_s:=0.5',
                   '-p', f'topics:=[{NS}/measured_js]', '-r', '__node:=stepper')
    try:
        clients = {n: node.create_client(Trigger, f'/stepper/{n}')
                   for n in ('play_next', 'resume', 'pause')}
        assert spin_until(node, lambda: clients['play_next'].service_is_ready(), 20.0)
        time.sleep(1.0)
        assert got == []                                  # paused: nothing published
        for _ in range(3):
            fut = clients['play_next'].call_async(Trigger.Request())
            assert spin_until(node, fut.done, 10.0) and fut.result().success
        assert spin_until(node, lambda: len(got) == 3, 5.0)
        fut = clients['resume'].call_async(Trigger.Request())
        assert spin_until(node, fut.done, 10.0) and fut.result().success
        assert spin_until(node, lambda: len(got) > 50, 10.0)
    finally:
        stop(player)


def test_playback_clock_rate_pause_and_no_drift():
    now = [100.0]
    c = PlaybackClock(start_bag_ns=0, rate=2.0, now=lambda: now[0])
    assert c.deadline(1_000_000_000) == pytest.approx(100.5)
    now[0] = 100.25
    assert c.bag_now() == 500_000_000
    c.pause()
    now[0] = 200.0
    assert c.bag_now() == 500_000_000
    c.resume()
    assert c.deadline(1_000_000_000) == pytest.approx(200.25)
    c.set_rate(0.5)
    assert c.deadline(1_000_000_000) == pytest.approx(201.0)
    # one hour of 500 Hz messages: the deadline of the last is exact (no accumulation)
    c2 = PlaybackClock(0, 1.0, now=lambda: 0.0)
    assert c2.deadline(3600 * 10**9) == 3600.0
    with pytest.raises(ValueError):
        c.set_rate(0.0)


def test_report_from_bag(recorded, tmp_path):
    import matplotlib
    matplotlib.use('Agg')
    from nodekit.demo import experiment
    experiment.COMMAND, experiment.FEEDBACK = f'{NS}/servo_jp', f'{NS}/measured_js'
    rep = experiment.report([recorded['full']])
    paths = report.write(rep, tmp_path)
    assert {p.suffix for p in paths} == {'.json', '.md', '.png'}
    err = rep.data['error_rad']
    assert 0.0 < err['mean_abs'] <= err['max'] < 0.5
    assert rep.data['samples'] > 100


def test_the_in_process_recorders_cdr_is_exact_for_every_kind_of_field():
    """nodekit.bags.types.CdrSerializer reads an rclpy message's values by a plan per type:
    nested messages, sequences of them, arrays of numbers by their buffer, bytes, chars,
    strings and empty messages each come out as the bytes the type store writes for the same
    values, which rclpy reads back as the message it was."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import Point
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import Image, JointState, Joy
    from std_msgs.msg import ByteMultiArray, Char, ColorRGBA, Empty
    from visualization_msgs.msg import Marker, MarkerArray

    from nodekit.bags.types import CdrSerializer, ros_type_of
    ser = CdrSerializer()
    marker = Marker(ns='m', points=[Point(x=1.0, y=-2.5), Point(z=3.0)],
                    colors=[ColorRGBA(r=0.5, a=1.0)], text='tip')
    msgs = [Empty(), Char(data=65), ByteMultiArray(data=[b'\x01', b'\xff']),
            Joy(axes=[0.25, -1.0], buttons=[1, 0, 7]),
            JointState(name=['a', 'b'], position=[1.0, 2.0], effort=[0.5, 0.5]),
            Image(height=1, width=3, encoding='mono8', step=3, data=[1, 2, 250]),
            DiagnosticArray(status=[DiagnosticStatus(level=b'\x02', name='s',
                                                     values=[KeyValue(key='k', value='v')])]),
            MarkerArray(markers=[marker, Marker(id=2)])]
    for msg in msgs:
        raw = ser(msg)
        assert deserialize_message(raw, type(msg)) == msg, type(msg).__name__
        name = ros_type_of(msg)
        again = ser.store.serialize_cdr(ser.store.deserialize_cdr(raw, name), name)
        assert bytes(again) == raw, type(msg).__name__
