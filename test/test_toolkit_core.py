"""Pure toolkit pieces: parameter checks, period statistics, composition, filters, tolerances
(the safety layer's in test_safety.py)."""
import math

import numpy as np
import pytest

from nodekit.params import Param, ParameterError
from nodekit.period_stats import PeriodStats


def test_param_range_and_message():
    p = Param(100.0, 'rate', range=(1.0, 1000.0))
    assert p.check('rate_hz', 500.0) == 500.0
    with pytest.raises(ParameterError) as e:
        p.check('rate_hz', 5000.0)
    assert "'rate_hz'" in str(e.value) and '5000.0' in str(e.value)
    assert 'in [1.0, 1000.0]' in str(e.value)
    with pytest.raises(ParameterError):
        p.check('rate_hz', math.nan)


def test_param_arrays_and_choices():
    gains = Param([1.0, 2.0], 'gains', range=(0.0, 10.0), length=2)
    assert gains.check('k', [0.0, 10.0]) == [0.0, 10.0]
    for bad in ([1.0], [1.0, 11.0], [1.0, math.inf]):
        with pytest.raises(ParameterError):
            gains.check('k', bad)
    mode = Param('open_loop', 'mode', choices=('open_loop', 'closed_loop'))
    assert mode.check('mode', 'closed_loop') == 'closed_loop'
    with pytest.raises(ParameterError) as e:
        mode.check('mode', 'feedback')
    assert 'one of open_loop, closed_loop' in str(e.value)


def test_period_stats():
    st = PeriodStats(0.002)
    t = 0.0
    for i in range(1000):
        t += 0.002 if i != 500 else 0.010       # one missed tick
        st.tick(t, 0.003 if i == 10 else 0.0005)
    s = st.summary()
    assert s.count == 1000 and s.late == 1 and s.overruns == 1
    assert s.p50_s == pytest.approx(0.002)
    assert s.max_s == pytest.approx(0.010)


def test_recurring_reports_are_throttled_with_a_count():
    from nodekit.report_throttle import ReportThrottle
    now = [0.0]
    r = ReportThrottle(10.0, clock=lambda: now[0])
    assert r.due('wd') == 0                       # the first one is reported
    for k in range(5):                            # flapping: kept quiet, counted
        now[0] += 0.5
        assert r.due('wd') is None
    assert r.due('other') == 0                    # keys are independent
    now[0] = 10.5
    assert r.due('wd') == 5                       # reported again, with the count
    assert r.due('wd') is None
    assert ReportThrottle.suffix(5) == ' (5 more since the last report)'
    assert ReportThrottle.suffix(0) == ''


class _FakePub:
    """What Composition needs of a DDS publisher: it records what went out on DDS."""

    def __init__(self, topic, profile, msg_type=None):
        self.topic_name, self.qos_profile, self.msg_type, self.handle = (
            topic, profile, msg_type, None)
        self.sent = []

    def publish(self, msg):
        self.sent.append(msg)

    def get_subscription_count(self):
        return 0


class _FakeNode:
    def resolve_topic_name(self, topic):
        return topic


def test_composition_hands_a_latched_message_to_a_later_in_process_subscriber():
    """As transient-local durability does on DDS: a state published while the composed nodes
    were constructed reaches the subscribers routed after it; a stream's old sample does
    not."""
    from nodekit import qos
    from nodekit.container import Composition
    Pub, Node = _FakePub, _FakeNode
    comp = Composition()
    state, stream = comp.publisher(None, Pub('/s', qos.STATE)), comp.publisher(None, Pub('/x',
                                                                                      qos.STREAM))
    state.publish('ENABLED')
    stream.publish(1)
    got = {'/s': [], '/x': []}
    for topic in got:
        comp.subscription(Node(), (None, topic, got[topic].append), {})
    assert comp.finalize() == {'/s': 1, '/x': 1}
    assert got == {'/s': ['ENABLED'], '/x': []}
    state.publish('FAULT')
    stream.publish(2)
    assert got == {'/s': ['ENABLED', 'FAULT'], '/x': [2]}
    assert state._pub.sent == ['ENABLED', 'FAULT'] and stream._pub.sent == []   # DDS: latched only


