"""bag_player: publishes a rosbag2 bag onto DDS with the recorded timing.

Parameters: ``bag``, ``rate``, ``loop``, ``start_offset_s``, ``duration_s``, ``topics``
(empty: all), ``clock`` (publish ``/clock`` at ``clock_hz`` for ``use_sim_time`` nodes),
``start_paused``, ``delay_s`` (let subscribers discover the publishers first). Remap topics
with the usual ``--ros-args -r /from:=/to``. Services while playing (std_srvs/Trigger):
``~/pause``, ``~/resume``, ``~/toggle_paused``, ``~/play_next`` (publish the next message
while paused), and ``~/set_rate`` (lab_robots_msgs/SetRate). Messages go out as the recorded
bytes; each topic uses its recorded QoS when all its recorded publishers agreed on it.
Timing is held against the wall clock (see PlaybackClock), so long replays do not drift.

Under ``use_sim_time`` (a lockstep graph, nodekit.lockstep) the player is a source of the
simulation instead: on every tick of the clock master it publishes the messages due by then, a
message being due at its header stamp (its sample time; the receive time for a message without
a header), shifted so that the first lands on the first tick (a lockstep graph has started only
once every node is up; a drive waiting for this stream would wait for ever on a later start);
``restamp`` shifts the stamps by the same offset. So a session recorded in lockstep replays on
the same instants of the simulation in every run.
"""
from __future__ import annotations

import gc
import os
import sys
import threading
import time
from typing import Any
from pathlib import Path


from lab_robots_msgs.srv import SetRate
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from nodekit.node import LabNode
from nodekit.runtime import run_node
from nodekit.params import Param, ParameterError
from nodekit.period_stats import PercentileWindow

from .playback_clock import PlaybackClock, sleep_until
from .reader import open_bag, raw_messages
from .restamp import header_stamp_ns, shift_stamp, starts_with_header
from .types import message_class


def playback_qos(profiles) -> tuple[QoSProfile, bool]:
    """(QoS, consistent): the recorded profile if all recorded publishers agreed, else the
    ROS default (reliable, volatile, keep-last 10)."""
    default = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
    if not profiles:
        return default, False
    keys = {(p.reliability.value, p.durability.value) for p in profiles}
    if len(keys) != 1:
        return default, False
    rel, dur = keys.pop()
    if rel not in (1, 2) or dur not in (1, 2):
        return default, False
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=max(p.depth for p in profiles) or 10,
                      reliability=ReliabilityPolicy(rel), durability=DurabilityPolicy(dur)), True


