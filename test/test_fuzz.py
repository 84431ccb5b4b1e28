"""nodekit.fuzz: the strategies make messages rosidl can serialise, with the values that break
nodes among them; and tools/fuzz_inputs.py on a running urchin graph (10 messages per input
topic; `make fuzz` sends 1,000)."""
import math
import time

from hypothesis import HealthCheck, given, settings
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from nodekit import fuzz


def test_strategies_serialise_and_reach_the_values_that_break_nodes():
    from geometry_msgs.msg import PoseArray, TwistStamped
    from lab_robots_msgs.msg import AnalogBlock
    seen = {'nan': False, 'inf': False, 'empty': False, 'long': False, 'zero_stamp': False,
            'future': False, 'mutated': False}
    sample = JointState(name=['a', 'b'], position=[1.0, 2.0])
    sample.header.stamp.sec = 1_000_000

    @settings(max_examples=300, database=None, deadline=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    @given(fuzz.fuzz_strategy(JointState, sample))
    def joint_states(m):
        serialize_message(m)
        pos = list(m.position)
        seen['nan'] |= any(math.isnan(v) for v in pos)
        seen['inf'] |= any(math.isinf(v) for v in pos)
        seen['empty'] |= not pos
        seen['long'] |= len(pos) >= fuzz.MAX_SEQUENCE
        seen['zero_stamp'] |= m.header.stamp.sec == 0 and m.header.stamp.nanosec == 0
        seen['future'] |= m.header.stamp.sec > time.time() + 5.0
        seen['mutated'] |= list(m.name) == ['a', 'b']
    joint_states()
    assert all(seen.values()), seen
    for cls in (PoseArray, TwistStamped, AnalogBlock):
        @settings(max_examples=30, database=None, deadline=None)
        @given(fuzz.strategy_for(cls))
        def whole(m):
            assert serialize_message(m)
        whole()


def test_fuzzing_every_input_of_the_urchin_graph(ros):
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / 'tools'))
    import fuzz_inputs
    r = fuzz_inputs.fuzz_graph(fuzz_inputs.fi.urchin_spec(), per_topic=10, gap_s=0.002)
    print({k: v for k, v in r.items() if k != 'topics'})
    assert 'error' not in r, r
    assert len(r['topics']) >= 7 and all(t['sent'] == 10 for t in r['topics'].values()), r
    assert r['died'] == [] and r['tracebacks'] == 0, r
    assert r['out_of_limits'] == 0 and r['checked_commands'] > 100, r