def test_a_composed_publisher_of_serialized_messages_hands_its_members_messages(ros):
    """A bag player publishes CDR; a composed member gets the message, as DDS would hand it
    (a composed replay crashed the teleop with 'bytes' object has no attribute 'buttons'), and
    a raw (recorder) member gets the exact CDR of the same values."""
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import Joy

    from nodekit import qos
    from nodekit.bags.types import CdrSerializer
    from nodekit.container import Composition

    comp = Composition()
    pub = comp.publisher(None, _FakePub('/c', qos.STATE, Joy))
    got, raw = [], []
    comp.subscription(_FakeNode(), (None, '/c', got.append), {})
    comp.subscription(_FakeNode(), (None, '/c', raw.append), {'raw': True})
    comp.finalize()
    pub.publish(serialize_message(Joy(buttons=[1, 0])))
    assert isinstance(got[0], Joy) and list(got[0].buttons) == [1, 0]
    assert raw == [CdrSerializer()(Joy(buttons=[1, 0]))]


def test_velocity_estimator_filters_skips_old_samples_and_restarts_after_a_gap():
    import numpy as np
    from nodekit.filters import VelocityEstimator
    est = VelocityEstimator(0.5, max_gap_s=0.25)
    assert not est.update(0.0, [0.0, 1.0]).any()              # the first sample: zero
    np.testing.assert_allclose(est.update(0.1, [0.1, 1.0]), [0.5, 0.0])   # half of 1 m/s
    np.testing.assert_allclose(est.update(0.2, [0.2, 1.0]), [0.75, 0.0])
    np.testing.assert_allclose(est.update(0.2, [9.0, 9.0]), [0.75, 0.0])  # not newer: ignored
    assert not est.update(1.0, [5.0, 5.0]).any()              # after a 0.8 s gap: restart
    np.testing.assert_allclose(est.update(1.1, [5.1, 5.0]), [0.5, 0.0])
    est.zero()
    np.testing.assert_allclose(est.update(1.2, [5.2, 5.0]), [0.5, 0.0])
    with pytest.raises(ValueError):
        VelocityEstimator(0.0)


def test_extrapolated_setpoint_goes_forward_at_most_max_s():
    import numpy as np
    from nodekit.filters import extrapolated
    q, v = np.array([1.0]), np.array([2.0])
    np.testing.assert_allclose(extrapolated(q, v, 1_010_000_000, 1_000_000_000, 0.05), [1.02])
    np.testing.assert_allclose(extrapolated(q, v, 2_000_000_000, 1_000_000_000, 0.05), [1.1])
    np.testing.assert_allclose(extrapolated(q, v, 900_000_000, 1_000_000_000, 0.05), [1.0])


def test_pose_to_np_refuses_what_it_cannot_normalise():
    from geometry_msgs.msg import Pose

    from nodekit.conversions import pose_parts, pose_to_np
    ok = Pose()
    ok.orientation.w = 2.0
    p, r = pose_to_np(ok)
    assert abs(r.as_quat()[3] - 1.0) < 1e-12
    for q in ((0.0, 0.0, 0.0, 0.0), (1e308, 1e308, 0.0, 0.0), (float('nan'), 0.0, 0.0, 1.0)):
        bad = Pose()
        bad.orientation.x, bad.orientation.y, bad.orientation.z, bad.orientation.w = q
        assert pose_to_np(bad) is None and pose_parts(bad) is None, q     # found by fuzzing


def test_units_are_drawn_within_their_tolerance_and_fixed_by_the_seed():
    import dataclasses

    from nodekit.tolerance import TRUNCATE, drawn

    @dataclasses.dataclass
    class Part:
        friction: float = 2.0
        gain: float = 1.0
    spread = {'friction': 0.2}
    units = [drawn(Part(), spread, np.random.default_rng([7, i])) for i in range(200)]
    f = np.array([u.friction for u in units])
    assert np.all(np.abs(f / 2.0 - 1.0) <= 0.2 * TRUNCATE + 1e-12)
    assert 0.1 < f.std() / 2.0 < 0.25 and all(u.gain == 1.0 for u in units)
    assert drawn(Part(), spread, np.random.default_rng(3)) == \
        drawn(Part(), spread, np.random.default_rng(3))
    assert drawn(Part(), spread, np.random.default_rng(3), scale=0.0) == Part()
    with pytest.raises(ValueError, match='stiffness'):
        drawn(Part(), {'stiffness': 0.1}, np.random.default_rng(0))


