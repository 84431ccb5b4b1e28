"""The ESD graph's topics (namespace /esd): the table its README prints and
test/test_topics.py checks every running topic against (nodekit.topic_table)."""
from console.topics import console_topics
from nodekit.topic_table import COMMON, VIEW, J, P, Table, Topic, device_state_topics, \
    teleop_state_topics


TABLE = Table('/esd', [
    *console_topics('200 Hz', '40 Hz', 'master_console', ('40 Hz', 'teleop'),
                    ('40 Hz (left: the lifter\'s jaws)', 'teleop')),
    Topic('<arm>/setpoint_cp', P, 'm (arm base frame)', '200 Hz', 'teleop'),
    Topic('<arm>/tool/setpoint_js', J, 'rad', '40 Hz', 'teleop'),
    Topic('<arm>/configuration/setpoint_js', J, 'theta_x, theta_y: rad; insertion: m; '
          'velocities /s', '200 Hz', 'ik'),
    Topic('<arm>/actuators/setpoint_js', J, 'insertion, wire pairs: m; velocities m/s',
          '200 Hz', 'feedback_controller'),
    Topic('<arm>/actuators/servo_jp', J, 'motor angles: rad; rad/s', '200 Hz',
          'servo_drive'),
    Topic('<arm>/actuators/measured_js', J, 'motor angles: rad; rad/s; efforts: N m',
          '200 Hz (the bus)', 'mock_arm'),
    Topic('<arm>/tissue/wrench', 'geometry_msgs/msg/WrenchStamped', 'N (arm base frame): '
          'the simulated contact, ground truth', '40 Hz while read', 'mock_arm'),
    Topic('lifter/tissue/grasp_js', J, 'effort: N at each jaw\'s tip (+ opening it): the '
          'simulated fold, ground truth', '40 Hz while read', 'mock_arm'),
    Topic('<arm>/tracker/markers', 'geometry_msgs/msg/PoseArray', 'm (arm base frame)',
          '60 Hz', 'mock_arm'),
    Topic('<arm>/measured_cp', P, 'm, quaternion (arm base frame)', '60 Hz',
          'tracker_driver'),
    *device_state_topics('master_console, feedback_controller, servo_drive, mock_arm'),
    *teleop_state_topics('teleop'),
    *VIEW,
    *COMMON,
], {'arm': ('lifter', 'dissector'), 'hand': ('left', 'right'),
    'node': ('master_console', 'feedback_controller', 'servo_drive', 'mock_arm')})
