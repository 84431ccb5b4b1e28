"""The shipped console session, replayed into the ESD graph, reproduces the experiment.

bags/esd_circle_closed_loop holds the console topics of a closed-loop circle session,
recorded in lockstep. The graph runs without its console, in lockstep (mock_arm the clock
master); bag_player plays those topics as a source of the simulation (each message at its
header stamp, shifted to the replay's start) and ends the graph when the session ends; a
recorder keeps the lifter's setpoint and the tracker's measurement, from which the
experiment's error is computed. In lockstep the graph cannot fall behind on a loaded
runner, so the seed's closed-loop figure is the bar.
"""
from pathlib import Path

from esd_robot.experiment import SEED_TABLE, check_setpoint_circle, errors
from esd_robot.launch.esd import graph, parser
from nodekit.launcher import Launcher, recorder

REPO = Path(__file__).resolve().parent.parent
BAG = REPO / 'bags' / 'esd_circle_closed_loop'


def test_replayed_console_session_reproduces_the_circle(tmp_path):
    rec = tmp_path / 'replayed'
    nodes = graph(parser().parse_args(['--mode', 'closed_loop', '--replay', str(BAG), '--no-tissue',
                                       '--until-console-done', '--clock', 'lockstep',
                                       '--real-time-factor', '0']))
    r = recorder('/esd', str(rec), '^/esd/lifter/(configuration/setpoint_js|measured_cp)$')
    r.params['use_sim_time'] = True
    nodes.append(r)
    master = next(n for n in nodes if n.clock_master)
    master.params['lockstep_nodes'] = [*master.params['lockstep_nodes'], r.fqn]
    lines = []
    assert Launcher(nodes, duration_s=180.0, out=lines.append).run() == 0, '\n'.join(lines[-30:])
    t, e, qd, qm = errors(rec, 0.6)
    check_setpoint_circle('replayed', qd, 0.6)     # the experiment's own check
    assert t[-1] - t[0] > 10.0 and len(e) > 400          # most of the two circles measured
    assert float(e.mean()) < SEED_TABLE['closed_loop'][0], f'closed-loop mean {e.mean():.4f} rad'


def test_a_real_time_recording_runs_in_the_graphs_process_and_its_bag_reads(tmp_path):
    """``esd_launch --clock realtime --record BAG`` composes the recorder with the graph
    (launcher.compose_graph: no DDS hop per recorded message); the mock's hardware thread
    hands its messages to the executor's thread (container.Composition.post), so the bag
    written from both is whole: every message reads back, the mock's and the console's."""
    from nodekit.bags.reader import open_bag
    from nodekit.launcher import compose_graph
    bag = tmp_path / 'live'
    nodes = compose_graph(graph(parser().parse_args(
        ['--clock', 'realtime', '--record', str(bag), '--cycles', '100'])))
    assert [n.name for n in nodes] == ['graph']
    assert 'recorder' in [m.name for m in nodes[0].members]
    lines = []
    assert Launcher(nodes, duration_s=10.0, out=lines.append).run() == 0, '\n'.join(lines[-30:])
    counts: dict[str, int] = {}
    with open_bag(bag) as reader:
        for con, _, raw in reader.messages():
            reader.deserialize(raw, con.msgtype)
            counts[con.topic] = counts.get(con.topic, 0) + 1
    for topic in ('/esd/lifter/actuators/measured_js',                 # the hardware thread
                  '/esd/dissector/tracker/markers',
                  '/esd/console/left/measured_cp', '/esd/lifter/actuators/servo_jp'):
        assert counts.get(topic, 0) > 200, (topic, counts)
