"""ament_python package lab_robots: built by colcon on a ROS 2 Jazzy install, or by `make`."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'lab_robots'

# One executable per node or tool: `ros2 run lab_robots <name>`.
EXECUTABLES = {
    # demo graph (foundation)
    'demo_device': 'nodekit.demo.device:main',
    'demo_monitor': 'nodekit.demo.monitor:main',
    'demo_launch': 'nodekit.demo.launch:main',
    # recording and replay (shared by all robots)
    'bag_recorder': 'nodekit.bags.recorder:main',
    'bag_player': 'nodekit.bags.player:main',
    'bag_info': 'nodekit.bags.info:main',
    'bag_recover': 'nodekit.bags.recover:main',
    'bag_report': 'nodekit.bags.report:main',
    # the live view (shared by all robots)
    'foxglove_bridge': 'nodekit.foxglove_bridge:main',
    # ESD robot
    'esd_master_console': 'console.nodes.master_console:main',
    'esd_teleop': 'esd_robot.nodes.teleop:main',
    'esd_ik': 'esd_robot.nodes.ik:main',
    'esd_feedback_controller': 'esd_robot.nodes.feedback_controller:main',
    'esd_servo_drive': 'esd_robot.nodes.servo_drive:main',
    'esd_tracker_driver': 'esd_robot.nodes.tracker_driver:main',
    'esd_mock_arm': 'esd_robot.nodes.mock_arm:main',
    'esd_shape': 'esd_robot.nodes.shape:main',
    'esd_launch': 'esd_robot.launch.esd:main',
    'esd_experiment': 'esd_robot.experiment:main',
    # Delta robot
    'delta_trajectory': 'delta_robot.nodes.trajectory:main',
    'delta_ik': 'delta_robot.nodes.ik:main',
    'delta_servo_drive': 'delta_robot.nodes.servo_drive:main',
    'delta_encoder_driver': 'delta_robot.nodes.encoder_driver:main',
    'delta_force_driver': 'delta_robot.nodes.force_driver:main',
    'delta_fk': 'delta_robot.nodes.fk:main',
    'delta_mock': 'delta_robot.nodes.mock_delta:main',
    'delta_shape': 'delta_robot.nodes.shape:main',
    'delta_launch': 'delta_robot.launch.delta:main',
    'delta_experiment': 'delta_robot.experiment:main',
    # sea-urchin robot
    'urchin_master_console': 'urchin_robot.nodes.master_console:main',
    'urchin_gait': 'urchin_robot.nodes.gait:main',
    'urchin_ik': 'urchin_robot.nodes.ik:main',
    'urchin_controller': 'urchin_robot.nodes.controller:main',
    'urchin_encoder_driver': 'urchin_robot.nodes.encoder_driver:main',
    'urchin_mock': 'urchin_robot.nodes.mock_urchin:main',
    'urchin_shape': 'urchin_robot.nodes.shape:main',
    'urchin_launch': 'urchin_robot.launch.urchin:main',
    'urchin_experiment': 'urchin_robot.experiment:main',
}

# What the shared tools find by name (nodekit names no robot): each robot's description
# (nodekit.robots.Robot) and its experiments' reports (nodekit.bags.report, `bag_report`).
PLUGINS = {
    'lab_robots.robots': {'esd': 'esd_robot.robot:ROBOT', 'delta': 'delta_robot.robot:ROBOT',
                          'urchin': 'urchin_robot.robot:ROBOT'},
    'lab_robots.experiments': {'esd_circle': 'esd_robot.experiment:report',
                               'delta_tracking': 'delta_robot.experiment:tracking_report',
                               'delta_repeatability': 'delta_robot.experiment:repeatability_report',
                               'urchin_tracking': 'urchin_robot.experiment:report'},
}

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=['nodekit*', 'console*', 'esd_robot*', 'urchin_robot*',
                                    'delta_robot*']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', glob('config/*.yaml')),
        (f'share/{PACKAGE}/config/dds', glob('config/dds/*.xml')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='lab_robots developers',
    maintainer_email='dev@lab-robots.invalid',
    description='Teleoperation and control graphs for three experimental robots (rclpy).',
    license='Apache-2.0',
    entry_points={'console_scripts': [f'{k} = {v}' for k, v in EXECUTABLES.items()],
                  **{group: [f'{k} = {v}' for k, v in entries.items()]
                     for group, entries in PLUGINS.items()}},
)
