"""ESD axis-angle kinematics: maps, inverses and Jacobians, smooth through theta = 0."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from esd_robot import kinematics as k

S = 30.0
RNG = np.random.default_rng(7)


def _configs():
    cfg = [np.zeros(2), np.array([1e-9, 0.0]), np.array([0.0, -1e-9]),
           np.array([7e-10, -7e-10]), np.array([1e-5, 2e-5])]
    for _ in range(30):
        d = RNG.normal(size=2)
        cfg.append(d / np.linalg.norm(d) * RNG.uniform(0.0, k.BEND_LIMIT_RAD))
    return cfg


def _fd(f, theta, h=1e-6):
    return np.column_stack([(f(theta + h * e) - f(theta - h * e)) / (2 * h)
                            for e in np.eye(2)])


@pytest.mark.parametrize('theta', _configs())
def test_jacobians_match_finite_differences(theta):
    np.testing.assert_allclose(k.jacobian_pointing(theta), _fd(k.pointing, theta), atol=1e-8)
    np.testing.assert_allclose(k.jacobian_position(theta, S),
                               _fd(lambda q: k.tip_position(q, S), theta), atol=1e-6)


def test_straight_posture_limits():
    z = np.zeros(2)
    np.testing.assert_allclose(k.pointing(z), [0, 0, 1])
    np.testing.assert_allclose(k.tip_position(z, S, 5.0), [0, 0, S + 5.0])
    np.testing.assert_allclose(k.jacobian_pointing(z), [[0, 1], [-1, 0], [0, 0]])
    for tiny in ([1e-9, 0], [0, 1e-9]):
        assert np.all(np.isfinite(k.jacobian_position(np.array(tiny), S)))


@pytest.mark.parametrize('theta', _configs())
def test_pointing_is_the_rotated_z_axis_and_inverses_round_trip(theta):
    np.testing.assert_allclose(k.rotation(theta).apply([0, 0, 1]), k.pointing(theta), atol=1e-12)
    np.testing.assert_allclose(k.theta_from_pointing(k.pointing(theta)), theta, atol=1e-9)
    np.testing.assert_allclose(k.theta_from_tip(k.tip_position(theta, S), S), theta, atol=1e-9)
    p = k.tip_position(theta, S, d_ins=12.5)
    q, d_ins, ok = k.solve_tip_target(p, S)
    assert ok
    np.testing.assert_allclose(q, theta, atol=1e-8)
    assert d_ins == pytest.approx(12.5, abs=1e-8)


def test_tip_position_matches_integrated_backbone():
    """P(theta) against a numerically integrated constant-curvature backbone."""
    theta = np.array([0.7, -1.1])
    n = 20000
    ds = S / n
    p = np.zeros(3)
    for i in range(n):
        p += Rotation.from_rotvec(np.array([theta[0], theta[1], 0.0]) * ((i + 0.5) / n)).apply(
            [0, 0, ds])
    np.testing.assert_allclose(k.tip_position(theta, S), p, atol=1e-6)


def test_unreachable_target_is_held_at_the_boundary():
    far = np.array([S, 0.0, 10.0])
    q, d_ins, ok = k.solve_tip_target(far, S)
    assert not ok
    assert np.hypot(*q) == pytest.approx(k.BEND_LIMIT_RAD)
    assert k.tip_position(q, S, d_ins)[0] == pytest.approx(k.radial_reach(k.BEND_LIMIT_RAD, S))
    c, inside = k.clamp_bend(np.array([3.0, 0.0]))
    assert not inside and np.hypot(*c) == pytest.approx(k.BEND_LIMIT_RAD)
