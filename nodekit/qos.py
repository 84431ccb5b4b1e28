"""The QoS profiles of the project.

- ``STREAM``: streamed commands and feedback (setpoints, measured poses, joint states).
  Latest value wins: keep-last 1, best effort, volatile. A late or slow reader gets the
  newest sample, never a queue of stale ones, and a slow reader never blocks a writer.
- ``STATE``: events and state (operating state, clutch/presence).
  Reliable, keep-last, transient local: a late joiner gets the last value at once.
- ``COMMAND``: what a node reads commands with (``state_command``, ``teleop/state_command``).
  Reliable, volatile: it hears every writer a tool can make, the ROS default profile
  (``ros2 topic pub``, a plain rclpy or Cyclone publisher) and a latched one alike; a
  command written before the reader matched is not replayed to it (a command is an event
  of its moment, not a state to catch up on).

Streams are written best effort in real time and reliable in lockstep (nothing may be lost
while the graph waits on it); a tool that reads them with a best-effort profile
(``qos_profile_sensor_data``) hears both kinds of graph.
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



def latched(depth: int) -> QoSProfile:
    """Reliable, keep-last ``depth``, transient local: a late joiner gets the last values."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


STATE = latched(10)

COMMAND = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE)

# /lockstep/ready (nodekit.lockstep): each node's latest word is latched (depth 1 per
# writer) and the master's reader is deep, because a keep-last reader's depth is shared by
# all writers of a keyless topic: at depth 10 the latched words of seven nodes joining at
# once overwrote one another on a busy machine, and the master waited for a node that had
# said it was ready (a CI run whose urchin graph never started)
READY_WRITER = latched(1)
READY_READER = latched(1000)

# Diagnostics as the ROS diagnostics stack publishes them (reliable, volatile).
DIAGNOSTICS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
