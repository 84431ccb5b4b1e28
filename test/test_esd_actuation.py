"""esd_robot.actuation: the antagonistic wire pairs, without ROS."""
import numpy as np

from esd_robot.actuation import WireGeometry

D = 2.5                 # wire offset, mm


def test_wire_map_and_jacobian():
    g = WireGeometry(30.0, D)
    th = np.array([0.3, -0.7])
    l = g.wire_lengths(th)
    np.testing.assert_allclose(l[:2] + l[2:], 60.0)            # antagonists sum to 2 s
    np.testing.assert_allclose(g.theta_from_wires(l), th)
    np.testing.assert_allclose(g.jacobian @ g.pair_displacement(th), th)
