"""The three robots as the tools see them: where each one's launch script and topic table
are, its namespace, its TF root, and the launch arguments that keep it moving in real time
(the scripted console driving it for far longer than any run). One table for every bench,
tool and test that launches a robot by name (``bench/soak.py --graph esd``, ...)."""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .launcher import NodeSpec


@dataclass(frozen=True)
class Robot:
    name: str
    launch: str                 # the launch script's module: parser(), graph(args)
    topics: str                 # the topic table's module (nodekit.topic_table)
    namespace: str
    tf_root: str                # the frame the shape node hangs the robot from
    title: str
    moving: tuple[str, ...]     # real time, the scripted console moving it for long

    def graph(self, *argv: str) -> list['NodeSpec']:
        """The launch script's nodes for the command line ``argv``."""
        launch = importlib.import_module(self.launch)
        return launch.graph(launch.parser().parse_args(list(argv)))

    def moving_graph(self, *extra: str) -> list['NodeSpec']:
        """The nodes of the robot moving in real time; ``extra`` arguments come after
        :attr:`moving` (a repeated option takes its last value)."""
        return self.graph(*self.moving, *extra)


ROBOTS: dict[str, Robot] = {r.name: r for r in (
    Robot('esd', 'esd_robot.launch.esd', 'esd_robot.topics', '/esd', 'esd_base',
          'ESD: lifter and dissector',
          ('--clock', 'realtime', '--motion', 'circle', '--cycles', '1000')),
    Robot('delta', 'delta_robot.launch.delta', 'delta_robot.topics', '/delta', 'delta_base',
          'Delta: base, arms, links, platform',
          ('--clock', 'realtime', '--mode', 'teleop')),
    Robot('urchin', 'urchin_robot.launch.urchin', 'urchin_robot.topics', '/urchin', 'odom',
          'sea urchin: shell, spikes, feet (green: on the ground)',
          ('--clock', 'realtime', '--script', '2 0 0', '100000 0.004 0')),
)}
