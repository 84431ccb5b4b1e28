"""The master console's topics, for the topic tables of the graphs that use it
(nodekit.topic_table)."""
from nodekit.topic_table import J, P, Topic


def console_topics(rate: str, gripper_rate: str, writer: str, force: tuple[str, str],
                   grip_force: tuple[str, str]) -> list[Topic]:
    """The master console's topics (console.nodes.master_console, for the ESD teleop and the
    Delta's); ``force``, ``grip_force``: (rate, writer) of the forces to render."""
    return [
        Topic('console/<hand>/measured_cp', P, 'm, quaternion (device frame)', rate, writer),
        Topic('console/<hand>/gripper/measured_js', J, 'rad', gripper_rate, writer),
        Topic('console/<hand>/servo_cf', 'geometry_msgs/msg/WrenchStamped', 'N', *force),
        Topic('console/<hand>/gripper/servo_jf', J, 'effort: N', *grip_force),
        Topic('console/clutch', 'sensor_msgs/msg/Joy', 'buttons[0]: pressed',
              'on change + 1 Hz, latched', writer),
        Topic('console/operator_present', 'sensor_msgs/msg/Joy', 'buttons[0]: present',
              'on change + 1 Hz, latched', writer)]
