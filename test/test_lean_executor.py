"""The lean executor against the rclpy 7.1 internals it relies on: timers, subscriptions
(plain and with message info), a service and its client, and entities added while it spins,
all through one LeanExecutor in this process over DDS."""
import time

from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from nodekit import qos
from nodekit.lean_executor import LeanExecutor


def _spin_until(ex, cond, timeout_s=10.0):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end and not cond():
        ex.spin_once(timeout_sec=0.05)
    return cond()


def test_lean_executor_delivers_timers_messages_and_services(ros):
    pub_node = ros.create_node('lean_pub')
    sub_node = ros.create_node('lean_sub')
    ex = LeanExecutor()
    ex.add_node(pub_node)
    ex.add_node(sub_node)
    try:
        pub = pub_node.create_publisher(JointState, 'lean/js', qos.STATE)
        sent, got, infos = [], [], []

        def tick():
            msg = JointState(name=['a'], position=[float(len(sent))])
            sent.append(msg.position[0])
            pub.publish(msg)
        pub_node.create_timer(0.01, tick)
        sub_node.create_subscription(JointState, 'lean/js',
                                     lambda m: got.append(m.position[0]), qos.STATE)
        assert _spin_until(ex, lambda: len(got) >= 20)
        assert got == sorted(got) and set(got) <= set(sent)     # in order, nothing invented
        # an entity added while spinning: the wait set is rebuilt for it
        sub_node.create_subscription(JointState, 'lean/js',
                                     lambda m, info: infos.append(info), qos.STATE)
        assert _spin_until(ex, lambda: len(infos) >= 5)
        assert all(i['source_timestamp'] > 0 for i in infos)
        sub_node.create_service(Trigger, 'lean/trigger',
                                lambda _req, res: setattr(res, 'success', True) or res)
        client = pub_node.create_client(Trigger, 'lean/trigger')
        assert _spin_until(ex, client.service_is_ready)
        future = client.call_async(Trigger.Request())
        assert _spin_until(ex, future.done)
        assert future.result().success
    finally:
        ex.shutdown()
        pub_node.destroy_node()
        sub_node.destroy_node()
