"""The Delta graph's topics (namespace /delta): the table its README prints and
test/test_topics.py checks every running topic against (nodekit.topic_table)."""
from console.topics import console_topics
from nodekit.topic_table import COMMON, VIEW, J, P, S, Table, Topic, device_state_topics, \
    teleop_state_topics

TABLE = Table('/delta', [
    Topic('setpoint_cp', P, 'm, quaternion (base frame U0)', '100 Hz', 'trajectory'),
    Topic('trajectory/segment', S, '-', 'on change, latched', 'trajectory'),
    Topic('actuators/setpoint_js', J, 'drive angles: rad; rad/s', '100 Hz', 'ik'),
    Topic('actuators/measured_js', J, 'drive angles: rad; rad/s', '500 Hz (every frame)',
          'encoder_driver'),
    Topic('muscles/measured_force', J, 'effort: N', '250 Hz (one per block)', 'force_driver'),
    Topic('force_sensors/raw', 'lab_robots_msgs/msg/AnalogBlock', 'V', '250 Hz (160 readings)',
          'mock_delta'),
    Topic('valves/command', J, 'effort: V (valve input, 0-10)', '1 kHz (2 per frame)',
          'servo_drive'),
    Topic('measured_cp', P, 'm, quaternion (base frame U0)', '250 Hz', 'fk'),
    # teleop mode: one Omega.7 of the ESD console (console.nodes.master_console)
    *console_topics('100 Hz', '20 Hz', 'master_console (teleop)',
                    ('-', '(none: the Delta renders no force)'), ('-', '(none)')),
    *device_state_topics('servo_drive, mock_delta, master_console (teleop)'),
    *teleop_state_topics('trajectory (teleop)'),
    *VIEW,
    *COMMON,
], {'hand': ('left', 'right'), 'node': ('servo_drive', 'mock_delta', 'master_console')})