class Player(LabNode):
    PARAMS = {
        'bag': Param('', 'rosbag2 directory to play'),
        'rate': Param(1.0, 'playback rate factor', range=(0.01, 100.0)),
        'loop': Param(False, 'start again at the end'),
        'start_offset_s': Param(0.0, 'skip this much of the bag', range=(0.0, 1e7)),
        'duration_s': Param(0.0, 'play this much of the bag (0: to the end)', range=(0.0, 1e7)),
        'topics': Param([''], 'topics to play (empty: all)'),
        'clock': Param(False, 'publish /clock from the bag time'),
        'clock_hz': Param(100.0, '/clock rate', range=(1.0, 10000.0)),
        'start_paused': Param(False, 'wait for ~/resume or ~/play_next'),
        'delay_s': Param(0.5, 'wait before playing, for discovery', range=(0.0, 3600.0)),
        'restamp': Param(False, 'shift the header stamps of messages that start with a '
                         'std_msgs/Header to the replay time, so a recorded session drives a '
                         'live graph as if it were live'),
        'reliable': Param(False, 'publish every topic reliable whatever was recorded (a QoS '
                          'override, as rosbag2 offers, for loss-free replays)'),
        'preload_mb': Param(512, 'read the selected messages into memory before playing when '
                            'they fit (keeps chunk decompression out of the timing loop)',
                            range=(0, 65536)),
        'realtime_priority': Param(0, 'SCHED_FIFO priority of the playback thread (0: normal '
                                   'scheduling; needs CAP_SYS_NICE or an rtprio limit)',
                                   range=(0, 99)),
        'gil_switch_interval_s': Param(1e-4, 'CPython thread switch interval (timing accuracy '
                                       'of the playback thread)', range=(1e-6, 0.1)),
        'wait_for_subscribers': Param(0, 'before playing, wait (up to 30 s) until every topic '
                                      'has this many subscribers', range=(0, 1000)),
    }

    def __init__(self) -> None:
        super().__init__('bag_player')
        if not self.p.bag:
            raise ParameterError('bag', self.p.bag, 'path of a rosbag2 directory')
        try:
            self.reader = open_bag(self.p.bag)
            self.reader.open()
        except Exception as err:  # rosbags raises several types for unreadable bags
            raise ParameterError('bag', self.p.bag, f'a readable rosbag2 directory ({err})')
        wanted = {t for t in self.p.topics if t}
        self.topics = wanted or {c.topic for c in self.reader.connections}
        unknown = wanted - {c.topic for c in self.reader.connections}
        if unknown:
            raise ParameterError('topics', sorted(unknown), 'topics present in the bag')
        self.pubs: dict[str, Any] = {}
        for conn in self.reader.connections:
            if conn.topic not in self.topics or conn.topic in self.pubs:
                continue
            profiles = [getattr(c.ext, 'offered_qos_profiles', []) for c in self.reader.connections
                        if c.topic == conn.topic]
            qos, consistent = playback_qos([q for ps in profiles for q in ps])
            if self.p.reliable or self.sim_time:      # lockstep: nothing may be lost
                qos.reliability = ReliabilityPolicy.RELIABLE
                qos.depth = max(qos.depth, 100)
            elif not consistent:
                self.get_logger().warning(f'{conn.topic}: recorded QoS missing or mixed; '
                                          'playing reliable/volatile')
            self.pubs[conn.topic] = self.create_publisher(message_class(conn.msgtype),
                                                          conn.topic, qos)
        self.start_ns = self.reader.start_time + int(self.p.start_offset_s * 1e9)
        self.stop_ns = (self.start_ns + int(self.p.duration_s * 1e9) if self.p.duration_s
                        else self.reader.end_time + 1)
        self._headers = {c.topic for c in self.reader.connections if c.topic in self.topics
                         and starts_with_header(self.reader.typestore, c.msgtype)}
        self.restamped = self._headers if self.p.restamp else set()
        self._stamp_offset_ns = 0
        self._preload()
        self.clock = PlaybackClock(self.start_ns, self.p.rate)
        if self.p.start_paused:
            self.clock.pause()
        self._cv = threading.Condition()
        self._step = 0
        self.done = False
        self.published = 0
        self._late = PercentileWindow()                # publish time - deadline
        self._clock_pub = None
        if self.p.clock:
            self._clock_pub = self.create_publisher(Clock, '/clock', 10)
            self.create_timer(1.0 / self.p.clock_hz, self.publish_clock)
        for name, fn in (('pause', self.pause), ('resume', self.resume),
                         ('toggle_paused', self.toggle), ('play_next', self.play_next)):
            self.create_service(Trigger, f'~/{name}', fn)
        self.create_service(SetRate, '~/set_rate', self.set_rate)
        # the playback thread ends the node through this check (the EventsExecutor has
        # no guard conditions)
        self.create_timer(0.1, self.check_done)
        self.add_status('playback', lambda: (0, 'paused' if self.clock.paused else 'playing', {
            'published': self.published, 'rate': self.clock.rate,
            'lateness_p50_p99_ms': '%.3f %.3f' % self.lateness_ms(),
            'bag_time_s': f'{(self.clock.bag_now() - self.reader.start_time) / 1e9:.3f}'}))
        self.get_logger().info(
            f'playing {self.p.bag}: {len(self.pubs)} topics at rate {self.p.rate:g}'
            + (' (paused)' if self.p.start_paused else ''))
        if self.sim_time:
            self._setup_sim_time()
            return
        # The playback thread must get the GIL back within a fraction of a millisecond when
        # a message is due, not after CPython's default 5 ms switch interval.
        sys.setswitchinterval(self.p.gil_switch_interval_s)
        self.thread = threading.Thread(target=self.play, daemon=True)
        self.thread.start()

    # ------------------------------------------------------------------ simulated time
    def _setup_sim_time(self) -> None:
        from nodekit.lockstep import TICK_TOPIC
        due = []
        for topic, t_ns, data in self.messages():
            t = header_stamp_ns(data) if topic in self._headers else t_ns
            due.append((t, topic, data))
        due.sort(key=lambda m: m[0])                 # stable: ties keep the bag's order
        self._due = due
        self._next = 0
        self._offset: int | None = None
        self.thread = threading.Thread(target=lambda: None)     # nothing plays in a thread
        self.create_subscription(Clock, TICK_TOPIC, self._on_tick, self.qos_stream)

    def _on_tick(self, msg: Clock) -> None:
        now = msg.clock.sec * 10**9 + msg.clock.nanosec
        if not self._due or self.done:
            return
        if self._offset is None:
            # from the first tick: a lockstep graph has started only once every node is up
            # (no discovery delay needed), and a drive waiting for this stream would wait
            # for ever if the first message came later than the simulation's start
            self._offset = now - self._due[0][0]
            self._stamp_offset_ns = self._offset
        while self._next < len(self._due) and self._due[self._next][0] + self._offset <= now:
            _, topic, data = self._due[self._next]
            if topic in self.restamped:
                data = shift_stamp(data, self._offset)
            self.pubs[topic].publish(data)
            self.published += 1
            self._next += 1
        if self._next >= len(self._due):
            # at once: the simulation waits for this stream, so no simulated time passes
            # for a timer to notice the end
            self.done = True
            self.request_exit(0, f'done: {self.published} messages in simulated time')

    # ------------------------------------------------------------------ playback thread
    def messages(self):
        """The selected messages in time order: preloaded when they fit, else streamed."""
        if self._preloaded is not None:
            return self._preloaded
        return ((m.topic, m.t_ns, m.data) for _, m in
                raw_messages(self.reader, self.topics, self.start_ns, self.stop_ns))

    def _preload(self) -> None:
        self._preloaded = None
        size = sum(c.msgcount for c in self.reader.connections if c.topic in self.topics)
        files = list(Path(self.p.bag).glob('*.mcap'))
        if size and sum(f.stat().st_size for f in files) * 8 < self.p.preload_mb * 2**20:
            self._preloaded = [(m.topic, m.t_ns, m.data) for _, m in raw_messages(
                self.reader, self.topics, self.start_ns, self.stop_ns)]
            gc.collect()
            gc.freeze()         # later collections do not walk the preloaded messages

    def _set_realtime(self) -> None:
        """SCHED_FIFO for the playback thread, so other threads (DDS, executor) do not
        preempt it for a scheduler tick when a message is due."""
        prio = self.p.realtime_priority
        if prio <= 0:
            return
        try:
            os.sched_setscheduler(threading.get_native_id(), os.SCHED_FIFO, os.sched_param(prio))
            self.get_logger().info(f'playback thread at SCHED_FIFO priority {prio}')
        except (PermissionError, OSError, AttributeError) as err:
            self.get_logger().warning(f'no real-time priority for playback ({err}); '
                                      'timing is best effort')

    def play(self) -> None:
        self._set_realtime()
        t_end = time.monotonic() + 30.0
        while (self.p.wait_for_subscribers and time.monotonic() < t_end and not self.done and
               min(p.get_subscription_count() for p in self.pubs.values())
               < self.p.wait_for_subscribers):
            time.sleep(0.02)
        time.sleep(self.p.delay_s)
        with self._cv:
            self.clock.reanchor(self.clock.bag_now() if self.clock.paused else self.start_ns)
        self._stamp_offset_ns = time.time_ns() - self.start_ns
        while True:
            for topic, t_ns, data in self.messages():
                if topic in self.restamped:
                    data = shift_stamp(data, self._stamp_offset_ns)
                deadline = self._wait_for(t_ns)
                if deadline is None:
                    return
                self.pubs[topic].publish(data)
                self._late.add(time.monotonic() - deadline)
                self.published += 1
            if not self.p.loop or self.done:
                break
            with self._cv:
                self.clock.reanchor(self.start_ns)
            self._stamp_offset_ns = time.time_ns() - self.start_ns
        self.done = True

    def _wait_for(self, t_ns: int) -> float | None:
        """Block until the message is due (or stepped); returns its deadline, None when the
        node stops."""
        with self._cv:
            while self.clock.paused and not self._step:
                if self.done:
                    return None
                self._cv.wait(0.1)
            if self._step:
                self._step -= 1
                self.clock.reanchor(t_ns)
                return time.monotonic()
            deadline = self.clock.deadline(t_ns)
        sleep_until(deadline)
        return None if self.done else deadline

    def lateness_ms(self) -> tuple[float, float]:
        """p50 and p99 of publish time - deadline over the last 4096 messages."""
        pct = self._late.percentiles([50.0, 99.0])
        if pct is None:
            return 0.0, 0.0
        return float(pct[0] * 1e3), float(pct[1] * 1e3)

    # ------------------------------------------------------------------ services
    def _reply(self, resp, ok: bool, message: str):
        resp.success, resp.message = ok, message
        return resp

    def pause(self, _req, resp):
        with self._cv:
            self.clock.pause()
        return self._reply(resp, True, 'paused')

    def resume(self, _req, resp):
        with self._cv:
            self.clock.resume()
            self._cv.notify_all()
        return self._reply(resp, True, 'playing')

    def toggle(self, req, resp):
        return self.resume(req, resp) if self.clock.paused else self.pause(req, resp)

    def play_next(self, _req, resp):
        with self._cv:
            if not self.clock.paused:
                return self._reply(resp, False, 'play_next needs the player paused')
            self._step += 1
            self._cv.notify_all()
        return self._reply(resp, True, 'stepped')

    def set_rate(self, req, resp):
        if not req.rate > 0.0:
            return self._reply(resp, False, f'rate must be positive, got {req.rate}')
        with self._cv:
            self.clock.set_rate(req.rate)
        return self._reply(resp, True, f'rate {req.rate:g}')

    def publish_clock(self) -> None:
        msg = Clock()
        t = self.clock.bag_now()
        msg.clock.sec, msg.clock.nanosec = t // 10**9, t % 10**9
        assert self._clock_pub is not None      # made with the clock
        self._clock_pub.publish(msg)

    def check_done(self) -> None:
        if self.done and self.exit_code is None:
            self.thread.join(timeout=1.0)
            p50, p99 = self.lateness_ms()
            self.request_exit(0, f'done: {self.published} messages, publish lateness '
                                 f'p50 {p50:.3f} ms, p99 {p99:.3f} ms')

    def on_shutdown(self) -> None:
        self.done = True
        with self._cv:
            self._cv.notify_all()


def main() -> None:
    run_node(Player)


if __name__ == '__main__':
    main()
