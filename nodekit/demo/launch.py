"""Launch script of the demo graph: demo_device and demo_monitor in namespace /demo."""
import sys

from nodekit.launcher import NodeSpec, config_path, launch_argparser, launch_main


def graph(args) -> list[NodeSpec]:
    params = [config_path('demo.yaml')]
    return [
        NodeSpec('device', 'nodekit.demo.device', namespace='/demo', params_files=params),
        NodeSpec('monitor', 'nodekit.demo.monitor', namespace='/demo', params_files=params,
                 params={'run_s': args.run_s}, exit_ends_graph=args.run_s > 0),
    ]


def main(argv=None) -> int:
    parser = launch_argparser(__doc__)
    parser.add_argument('--run-s', type=float, default=0.0,
                        help='let the monitor finish after this many seconds')
    return launch_main(graph, parser, argv)


if __name__ == '__main__':
    sys.exit(main())
