"""Launch script of the sea-urchin graph (namespace /urchin): master console, gait, ik,
controller, encoder driver and the mock hardware, each its own process.

    python -m urchin_robot.launch.urchin [--controller pid|stiffness] [--console keyboard]
        [--script "10 0.004 0" ...] [--record BAG] [--until-console-done] [--duration S]
        [--clock realtime|lockstep] [--real-time-factor F] [--no-compose]

The scripted console runs in lockstep by default (mock_urchin the clock master), the
keyboard console in real time.
"""
from __future__ import annotations

import argparse
import sys

from nodekit.launcher import (NodeSpec, apply_clock, config_path, container, viewer,
                              launch_argparser, launch_main, node_factory, recorder)

NS = '/urchin'


def graph(args) -> list[NodeSpec]:
    node = node_factory('urchin_robot', NS, [config_path('urchin.yaml')])

    console = {'source': args.console, 'exit_when_done': args.until_console_done}
    if args.script:
        console['script'] = args.script
    control = [node('encoder_driver'), node('controller', params={'mode': args.controller}),
               node('ik'), node('gait')]
    nodes = [node('mock_urchin', clock_master=True)]
    # the sensors' and the walk's consumers in one process (in-process delivery between
    # them, each still its own node): the CPU budget (urchin_robot/README.md, Performance)
    nodes += [container('control', control)] if args.compose else control
    nodes.append(node('master_console', params=console, terminal=args.console == 'keyboard',
                      exit_ends_graph=args.until_console_done or args.console == 'keyboard',
                      required=args.until_console_done, respawn=not args.until_console_done))
    nodes += viewer(NS, node, args)
    if args.record:
        nodes.append(recorder(NS, args.record, args.record_regex))
    apply_clock(nodes, args.clock or ('realtime' if args.console == 'keyboard' else 'lockstep'),
                args.real_time_factor)
    return nodes


def parser():
    p = launch_argparser(__doc__.splitlines()[0])
    p.add_argument('--controller', choices=('pid', 'stiffness'), default='pid')
    p.add_argument('--console', choices=('scripted', 'keyboard'), default='scripted')
    p.add_argument('--script', nargs='+', default=None, help='"duration speed heading_deg"')
    p.add_argument('--record', default=None)
    p.add_argument('--record-regex', default=f'^{NS}/(cmd_vel|setpoint_js|measured_js|odom)$')
    p.add_argument('--until-console-done', action='store_true')
    p.add_argument('--compose', action=argparse.BooleanOptionalAction, default=True,
                   help='real time: encoder_driver, controller, ik and gait in one '
                   'process; lockstep, or recording (--record): the whole graph but the '
                   'Foxglove bridge (default; --no-compose: each its own)')
    return p


def main(argv=None) -> int:
    return launch_main(graph, parser(), argv)


if __name__ == '__main__':
    sys.exit(main())
