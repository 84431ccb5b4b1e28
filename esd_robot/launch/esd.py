"""Launch script of the ESD graph (namespace /esd): console, teleop, ik, feedback controller,
servo drive, tracker driver and mock hardware, each its own process.

    python -m esd_robot.launch.esd [--mode open_loop|closed_loop] [--console keyboard]
        [--replay BAG] [--record BAG] [--until-console-done] [--duration S]

``--replay BAG`` replaces the master console by bag_player playing the bag's console topics;
``--record BAG`` adds bag_recorder on every /esd topic.
"""
from __future__ import annotations

import sys

from nodekit.launcher import (NodeSpec, config_path, launch_argparser, launch_main,
                              node_factory, recorder)

NS = '/esd'
# what the master console publishes: a console session in a bag is these topics
CONSOLE_TOPICS = [f'{NS}/console/{h}/{t}' for h in ('left', 'right')
                  for t in ('measured_cp', 'gripper/measured_js')] + [
    f'{NS}/console/clutch', f'{NS}/console/operator_present']


def graph(args) -> list[NodeSpec]:
    node = node_factory('esd_robot', NS, [config_path('esd.yaml')])

    nodes = [
        node('mock_arm'),
        node('tracker_driver'),
        node('servo_drive'),
        node('feedback_controller', params={'mode': args.mode}),
        node('ik'),
        node('teleop'),
    ]
    console_params = {'source': args.console, 'exit_when_done': args.until_console_done}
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
        nodes.append(node('master_console', params=console_params, terminal=keyboard,
                          exit_ends_graph=args.until_console_done or keyboard))
    if args.record:
        nodes.append(recorder(NS, args.record, f'^{NS}/'))
    return nodes


def parser():
    p = launch_argparser(__doc__.splitlines()[0])
    p.add_argument('--mode', choices=('open_loop', 'closed_loop'), default='closed_loop')
    p.add_argument('--console', choices=('scripted', 'keyboard'), default='scripted')
    p.add_argument('--motion', choices=('circle', 'figure8', 'hold'), default=None)
    p.add_argument('--cycles', type=float, default=None)
    p.add_argument('--replay', default=None, help='console bag to replay instead of the console')
    p.add_argument('--record', default=None, help='record every /esd topic into this bag')
    p.add_argument('--until-console-done', action='store_true',
                   help='end the graph when the scripted console (or the replay) ends')
    return p


def main(argv=None) -> int:
    return launch_main(graph, parser(), argv)


if __name__ == '__main__':
    sys.exit(main())