def test_a_wandering_parameter_keeps_its_spread_and_its_correlation_time():
    from nodekit.tolerance import Wander
    w = Wander(0.1, 2.0, np.random.default_rng(1), n=400)
    xs = [w.step(0.5).copy() for _ in range(40)]
    assert 0.08 < np.std(xs[-1]) < 0.12                    # stationary SD
    lag1 = np.corrcoef(xs[-1], xs[-2])[0, 1]
    assert abs(lag1 - np.exp(-0.5 / 2.0)) < 0.1            # e^(-dt/tau)
    assert np.all(Wander(0.0, 1.0, np.random.default_rng(1), 3).step(1.0) == 0.0)


def test_results_over_seeds_are_means_with_their_sd_beside():
    from nodekit.experiment import over_seeds, with_spread
    a = {'mode': 'x', 'err': {'mean': 1.0, 'n': 3}, 'rows': [{'name': 'P1', 'sd': 0.1}]}
    b = {'mode': 'y', 'err': {'mean': 3.0, 'n': 5}, 'rows': [{'name': 'P1', 'sd': 0.3}]}
    m = over_seeds([a, b])
    assert m['seeds'] == 2 and m['mode'] == 'x'
    assert m['err']['mean'] == 2.0 and m['err']['mean_sd'] == pytest.approx(np.sqrt(2.0))
    assert m['rows'][0]['sd'] == pytest.approx(0.2) and m['rows'][0]['name'] == 'P1'
    assert with_spread(m['err'], 'mean', '.1f') == '2.0 +- 1.4'
    assert over_seeds([a]) is a and with_spread(a['err'], 'mean', '.1f') == '1.0'


def test_mismatch_scales_the_controllers_model_as_the_graph_sets_it():
    from nodekit.experiment import mismatch_params
    from nodekit.launcher import NodeSpec
    nodes = [NodeSpec('ctl', 'x.ctl', params={'gain': 2.0}), NodeSpec('other', 'x.other')]
    mismatch_params(nodes, {'ctl': {'gain': 1.0, 'width': 0.1}}, 0.3)
    assert nodes[0].params == {'gain': pytest.approx(2.6), 'width': pytest.approx(0.13)}
    with pytest.raises(ValueError, match='factor > -1'):
        mismatch_params(nodes, {'ctl': {'gain': 1.0}}, -1.0)


def test_a_real_time_hardware_loop_ticks_only_once_its_node_is_built(ros):
    """nodekit.lockstep.ClockMaster in real time: its thread starts from the executor, after
    the mock's constructor has returned (a tick inside a constructor slowed by a loaded
    machine found the node half-built: mock_delta died of "no attribute 'clock'")."""
    import time

    from rclpy.executors import SingleThreadedExecutor

    from nodekit.lockstep import CLOCK_PARAMS, ClockMaster
    from nodekit.node import LabNode
    from nodekit.params import Param

    class Device(LabNode):
        PARAMS = {**CLOCK_PARAMS, 'rate_hz': Param(500.0, 'bus rate', range=(1.0, 1000.0))}

        def __init__(self) -> None:
            super().__init__('device_under_test')
            self.clock = ClockMaster.of(self, self.tick)
            time.sleep(0.05)                   # 25 periods while the constructor goes on
            self.ticks: list[int] = []

        def tick(self, t_ns: int) -> None:
            self.ticks.append(t_ns)

    dev = Device()
    try:
        assert dev.exit_code is None and not dev.ticks
        ex = SingleThreadedExecutor()
        ex.add_node(dev)
        t_end = time.monotonic() + 2.0
        while len(dev.ticks) < 10 and time.monotonic() < t_end:
            ex.spin_once(timeout_sec=0.01)
        assert len(dev.ticks) >= 10 and dev.exit_code is None
        ex.remove_node(dev)
    finally:
        dev.destroy_node()
