"""nodekit.container: composed nodes hand each other messages in-process."""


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
