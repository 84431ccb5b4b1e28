"""The shell every robot's ``shape`` node shares: sampled inputs, a viewer-rate timer, /tf,
/tf_static and the MarkerArray.

A robot's shape node (esd_robot.nodes.shape, ...) declares its inputs with ``sample()``
(read at the viewer rate, never on every message: nodekit.loops.PolledSubscription), its
static frames, and ``compute()``: (frames, measured primitives, setpoint primitives) from the latest
samples, through its robot's shape module. This class publishes, at ``rate_hz`` on the
node's clock (simulated time in lockstep), ``/tf`` (tf2_msgs/TFMessage) and ``markers``
(visualization_msgs/MarkerArray: namespace ``measured/...``, and ``setpoint/...`` as a
translucent ghost), and the static frames once on ``/tf_static`` (latched, as tf2's static
broadcaster). It is never in the control path: nothing of the graph waits for it. It draws
only while someone reads the markers or /tf (a Foxglove client through the bridge, a
recorder): its input readers exist only then, so an unwatched view costs the graph's
writers nothing and the node a timer (bench/bench_foxglove_bridge.py).
"""
from __future__ import annotations

import time
from typing import Any, Sequence

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from . import qos
from .loops import PolledSubscription
from .node import LabNode
from .params import Param
from .shape import Frame, MarkerCache, Primitive, ghost, tf_message

# tf2's own profiles: /tf reliable, volatile, 100 deep; /tf_static latched, 1 deep
TF_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                    reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.VOLATILE)
TF_STATIC_QOS = qos.latched(1)
MARKER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                        reliability=ReliabilityPolicy.RELIABLE)

IDLE_S = 2.0            # inputs closed this long after the last reader of the shape left

SHAPE_PARAMS = {
    'rate_hz': Param(30.0, 'viewer rate of /tf and the markers', range=(0.1, 200.0)),
    'ghost': Param(True, 'draw the setpoint as a translucent ghost beside the measured shape'),
}


class ShapeNode(LabNode):
    PARAMS = SHAPE_PARAMS

    def __init__(self, name: str = 'shape') -> None:
        super().__init__(name)
        from tf2_msgs.msg import TFMessage
        from visualization_msgs.msg import MarkerArray
        self.tf_pub = self.create_publisher(TFMessage, '/tf', TF_QOS)
        self.static_pub = self.create_publisher(TFMessage, '/tf_static', TF_STATIC_QOS)
        self.marker_pub = self.create_publisher(MarkerArray, 'markers', MARKER_QOS)
        self.cache = MarkerCache()
        self._inputs: list[PolledSubscription] = []
        self.active = False
        self._watched_at = 0.0
        self.published = 0
        self.skipped = 0                  # updates with no measured state yet
        self.create_timer(1.0 / self.p.rate_hz, self.update)
        self.add_status('shape', lambda: (0, 'publishing' if self.active else 'idle', {
            'published': self.published, 'waiting_for_inputs': self.skipped}))

    def sample(self, msg_type: type, topic: str) -> PolledSubscription:
        s = self.create_polled_subscription(msg_type, topic, self.qos_stream)
        s.close()                         # opened when someone looks (update)
        self._inputs.append(s)
        return s

    def lockstep_missing(self) -> list[str]:
        """Nothing: the view is not part of the simulation (lockstep does not wait for it)."""
        return []

    def _watched(self) -> bool:
        """Whether anyone reads the shape (a bridge's client, a recorder, a tf listener);
        the inputs are read only then, and closed IDLE_S after the last reader left."""
        n = self.marker_pub.get_subscription_count() + self.tf_pub.get_subscription_count()
        now = time.monotonic()
        if n:
            self._watched_at = now
            if not self.active:
                for s in self._inputs:
                    s.open()
                self.active = True
        elif self.active and now - self._watched_at > IDLE_S:
            for s in self._inputs:
                s.close()
            self.active = False
        return self.active

    def publish_static(self, frames: Sequence[Frame]) -> None:
        self.static_pub.publish(tf_message(frames, self.stamp_now()))

    def compute(self) -> tuple[list[Frame], list[Primitive], list[Primitive]] | None:
        """(frames, measured, setpoint) from the latest samples; None: nothing to show."""
        raise NotImplementedError

    def update(self) -> None:
        if not self._watched():
            return
        out = self.compute()
        if out is None:
            self.skipped += 1
            return
        frames, measured, setpoint = out
        stamp = self.stamp_now()
        if frames:
            self.tf_pub.publish(tf_message(frames, stamp))
        groups: dict[str, Any] = {'measured': measured}
        if self.p.ghost and setpoint:
            groups['setpoint'] = ghost(setpoint)
        self.marker_pub.publish(self.cache.update(groups, stamp))
        self.published += 1
