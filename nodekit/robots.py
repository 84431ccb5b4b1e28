"""The three robots as the tools see them: where each one's launch script and topic table
are, its namespace, its TF root, and the launch arguments that keep it moving in real time
(the scripted console driving it for far longer than any run). One table for every bench,
tool and test that launches a robot by name (``bench/soak.py --graph esd``, ...); each robot
package registers its own (``<robot>/robot.py``, an entry point in setup.py)."""
from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from importlib.metadata import entry_points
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


class _Registered(Mapping[str, Robot]):
    """The robots installed, by name, from the ``lab_robots.robots`` entry points (each robot
    package registers its ``Robot`` in setup.py): loaded on first use."""

    def __init__(self) -> None:
        self._robots: dict[str, Robot] | None = None

    def _all(self) -> dict[str, Robot]:
        if self._robots is None:
            self._robots = {ep.name: ep.load() for ep in entry_points(group=GROUP)}
        return self._robots

    def __getitem__(self, name: str) -> Robot:
        return self._all()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())


GROUP = 'lab_robots.robots'
ROBOTS: Mapping[str, Robot] = _Registered()
