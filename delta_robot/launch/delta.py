"""Launch script of the Delta graph (namespace /delta): trajectory, ik, servo drive, encoder
driver, force driver, fk and the mock hardware. The mock and the drive chain share one process
(``drive``: as ros2_control runs its hardware interfaces in the controller manager's process;
the valve commands at 1 kHz are a call, not a DDS delivery), each still its own node;
``--mock-apart`` gives the mock its own process (the valve controller's watchdog against a
dying drive process: tools/fault_injection.py), ``--no-compose`` every node its own.

    python -m delta_robot.launch.delta [--mode tracking|repeatability|hold|teleop]
        [--trajectories NAME ...] [--cycles N] [--payload KG] [--record BAG]
        [--until-done] [--duration S] [--port DEV] [--console scripted|keyboard]
        [--clock realtime|lockstep] [--real-time-factor F] [--no-compose]

``--mode teleop`` adds the ESD master console (esd_robot master_console, in /delta) and the
platform follows its left Omega.7 (``--console keyboard`` for a person at the terminal).

``--port DEV`` drives a real converter board: no mock hardware is started and the encoder
driver reads DEV.
"""
from __future__ import annotations

import argparse
import sys

from nodekit.launcher import (NodeSpec, apply_clock, config_path, container, viewer,
                              launch_argparser, launch_main, node_factory, recorder)

NS = '/delta'


def graph(args) -> list[NodeSpec]:
    node = node_factory('delta_robot', NS, [config_path('delta.yaml')])

    traj = {'mode': args.mode, 'exit_when_done': args.until_done}
    if args.trajectories:
        traj['trajectories'] = args.trajectories
    if args.cycles is not None:
        traj['cycles'] = args.cycles
    if args.periods is not None:
        traj['periods'] = args.periods
    enc = {'port': args.port} if args.port else {}
    drive = [node('encoder_driver', params=enc), node('ik'), node('servo_drive'),
             node('force_driver'), node('fk')]
    mock = [] if args.port else [node('mock_delta', params={'payload_kg': args.payload},
                                      clock_master=True)]
    # the drive loop, what feeds it and the hardware it commands in one process (in-process
    # delivery between them, each still its own node): the CPU budget (delta_robot/README.md,
    # Performance)
    if not args.compose:
        nodes = mock + drive
    elif args.mock_apart:
        nodes = mock + [container('drive', drive)]
    else:
        nodes = [container('drive', mock + drive)]
    nodes += [node('trajectory', params=traj, exit_ends_graph=args.until_done)]
    if args.mode == 'teleop':
        # the console's devices sampled at the trajectory's 100 Hz: a 500 Hz console would
        # take the CPU the drives' loop needs on a two-core machine (README)
        keyboard = args.console == 'keyboard'    # its q ends the session
        nodes.append(NodeSpec('master_console', 'console.nodes.master_console', namespace=NS,
                              params={'source': args.console, 'rate_hz': 100.0,
                                      'motion': args.motion, 'cycles': 1000.0,
                                      'frame_parent': 'delta_base'},
                              terminal=keyboard, exit_ends_graph=keyboard,
                              required=False, respawn=True))
    nodes += viewer(NS, node, args)
    if args.record:
        nodes.append(recorder(NS, args.record, args.record_regex))
    apply_clock(nodes, clock_of(args), args.real_time_factor)
    return nodes


def clock_of(args) -> str:
    """The graph's clock: as asked, else lockstep for a program or a scripted console with
    the mock, real time with a person at the keyboard or a real converter board."""
    if args.clock:
        if args.clock == 'lockstep' and args.port:
            raise SystemExit(f'--clock lockstep drives the mock hardware; a real converter '
                             f'({args.port}) runs in real time: drop --clock or --port')
        return args.clock
    return 'realtime' if args.port or args.console == 'keyboard' else 'lockstep'


def parser():
    p = launch_argparser(__doc__.splitlines()[0])
    p.add_argument('--mode', choices=('tracking', 'repeatability', 'hold', 'teleop'),
                   default='tracking')
    p.add_argument('--console', choices=('scripted', 'keyboard'), default='scripted',
                   help='teleop: where the Omega.7 hands come from')
    p.add_argument('--motion', choices=('circle', 'figure8', 'hold'), default='circle',
                   help='teleop: the scripted hand motion')
    p.add_argument('--trajectories', nargs='+', default=None)
    p.add_argument('--periods', type=float, default=None)
    p.add_argument('--cycles', type=int, default=None)
    p.add_argument('--payload', type=float, default=0.0, help='kg on the platform')
    p.add_argument('--port', default=None, help='serial port of a real converter board')
    p.add_argument('--record', default=None, help='record /delta topics into this bag')
    p.add_argument('--record-regex', default=f'^{NS}/(setpoint_cp|measured_cp|trajectory/.*|'
                   'actuators/.*|valves/.*|muscles/.*)$')
    p.add_argument('--until-done', action='store_true', help='end with the trajectory program')
    p.add_argument('--compose', action=argparse.BooleanOptionalAction, default=True,
                   help='real time: mock_delta, encoder_driver, ik, servo_drive, force_driver '
                   'and fk in one process; lockstep, or recording (--record): the whole graph '
                   'but the Foxglove bridge (default; --no-compose: each its own)')
    p.add_argument('--mock-apart', action='store_true',
                   help='real time, composed: the mock hardware in a process of its own')
    return p


def main(argv=None) -> int:
    return launch_main(graph, parser(), argv)


if __name__ == '__main__':
    sys.exit(main())
