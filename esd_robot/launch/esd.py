"""Launch script of the ESD graph (namespace /esd): console, teleop, ik, feedback controller,
servo drive, tracker driver and mock hardware, each its own process.

    python -m esd_robot.launch.esd [--mode open_loop|closed_loop] [--console keyboard]
        [--replay BAG] [--record BAG] [--until-console-done] [--duration S]
        [--clock realtime|lockstep] [--real-time-factor F]

``--replay BAG`` replaces the master console by bag_player playing the bag's console topics;
``--record BAG`` adds bag_recorder on every /esd topic (and /clock). The scripted console
runs in lockstep by default (mock_arm the clock master: docs/time.md), the keyboard
console in real time.
"""
from __future__ import annotations

import argparse
import sys

from nodekit.launcher import (NodeSpec, apply_clock, config_path, container, viewer,
                              launch_argparser, launch_main, node_factory, recorder)

NS = '/esd'
# what the master console publishes: a console session in a bag is these topics
CONSOLE_TOPICS = [f'{NS}/console/{h}/{t}' for h in ('left', 'right')
                  for t in ('measured_cp', 'gripper/measured_js')] + [
    f'{NS}/console/clutch', f'{NS}/console/operator_present']


TISSUE_N_PER_MM = 0.5       # the tissue the arms' tips press into (--no-tissue: free space)
GRASP_N_PER_RAD = 20.0      # the fold of it the lifter's jaws hold


def graph(args) -> list[NodeSpec]:
    node = node_factory('esd_robot', NS, [config_path('esd.yaml')])
    console = node_factory('console', NS, [config_path('esd.yaml')])     # the Omega.7 pair

    control = [node('tracker_driver'), node('teleop'), node('ik'),
               node('feedback_controller', params={'mode': args.mode}), node('servo_drive')]
    nodes = [node('mock_arm', clock_master=True, params={
        'tissue_stiffness_n_per_mm': TISSUE_N_PER_MM if args.tissue else 0.0,
        'grasp_stiffness_n_per_rad': GRASP_N_PER_RAD if args.tissue else 0.0})]
    # the console chain, the tracker's and the drive in one process (in-process delivery
    # between them, each still its own node): the CPU budget of the 200 Hz chains (README)
    nodes += [container('control', control)] if args.compose else control
    console_params = {'source': args.console, 'exit_when_done': args.until_console_done,
                      'frame_parent': 'esd_base'}
    if args.motion:
        console_params['motion'] = args.motion
    if args.cycles is not None:
        console_params['cycles'] = args.cycles
    if args.replay:
        nodes.append(NodeSpec('console_replay', 'nodekit.bags.player', namespace=NS,
                              params={'bag': args.replay, 'delay_s': 1.0, 'restamp': True,
                                      'wait_for_subscribers': 1,
                                      'topics': CONSOLE_TOPICS},
                              exit_ends_graph=args.until_console_done))
    else:
        keyboard = args.console == 'keyboard'        # its q ends the session
        # the console respawns (the teleop re-engages only with the operator: README,
        # Faults), but not an experiment's script (its death fails the experiment)
        nodes.append(console('master_console', params=console_params, terminal=keyboard,
                             exit_ends_graph=args.until_console_done or keyboard,
                             required=args.until_console_done,
                             respawn=not args.until_console_done))
    nodes += viewer(NS, node, args)
    if args.record:
        nodes.append(recorder(NS, args.record, f'^({NS}/.*|/clock|/tf|/tf_static)$'))
    apply_clock(nodes, clock_of(args), args.real_time_factor)
    return nodes


def clock_of(args) -> str:
    """The graph's clock: as asked, else real time with a person at the keyboard."""
    if args.clock:
        return args.clock
    return 'realtime' if args.console == 'keyboard' and not args.replay else 'lockstep'


def parser():
    p = launch_argparser(__doc__.splitlines()[0])
    p.add_argument('--mode', choices=('open_loop', 'closed_loop'), default='closed_loop')
    p.add_argument('--console', choices=('scripted', 'keyboard'), default='scripted')
    p.add_argument('--motion', choices=('circle', 'figure8', 'hold'), default=None)
    p.add_argument('--cycles', type=float, default=None)
    p.add_argument('--tissue', action=argparse.BooleanOptionalAction, default=True,
                   help='a tissue surface before each arm (mock_arm: the lifter\'s circle '
                   'touches it, the dissector\'s press pushes into it; the lifter\'s jaws hold '
                   'a fold of it; the force feedback renders both); --no-tissue: free space, '
                   'as the seed\'s circle')
    p.add_argument('--replay', default=None, help='console bag to replay instead of the console')
    p.add_argument('--record', default=None, help='record every /esd topic into this bag')
    p.add_argument('--until-console-done', action='store_true',
                   help='end the graph when the scripted console (or the replay) ends')
    p.add_argument('--compose', action=argparse.BooleanOptionalAction, default=True,
                   help='real time: tracker_driver, teleop, ik, feedback_controller and '
                   'servo_drive in one process; lockstep, or recording (--record): the '
                   'whole graph but the Foxglove bridge (default; --no-compose: each its '
                   'own)')
    return p


def main(argv=None) -> int:
    return launch_main(graph, parser(), argv)


if __name__ == '__main__':
    sys.exit(main())
