"""One frame of each robot's shape, from its running graph, drawn to a PNG (docs/viewing.md):
what a viewer shows, without Foxglove.

    python tools/render_shapes.py [--robot esd delta urchin] [--out results/shapes]

Each default graph is launched in real time and moves (nodekit.robots: the ESD circle, the
Delta in teleop, the urchin walking); after ``--settle-s`` the latest ``markers`` MarkerArray
and the /tf and /tf_static transforms it needs are taken over DDS and drawn with matplotlib 3-D
(nodekit.shape.render_png): the measured shape solid, the setpoint's ghost translucent.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from nodekit.robots import ROBOTS  # noqa: E402
from nodekit.testing import isolate_dds  # noqa: E402

REPO = Path(__file__).resolve().parent.parent


def grab(robot: str, settle_s: float) -> tuple:
    """(MarkerArray, [TFMessage]) of ``robot``'s running graph after ``settle_s``."""
    import rclpy
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from tf2_msgs.msg import TFMessage
    from visualization_msgs.msg import MarkerArray
    from nodekit.testing import graph_running
    got: dict = {'markers': None, 'tf': {}, 'static': []}
    with graph_running(ROBOTS[robot].moving_graph()):
        node = rclpy.create_node(f'render_{robot}')
        node.create_subscription(MarkerArray, f'/{robot}/markers',
                                 lambda m: got.__setitem__('markers', m), 1)
        node.create_subscription(TFMessage, '/tf', lambda m: got['tf'].update(
            {t.child_frame_id: m for t in m.transforms}), 100)
        node.create_subscription(TFMessage, '/tf_static', got['static'].append, QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL))
        try:
            t_end = time.monotonic() + settle_s + 60.0
            t_first = None
            while time.monotonic() < t_end:
                rclpy.spin_once(node, timeout_sec=0.05)
                if got['markers'] is not None and t_first is None:
                    t_first = time.monotonic()
                if t_first is not None and time.monotonic() - t_first > settle_s:
                    break
        finally:
            node.destroy_node()
    if got['markers'] is None:
        raise RuntimeError(f'{robot}: no markers from the graph')
    return got['markers'], got['static'] + list(got['tf'].values())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--robot', nargs='+', choices=list(ROBOTS), default=list(ROBOTS))
    ap.add_argument('--out', type=Path, default=REPO / 'results' / 'shapes')
    ap.add_argument('--settle-s', type=float, default=3.0)
    args = ap.parse_args(argv)
    isolate_dds()
    import rclpy
    from nodekit.shape import render_png
    rclpy.init()
    try:
        for robot in args.robot:
            markers, tfs = grab(robot, args.settle_s)
            root, title = ROBOTS[robot].tf_root, ROBOTS[robot].title
            unit = (1000.0, 'mm') if robot != 'urchin' else (100.0, 'cm')
            path = args.out / f'{robot}.png'
            render_png(markers, tfs, root, path, title, *unit)
            print(f'{robot}: {len(markers.markers)} markers -> {path}')
    finally:
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
