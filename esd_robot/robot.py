"""The esd robot as the shared tools see it (nodekit.robots; registered in setup.py)."""
from nodekit.robots import Robot

ROBOT = Robot('esd', 'esd_robot.launch.esd', 'esd_robot.topics', '/esd', 'esd_base',
              'ESD: lifter and dissector',
              ('--clock', 'realtime', '--motion', 'circle', '--cycles', '1000'))
