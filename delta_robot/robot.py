"""The delta robot as the shared tools see it (nodekit.robots; registered in setup.py)."""
from nodekit.robots import Robot

ROBOT = Robot('delta', 'delta_robot.launch.delta', 'delta_robot.topics', '/delta', 'delta_base',
              'Delta: base, arms, links, platform',
              ('--clock', 'realtime', '--mode', 'teleop'))
