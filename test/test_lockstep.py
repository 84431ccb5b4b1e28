"""Lockstep: the result of a simulated run does not depend on how busy the machine is.

The ESD graph in lockstep (mock_arm the clock master), closed loop, a short circle: run
twice on a quiet machine and once with two busy loops beside it, composed in one process
(the experiments' default), and once as the graph deploys, a process per node or container
over DDS (``--separate-processes``); every recorded topic (the console, the setpoints, the tracker
measurements the feedback controller used, /clock) is the same, byte for byte, at every
common stamp (nodekit.bags.compare, which tools/golden.py uses to hold a refactor to the
same runs), and the experiment's error is the same.
"""
import subprocess
import sys

from esd_robot.experiment import errors, run_mode
from nodekit.bags.compare import compare
from nodekit.bags.report import decoded
from nodekit.node import stamp_ns

TOPICS = ['/esd/lifter/measured_cp', '/esd/lifter/configuration/setpoint_js']


def _series(bag):
    s = decoded(bag, TOPICS)
    out = {}
    for t in TOPICS:
        d = {}
        for _, m in s[t]:
            if hasattr(m, 'pose'):
                p, o = m.pose.position, m.pose.orientation
                d[stamp_ns(m.header.stamp)] = (p.x, p.y, p.z, o.x, o.y, o.z, o.w)
            else:
                d[stamp_ns(m.header.stamp)] = tuple(m.position) + tuple(m.velocity)
        out[t] = d
    return out


def _busy_loops(n=2):
    return [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(n)]


def test_a_lockstep_run_is_the_same_on_a_busy_machine(tmp_path):
    bags = [tmp_path / f'run{i}' for i in range(4)]
    for i, bag in enumerate(bags):
        busy = _busy_loops() if i == 2 else []
        try:
            assert run_mode('closed_loop', bag, 0.3, separate_processes=i == 3) == 0
        finally:
            for b in busy:
                b.kill()
    for other in bags[1:]:
        result = compare(bags[0], other)
        assert set(TOPICS) <= set(result), sorted(result)
        for topic, c in result.items():
            # (a state topic's heartbeats before the start are stamped by each run's wall
            # clock: few in common; a stream is held whole)
            assert c.same, (other.name, c)
            assert c.common >= 0.9 * (c.common + c.only_a) or c.common + c.only_a < 20, \
                (other.name, c)
    runs = [_series(b) for b in bags]        # the same, decoded, for the two that matter most
    for t in TOPICS:
        common = set.intersection(*(set(r[t]) for r in runs))
        assert len(common) > 0.9 * len(runs[0][t]) > 100, t
        for stamp in sorted(common):
            assert runs[0][t][stamp] == runs[1][t][stamp] == runs[2][t][stamp] == \
                runs[3][t][stamp], (t, stamp)
    # the same error at every tracker sample the three recordings share (each recording
    # stops at its own wall-clock moment, so the last few samples differ in number)
    e = [dict(zip(*errors(b, 0.6)[:2])) for b in bags]
    shared = sorted(set.intersection(*(set(x) for x in e)))
    assert len(shared) > 0.9 * min(len(x) for x in e) > 50
    for t in shared:
        assert e[0][t] == e[1][t] == e[2][t] == e[3][t], t
    # one time base: every /diagnostics of the graph, the clock master's included, is
    # stamped with simulated time (it was the master's wall clock), in both placements
    for bag in (bags[0], bags[3]):
        diag = decoded(bag, ['/diagnostics'])['/diagnostics']
        masters = [m for _, m in diag if m.status and m.status[0].hardware_id == '/esd/mock_arm']
        assert masters, 'no diagnostics of the clock master recorded'
        assert all(0 <= stamp_ns(m.header.stamp) < 100 * 10**9 for _, m in diag), \
            sorted({stamp_ns(m.header.stamp) // 10**9 for _, m in diag})[-3:]
