"""The urchin robot as the shared tools see it (nodekit.robots; registered in setup.py)."""
from nodekit.robots import Robot

ROBOT = Robot('urchin', 'urchin_robot.launch.urchin', 'urchin_robot.topics', '/urchin', 'odom',
              'sea urchin: shell, spikes, feet (green: on the ground)',
              ('--clock', 'realtime', '--script', '2 0 0', '100000 0.004 0'))
