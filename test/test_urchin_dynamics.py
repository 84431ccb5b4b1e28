"""urchin_robot.dynamics: a spike's inertia, gravity and Coriolis terms (the script's construction,
eq. 4.3), without ROS."""
import numpy as np

from urchin_robot import dynamics as dyn
from urchin_configurations import random_q

RNG = np.random.default_rng(0)


def test_inertia_is_the_scripts_construction_and_the_printed_d():
    q = random_q(RNG, 50)
    full = dyn.inertia_from_jacobians(q)
    np.testing.assert_allclose(full, np.apply_along_axis(np.diag, -1, dyn.inertia(q)), atol=1e-14)
    q1, q2, q3 = q.T
    printed = np.column_stack([
        0.002 * q3 * np.sin(q2) ** 2 + 8.4e-5 * np.sin(q2) ** 2 + 0.0125 * q3 ** 2
        * np.sin(q2) ** 2 + 2e-15, 0.0125 * q3 ** 2 + 0.002 * q3 + 8.4e-5, np.full(50, 0.05)])
    np.testing.assert_allclose(dyn.inertia(q), printed, rtol=1e-9, atol=1e-14)


def test_gravity_matches_eq_4_3():
    q = random_q(RNG, 50)
    q1, q2, q3 = q.T
    printed = np.column_stack([0.001961 * np.cos(q1) * np.sin(q2) * (125.0 * q3 + 11),
                               0.001961 * np.cos(q2) * np.sin(q1) * (125 * q3 + 11),
                               0.2452 * np.sin(q1) * np.sin(q2)])
    np.testing.assert_allclose(dyn.gravity(q), printed, rtol=5e-4)      # vpa(.., 4) digits


def test_coriolis_from_christoffel_symbols():
    # energy balance: d/dt (qd^T D qd / 2) = qd^T (tau - C qd) with tau = 0, no gravity,
    # i.e. qd^T (D_dot - 2 C) qd = 0 (skew symmetry), and C qd equals the matrix form
    q, qd = random_q(RNG, 30), RNG.normal(0, 1, (30, 3))
    np.testing.assert_allclose(np.einsum('nij,nj->ni', dyn.coriolis_matrix(q, qd), qd),
                               dyn.coriolis_times_qdot(q, qd), atol=1e-14)
    eps = 1e-7
    d_dot = (dyn.inertia(q + eps * qd) - dyn.inertia(q - eps * qd)) / (2 * eps)
    n = np.apply_along_axis(np.diag, -1, d_dot) - 2 * dyn.coriolis_matrix(q, qd)
    np.testing.assert_allclose(n + np.swapaxes(n, -1, -2), 0.0, atol=1e-9)
