"""Every topic of every running graph is in its robot's table (nodekit.topic_table) with the
type the table says, no topic carries millimetres, and each robot's README prints its table."""
import time
from pathlib import Path

import pytest

from nodekit.robots import ROBOTS
from nodekit.testing import graph_running
from nodekit.topic_table import markdown, mm_units, table

ROOT = Path(__file__).resolve().parent.parent
LAUNCH = {'esd': ('--clock', 'lockstep'), 'delta': ('--clock', 'lockstep', '--mode', 'teleop'),
          'urchin': ('--clock', 'lockstep')}


@pytest.mark.parametrize('robot', sorted(ROBOTS))
def test_tables_are_si_and_in_the_readme(robot):
    tab = table(robot)
    assert not mm_units(tab.topics), f'{robot}: topics in mm: {mm_units(tab.topics)}'
    readme = ROOT / f'{robot}_robot' / 'README.md'
    assert markdown(tab) in readme.read_text(), \
        f'{readme}: the topic table is not `python -m nodekit.topic_table {robot}`'


def _topics(node, seconds: float, namespace: str) -> dict[str, list[str]]:
    """The graph's topics once the list has stopped growing for 5 s after the first node in
    ``namespace`` appeared (at most ``seconds``: a graph slow to start is not taken for a
    graph with no topics; a topic of the namespace alone could be another test's reader)."""
    t_end, last, since = time.monotonic() + seconds, None, time.monotonic()
    while time.monotonic() < t_end:
        now = dict(node.get_topic_names_and_types())
        up = any(ns == namespace for _, ns in node.get_node_names_and_namespaces())
        if now != last or not up:
            last, since = now, time.monotonic()
        elif time.monotonic() - since > 5.0:
            break
        time.sleep(0.5)
    return last or {}


@pytest.mark.parametrize('robot', sorted(ROBOTS))
def test_every_running_topic_is_in_the_table(node, robot):
    nodes = ROBOTS[robot].graph(*LAUNCH[robot])
    tab = table(robot)
    known = tab.expanded()
    with graph_running(nodes):
        running = _topics(node, 90.0, tab.namespace)
    ours = {n: t for n, t in running.items()
            if n.startswith(tab.namespace + '/') or n in known}
    assert len(ours) > 10, f'{robot}: the graph did not come up: {sorted(running)}'
    missing = sorted(n for n in ours if n not in known)
    assert not missing, f'{robot}: topics not in {ROBOTS[robot].topics}: {missing}'
    wrong = {n: (t, known[n].type) for n, t in ours.items() if known[n].type not in t}
    assert not wrong, f'{robot}: topics of another type than the table says: {wrong}'
    print(f'{robot}: {len(ours)} topics, all in the table')
