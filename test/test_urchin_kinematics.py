"""urchin_robot.kinematics: a spike's frames, forward and inverse kinematics, limits and the
contact Jacobian (Table 1.1, eq. 1.4), without ROS."""
import math

import numpy as np
import pytest

from urchin_robot.kinematics import contact, contact_jacobian, cylinder_tip, ik, spike_frames
from urchin_configurations import random_q

RNG = np.random.default_rng(0)


def test_spike_frames_follow_table_1_1():
    f = spike_frames(0.1)
    assert f.shape == (12, 4, 4)
    # lower spikes on z_b = -r_s/2, upper on +r_s/2, all on the shell of radius r_s
    np.testing.assert_allclose(f[:6, 2, 3], -0.05)
    np.testing.assert_allclose(f[6:, 2, 3], 0.05)
    np.testing.assert_allclose(np.linalg.norm(f[:, :3, 3], axis=1), 0.1)
    np.testing.assert_allclose(np.degrees(np.arctan2(f[:6, 1, 3], f[:6, 0, 3])) % 360,
                               [0, 60, 120, 180, 240, 300], atol=1e-9)
    np.testing.assert_allclose(f[:, :3, 1], np.tile([0, 0, -1.0], (12, 1)), atol=1e-12)  # y down


def test_fk_matches_eq_1_4():
    q = random_q(RNG, 20)
    for qi, tip in zip(q, cylinder_tip(q)):
        c1, s1, c2, s2 = math.cos(qi[0]), math.sin(qi[0]), math.cos(qi[1]), math.sin(qi[1])
        a01 = np.array([[c1, 0, s1, 0], [s1, 0, -c1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
        a12 = np.array([[c2, 0, s2, 0], [s2, 0, -c2, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
        a23 = np.eye(4)
        a23[2, 3] = qi[2] + 0.04
        np.testing.assert_allclose((a01 @ a12 @ a23)[:3, 3], tip, atol=1e-12)


@pytest.mark.parametrize('r,k', [(0.04, 0.04), (0.005, 0.04)])
def test_ik_round_trip(r, k):
    q = random_q(RNG, 200)
    back, ok = ik(contact(q, r, k), r, k)
    assert ok.all()
    np.testing.assert_allclose(back, q, atol=1e-10)


def test_ik_limits():
    x = contact(np.array([[0.3, 1.2, 0.02]]))
    far = x * 3
    assert ik(x)[1].all() and not ik(far)[1].any()


def test_contact_jacobian_is_the_derivative_of_fk():
    q = random_q(RNG, 50)
    jac = contact_jacobian(q)
    eps = 1e-7
    for j in range(3):
        dq = np.zeros(3)
        dq[j] = eps
        fd = (contact(q + dq) - contact(q - dq)) / (2 * eps)
        np.testing.assert_allclose(jac[..., j], fd, atol=1e-8)
