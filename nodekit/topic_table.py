"""The topics of a robot's graph, one table per robot (``<robot>/topics.py``): name, type,
unit and rate. Each robot's README (``<robot>_robot/README.md``) prints its table from it
(``python -m nodekit.topic_table <robot>``) and a test lists every topic of each running
graph against it (test/test_topics.py): a topic missing from the table, or with another
type, fails, and no unit may be a millimetre (REP 103: SI on every topic).

Names are relative to the robot's namespace; ``<arm>``, ``<hand>`` and ``<node>`` stand for
each of the robot's values (a topic starting with ``/`` is global).
"""
from __future__ import annotations

import argparse
import importlib
import itertools
import re
from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

from .robots import ROBOTS


@dataclass(frozen=True)
class Topic:
    name: str          # relative to the namespace; <arm>, <hand>, <node> placeholders
    type: str          # ROS type, e.g. geometry_msgs/msg/PoseStamped
    unit: str          # what the numbers are in (SI), e.g. 'm, quaternion'
    rate: str          # nominal rate, or 'on change', 'latched'
    writer: str        # the node(s) that publish it ('' for a command a user sends)


@dataclass(frozen=True)
class Table:
    namespace: str
    topics: Sequence[Topic]
    placeholders: Mapping[str, Sequence[str]]

    def expanded(self) -> dict[str, Topic]:
        """Every concrete topic name (absolute) -> its row."""
        out = {}
        for t in self.topics:
            keys = re.findall(r'<(\w+)>', t.name)
            for values in itertools.product(*(self.placeholders[k] for k in keys)):
                name = t.name
                for k, v in zip(keys, values):
                    name = name.replace(f'<{k}>', v)
                out[name if name.startswith('/') else f'{self.namespace}/{name}'] = t
        return out


J, P, S = 'sensor_msgs/msg/JointState', 'geometry_msgs/msg/PoseStamped', \
    'lab_robots_msgs/msg/StringStamped'
STATE = 'lab_robots_msgs/msg/OperatingState'

# what every graph has beside its robot's topics (nodekit, rclpy)
COMMON = [
    Topic('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', '-', '1 Hz per node',
          'every node'),
    Topic('/clock', 'rosgraph_msgs/msg/Clock', 's', '50 Hz (lockstep)', 'the mock (lockstep)'),
    Topic('/lockstep/tick', 'rosgraph_msgs/msg/Clock', 's', 'every tick (lockstep)',
          'the mock (lockstep)'),
    Topic('/lockstep/ready', S, '-', 'latched (lockstep)', 'every node (lockstep)'),
    Topic('/lockstep/ack', S, 's (the stamp)', 'per frame (lockstep)',
          'the nodes the mock waits for'),
    Topic('/parameter_events', 'rcl_interfaces/msg/ParameterEvent', '-', 'on change', 'rclpy'),
    Topic('/rosout', 'rcl_interfaces/msg/Log', '-', 'per log line', 'rclpy'),
]

# the robot's shape for a 3-D view (nodekit.shape_node), in every graph
VIEW = [
    Topic('markers', 'visualization_msgs/msg/MarkerArray', 'm (in each marker\'s frame)',
          '30 Hz', 'shape'),
    Topic('/tf', 'tf2_msgs/msg/TFMessage', 'm, quaternion', '30 Hz', 'shape'),
    Topic('/tf_static', 'tf2_msgs/msg/TFMessage', 'm, quaternion', 'latched', 'shape'),
]


def device_state_topics(writers: str) -> list[Topic]:
    """The CRTK pair of every device node (``<node>``: each of them)."""
    return [Topic('<node>/operating_state', STATE, '-',
                  'on change + 1 Hz (a mock: 10 Hz), latched', writers),
            Topic('<node>/state_command', S, '-', 'on command', '')]


def teleop_state_topics(writer: str) -> list[Topic]:
    return [Topic('teleop/current_state', S, '-', 'on change, latched', writer),
            Topic('teleop/state_command', S, '-', 'on command', '')]


def table(robot: str) -> Table:
    return importlib.import_module(ROBOTS[robot].topics).TABLE


def short_type(t: str) -> str:
    return t.split('/')[-1]


def markdown(tab: Table) -> str:
    """The table of a robot's topics its README prints."""
    rows = ['| topic | type | unit | rate | written by |', '|---|---|---|---|---|']
    for t in tab.topics:
        rows.append(f'| `{t.name}` | {short_type(t.type)} | {t.unit} | {t.rate} | '
                    f'{t.writer or "(a user)"} |')
    return '\n'.join(rows)


def mm_units(topics: Iterable[Topic]) -> list[str]:
    """Rows whose unit is a millimetre (none may be)."""
    return [t.name for t in topics if re.search(r'\bmm\b', t.unit)]


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('robot', choices=sorted(ROBOTS))
    print(markdown(table(ap.parse_args(argv).robot)))


if __name__ == '__main__':
    main()
