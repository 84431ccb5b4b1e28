"""The two QoS profiles of the project.

- ``STREAM``: streamed commands and feedback (setpoints, measured poses, joint states).
  Latest value wins: keep-last 1, best effort, volatile. A late or slow reader gets the
  newest sample, never a queue of stale ones, and a slow reader never blocks a writer.
- ``STATE``: events and state (operating state, clutch/presence, state commands).
  Reliable, keep-last, transient local: a late joiner gets the last value at once.
"""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

STREAM = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                    reliability=ReliabilityPolicy.BEST_EFFORT,
                    durability=DurabilityPolicy.VOLATILE)

# Streams of a lockstep graph (nodekit.lockstep): the same latest-value-wins topics, but
# nothing may be lost or overwritten while the graph waits on it (a few samples deep,
# reliable). A best-effort subscriber (a recorder, a viewer) still matches.
STREAM_LOCKSTEP = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=16,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE)

STATE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                   reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL)

# Diagnostics as the ROS diagnostics stack publishes them (reliable, volatile).
DIAGNOSTICS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
