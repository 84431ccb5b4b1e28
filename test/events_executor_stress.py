"""A node on the project's executor (rclpy's EventsExecutor) under every kind of QoS event.

rmw_fastrtps had an AB-BA deadlock between the EventsExecutor taking an event and a Fast DDS
thread delivering a QoS status (fixed upstream after the wheels pinned here: ros2/rmw_fastrtps
#890). This node provokes each such status while it relays a 500 Hz stream, and publishes
how many messages it has taken on ``/stress/taken`` at 10 Hz: a deadlock stops that count.

- incompatible QoS: a best-effort publisher and a reliable subscription on the same topic,
  re-created every second, and the test's own peers with QoS incompatible with the node's
  (rclpy 7.1.6's EventsExecutor segfaults on this event when a Python handler is registered,
  so a LabNode registers none and audits its peers' QoS itself);
- liveliness: a subscription with a liveliness callback on a MANUAL_BY_TOPIC publisher with a
  100 ms lease that asserts itself only every other 300 ms (alive / not alive);
- message lost: a depth-1 best-effort subscription with a message_lost callback on the
  500 Hz stream, its callback slow (on shared memory Fast DDS overwrites rather than loses,
  so this handler is armed but not necessarily fired);
- short-lived subscriptions: one created and destroyed at 50 Hz on the flowing stream;
- deadline: a 5 ms deadline on a stream that arrives every 2 ms, then pauses.
"""
from __future__ import annotations

import os
import time

from rclpy.duration import Duration
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.qos import LivelinessPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Header, UInt64

from nodekit import qos
from nodekit.node import LabNode
from nodekit.runtime import run_node

BEST_EFFORT = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
RELIABLE = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)


ONLY = os.environ.get('STRESS_ONLY', '')       # debugging: one scenario only


def on(name: str) -> bool:
    return not ONLY or ONLY == name


class Stress(LabNode):
    def __init__(self) -> None:
        super().__init__('events_stress')
        self.events = {k: 0 for k in ('incompatible', 'liveliness', 'lost', 'deadline')
                       if on(k)}
        self.taken = 0
        self.k = 0
        self.alive = True
        self.pair = None
        self.short = None
        self.flood = self.create_publisher(Header, '/stress/flood', BEST_EFFORT)
        self.create_subscription(Header, '/stress/flood', self.take, BEST_EFFORT)
        if on('lost'):
            self.create_subscription(
                Header, '/stress/flood', self.slow_take, BEST_EFFORT,
                event_callbacks=SubscriptionEventCallbacks(message_lost=self.on_lost))
        if on('deadline'):
            dl = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                            deadline=Duration(seconds=0.005))
            self.dl_pub = self.create_publisher(
                Header, '/stress/deadline', dl,
                event_callbacks=PublisherEventCallbacks(deadline=lambda _: None))
            self.create_subscription(
                Header, '/stress/deadline', lambda _: None, dl,
                event_callbacks=SubscriptionEventCallbacks(deadline=self.on_deadline))
        if on('liveliness'):
            live = QoSProfile(depth=1, liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
                              liveliness_lease_duration=Duration(seconds=0.1))
            self.live_pub = self.create_publisher(
                Header, '/stress/live', live,
                event_callbacks=PublisherEventCallbacks(liveliness=lambda _: None))
            self.create_subscription(
                Header, '/stress/live', lambda _: None, live,
                event_callbacks=SubscriptionEventCallbacks(liveliness=self.on_liveliness))
            self.create_timer(0.3, self.toggle_live)
        self.count_pub = self.create_publisher(UInt64, '/stress/taken', qos.STATE)
        self.create_timer(0.002, self.tick)
        if on('churn'):
            self.create_timer(0.02, self.churn)
        if on('incompatible'):
            self.create_timer(1.0, self.recreate_pair)
        self.create_timer(0.1, lambda: self.count_pub.publish(UInt64(data=self.taken)))

    def on_lost(self, _info) -> None:
        self.events['lost'] += 1

    def on_deadline(self, _info) -> None:
        self.events['deadline'] += 1

    def on_liveliness(self, _info) -> None:
        self.events['liveliness'] += 1

    def on_incompatible(self, _info) -> None:
        self.events['incompatible'] += 1

    def take(self, _msg: Header) -> None:
        self.taken += 1

    def slow_take(self, _msg: Header) -> None:
        time.sleep(0.0005)

    def tick(self) -> None:
        self.k += 1
        self.flood.publish(Header(frame_id=str(self.k)))
        if on('deadline') and self.k % 500 < 400:    # 0.8 s of stream, 0.2 s of pause
            self.dl_pub.publish(Header())
        if on('liveliness') and self.alive:
            self.live_pub.assert_liveliness()

    def churn(self) -> None:
        if self.short is not None:
            self.destroy_subscription(self.short)
        self.short = self.create_subscription(Header, '/stress/flood', lambda _: None,
                                              BEST_EFFORT)

    def recreate_pair(self) -> None:
        """A best-effort publisher and a reliable subscription on one topic, re-created:
        each new pair is an incompatible-QoS event on both (no handler registered)."""
        if self.pair is not None:
            pub, sub = self.pair
            self.destroy_publisher(pub)
            self.destroy_subscription(sub)
        self.pair = (self.create_publisher(Header, '/stress/mismatch', BEST_EFFORT),
                     self.create_subscription(Header, '/stress/mismatch', lambda _: None,
                                              RELIABLE))
        self.events['incompatible'] += 1

    def toggle_live(self) -> None:
        self.alive = not self.alive

    def on_shutdown(self) -> None:
        print('events ' + ' '.join(f'{k}={v}' for k, v in self.events.items()), flush=True)


if __name__ == '__main__':
    import faulthandler
    import signal
    import sys
    # the test asks for every thread's stack with SIGUSR1 when the node stops reporting:
    # where a deadlock sits (the handler needs no GIL)
    faulthandler.register(signal.SIGUSR1, file=sys.stdout, all_threads=True)
    run_node(Stress)
