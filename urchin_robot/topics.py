"""The sea-urchin graph's topics (namespace /urchin): the table its README prints and
test/test_topics.py checks every running topic against (nodekit.topic_table)."""
from nodekit.topic_table import COMMON, VIEW, J, Table, Topic, device_state_topics

TABLE = Table('/urchin', [
    Topic('cmd_vel', 'geometry_msgs/msg/TwistStamped', 'm/s, rad/s', '20 Hz',
          'master_console'),
    Topic('foot_targets', 'geometry_msgs/msg/PoseArray', 'm (urchin_body)', '50 Hz',
          'gait'),
    Topic('setpoint_js', J, 'theta_1, theta_2: rad; d_3: m; velocities /s', '50 Hz', 'ik'),
    Topic('servo_jf', J, 'effort: N m (theta_1, theta_2), N (d_3)', '250 Hz', 'controller'),
    Topic('joint_sensors/raw', J, 'encoder counts (theta), potentiometer counts (d_3)',
          '250 Hz (the sensor bus)', 'mock_urchin'),
    Topic('measured_js', J, 'theta_1, theta_2: rad; d_3: m; velocities /s', '250 Hz',
          'encoder_driver'),
    Topic('odom', 'nav_msgs/msg/Odometry', 'm, m/s (odom frame)', '20 Hz', 'mock_urchin'),
    *device_state_topics('controller, mock_urchin'),
    *VIEW,
    *COMMON,
], {'node': ('controller', 'mock_urchin')})
