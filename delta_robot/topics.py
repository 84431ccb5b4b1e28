"""The Delta graph's topics (namespace /delta): the table the README prints and
test/test_topics.py checks every running topic against (nodekit.topic_table)."""
from nodekit.topic_table import COMMON, J, P, S, Table, Topic, device_state_topics, \
    teleop_state_topics

TABLE = Table('/delta', [
    Topic('setpoint_cp', P, 'm, quaternion (base frame U0)', '100 Hz', 'trajectory'),
    Topic('trajectory/segment', S, '-', 'on change, latched', 'trajectory'),
    Topic('actuators/setpoint_js', J, 'drive angles: rad; rad/s', '100 Hz', 'ik'),
    Topic('actuators/measured_js', J, 'drive angles: rad; rad/s', '250 Hz (every 2nd frame)',
          'encoder_driver'),
    Topic('muscles/measured_force', J, 'effort: N', '250 Hz (one per block)', 'force_driver'),
    Topic('force_sensors/raw', 'lab_robots_msgs/msg/AnalogBlock', 'V', '250 Hz (80 readings)',
          'mock_delta'),
    Topic('valves/command', J, 'effort: V (valve input, 0-10)', '250 Hz', 'servo_drive'),
    Topic('measured_cp', P, 'm, quaternion (base frame U0)', '250 Hz', 'fk'),
    # teleop mode: one Omega.7 of the ESD console (esd_robot.nodes.master_console)
    Topic('console/<hand>/measured_cp', P, 'm, quaternion (device frame)', '100 Hz',
          'master_console (teleop)'),
    Topic('console/<hand>/gripper/measured_js', J, 'rad', '20 Hz', 'master_console (teleop)'),
    Topic('console/<hand>/servo_cf', 'geometry_msgs/msg/WrenchStamped', 'N', '-',
          '(none: the Delta renders no force)'),
    Topic('console/clutch', 'sensor_msgs/msg/Joy', 'buttons[0]: pressed',
          'on change + 1 Hz, latched', 'master_console (teleop)'),
    Topic('console/operator_present', 'sensor_msgs/msg/Joy', 'buttons[0]: present',
          'on change + 1 Hz, latched', 'master_console (teleop)'),
    *device_state_topics('servo_drive, mock_delta, master_console (teleop)'),
    *teleop_state_topics('trajectory (teleop)'),
    *COMMON,
], {'hand': ('left', 'right'), 'node': ('servo_drive', 'mock_delta', 'master_console')})
