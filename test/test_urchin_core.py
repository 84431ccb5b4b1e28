"""Sea-urchin core without ROS: kinematics, Jacobians, dynamics, gait, controllers, plant."""
import math

import numpy as np
import pytest

from urchin_robot import dynamics as dyn
from urchin_robot.controller import Pid, PidGains, Stiffness, StiffnessGains
from urchin_robot.gait import FootCycle, FootProfile, GaitScheduler
from urchin_robot.kinematics import (D3_LIMITS, contact, contact_jacobian, cylinder_tip,
                                     ik, spike_frames)
from urchin_robot.plant import PlantParams, SpikePlant
from urchin_robot.rolling import RollParams, kick

RNG = np.random.default_rng(0)


def random_q(n):
    return np.column_stack([RNG.uniform(-1.2, 1.2, n), RNG.uniform(0.3, 2.5, n),
                            RNG.uniform(*D3_LIMITS, n)])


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
    q = random_q(20)
    for qi, tip in zip(q, cylinder_tip(q)):
        c1, s1, c2, s2 = math.cos(qi[0]), math.sin(qi[0]), math.cos(qi[1]), math.sin(qi[1])
        a01 = np.array([[c1, 0, s1, 0], [s1, 0, -c1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
        a12 = np.array([[c2, 0, s2, 0], [s2, 0, -c2, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
        a23 = np.eye(4)
        a23[2, 3] = qi[2] + 0.04
        np.testing.assert_allclose((a01 @ a12 @ a23)[:3, 3], tip, atol=1e-12)


@pytest.mark.parametrize('r,k', [(0.04, 0.04), (0.005, 0.04)])
def test_ik_round_trip(r, k):
    q = random_q(200)
    back, ok = ik(contact(q, r, k), r, k)
    assert ok.all()
    np.testing.assert_allclose(back, q, atol=1e-10)


def test_ik_limits():
    x = contact(np.array([[0.3, 1.2, 0.02]]))
    far = x * 3
    assert ik(x)[1].all() and not ik(far)[1].any()


def test_contact_jacobian_is_the_derivative_of_fk():
    q = random_q(50)
    jac = contact_jacobian(q)
    eps = 1e-7
    for j in range(3):
        dq = np.zeros(3)
        dq[j] = eps
        fd = (contact(q + dq) - contact(q - dq)) / (2 * eps)
        np.testing.assert_allclose(jac[..., j], fd, atol=1e-8)


def test_inertia_is_the_scripts_construction_and_the_printed_d():
    q = random_q(50)
    full = dyn.inertia_from_jacobians(q)
    np.testing.assert_allclose(full, np.apply_along_axis(np.diag, -1, dyn.inertia(q)), atol=1e-14)
    q1, q2, q3 = q.T
    printed = np.column_stack([
        0.002 * q3 * np.sin(q2) ** 2 + 8.4e-5 * np.sin(q2) ** 2 + 0.0125 * q3 ** 2
        * np.sin(q2) ** 2 + 2e-15, 0.0125 * q3 ** 2 + 0.002 * q3 + 8.4e-5, np.full(50, 0.05)])
    np.testing.assert_allclose(dyn.inertia(q), printed, rtol=1e-9, atol=1e-14)


def test_gravity_matches_eq_4_3():
    q = random_q(50)
    q1, q2, q3 = q.T
    printed = np.column_stack([0.001961 * np.cos(q1) * np.sin(q2) * (125.0 * q3 + 11),
                               0.001961 * np.cos(q2) * np.sin(q1) * (125 * q3 + 11),
                               0.2452 * np.sin(q1) * np.sin(q2)])
    np.testing.assert_allclose(dyn.gravity(q), printed, rtol=5e-4)      # vpa(.., 4) digits


def test_coriolis_from_christoffel_symbols():
    # energy balance: d/dt (qd^T D qd / 2) = qd^T (tau - C qd) with tau = 0, no gravity,
    # i.e. qd^T (D_dot - 2 C) qd = 0 (skew symmetry), and C qd equals the matrix form
    q, qd = random_q(30), RNG.normal(0, 1, (30, 3))
    np.testing.assert_allclose(np.einsum('nij,nj->ni', dyn.coriolis_matrix(q, qd), qd),
                               dyn.coriolis_times_qdot(q, qd), atol=1e-14)
    eps = 1e-7
    d_dot = (dyn.inertia(q + eps * qd) - dyn.inertia(q - eps * qd)) / (2 * eps)
    n = np.apply_along_axis(np.diag, -1, d_dot) - 2 * dyn.coriolis_matrix(q, qd)
    np.testing.assert_allclose(n + np.swapaxes(n, -1, -2), 0.0, atol=1e-9)


def test_foot_profile_is_continuous_at_every_switch():
    c = FootCycle()
    prof = FootProfile(c)
    for t in (0.0, c.t_stance, c.t_stance + c.t_lift, c.period):
        a, b = prof.at(t - 1e-7), prof.at(t + 1e-7)
        for u, v in ((a[0], b[0]), (a[1], b[1])):
            np.testing.assert_allclose(u, v, atol=1e-5)
    (s, sd, _), (y, yd, _), stance = prof.at(1.0)
    assert stance and sd == pytest.approx(-c.stroke / c.t_stance)
    (_, _, _), (y, yd, _), _ = prof.at(c.t_stance + c.t_lift)
    assert y == pytest.approx(c.y_lift) and yd == pytest.approx(c.y_lift_velocity)


def test_gait_keeps_three_in_stance_and_targets_reachable():
    cyc = FootCycle(stroke=0.026, t_stance=6.5, t_transfer=6.5, t_lift=3.25, x0=0.10,
                    y_lift_velocity=0.0)
    for heading in np.linspace(0, 2 * np.pi, 7):
        g = GaitScheduler(cyc, 0.1)
        for k in range(int(2 * cyc.period / 0.02)):
            speed = cyc.speed if k < 800 else 0.0
            t, v, st = g.step(0.02, speed, heading)
            assert st[:6].sum() >= 3
            assert ik(t)[1].all()
        assert st.all()          # stopped: everything in stance
    with pytest.raises(ValueError, match=r'= 0\.23: on average 1\.4 of the six'):
        GaitScheduler(FootCycle(), 0.1)         # the seed's 3 s / 10 s: duty factor 0.23


def test_controllers_clamp_and_stiffness_is_soft_in_y():
    lim = np.array([5.0, 5.0, 200.0])
    pid = Pid(PidGains(), lim)
    q = np.tile([0.3, 1.2, 0.02], (12, 1))
    tau = pid(0.004, q + 1.0, np.zeros((12, 3)), q, np.zeros((12, 3)))
    assert np.all(np.abs(tau) <= lim)
    st = Stiffness(StiffnessGains(), lim, 0.04, 0.04)
    k = st.joint_stiffness(q[:1])[0]
    jac = contact_jacobian(q[:1])[0]
    cart = np.linalg.inv(jac).T @ k @ np.linalg.inv(jac)     # back to Cartesian: K_px
    np.testing.assert_allclose(np.diag(cart), [2000.0, 200.0, 2000.0], rtol=1e-9)


def test_plant_walks_and_stiffness_complies_in_y():
    cyc = FootCycle(stroke=0.026, t_stance=6.5, t_transfer=6.5, t_lift=3.25, x0=0.10,
                    y_lift_velocity=0.0)
    out = {}
    for kind in ('pid', 'stiffness'):
        g = GaitScheduler(cyc, 0.1)
        pp = PlantParams()
        t, _, _ = g.step(0.0, 0.0, 0.0)
        q0, _ = ik(t)
        plant = SpikePlant(pp, q0, 0.001)
        law = (Pid(PidGains(), pp.torque_limit) if kind == 'pid'
               else Stiffness(StiffnessGains(), pp.torque_limit, pp.r, pp.k))
        prev, dy = q0, []
        for k in range(int(8.0 / 0.004)):
            t, _, st = g.step(0.004, cyc.speed, 0.0)
            qd, _ = ik(t)
            tau = law(0.004, qd, (qd - prev) / 0.004, plant.q, plant.qd)
            prev = qd
            for _ in range(4):
                plant.step(tau)
            if k * 0.004 > 2:
                dy.append(np.abs(contact(plant.q[:6])[:, 1] - t[:6, 1])[st[:6]].mean())
        out[kind] = (np.mean(dy), plant.odometry[0])
    assert out['stiffness'][0] > 2 * out['pid'][0]
    assert out['pid'][1] > 0.005 and out['stiffness'][1] > 0.005      # both walk forward


def test_rolling_kick_rolls_the_body():
    t, s = kick(RollParams(), force=20.0)
    assert s[-1, 2] == pytest.approx(0.04, abs=1e-6)       # ends at full extension
    assert s[-1, 3] > 0
    _, s0 = kick(RollParams(), force=0.0, duration=0.1)
    assert s0[-1, 2] < 0.04                                # no force: no kick


def test_the_thesis_spike_trajectory_is_the_appendix_scripts():
    """urchin_robot.spike_experiment: the script's boundary conditions (Table 2.2 as the script
    sets them: y at t_h = 4.2 cm arriving at 2 cm/s, z from -1.5 to +1.5 cm over t_f, 3 s of
    support back), x_e = 9 cm, 4 x 1000 samples inside the joint limits, the velocities the
    script's gradient(., 0.02)."""
    from urchin_robot import spike_experiment as se
    t, q, qd = se.script_trajectory()
    assert q.shape == (4000, 3) and t[-1] == pytest.approx(4 * 13.0 - 13.0 + 13.0, abs=1e-9)
    foot = contact(q[:1000], se.R, se.K)
    # y passes 4.2 cm at t_h rising at 2 cm/s (the script's top is later: 6.4 cm at 6.9 s)
    assert np.interp(se.T_H, t[:500], foot[:500, 1]) == pytest.approx(4.2e-2, abs=1e-5)
    assert np.interp(se.T_H, t[:500], np.gradient(foot[:500, 1], t[:500])) == \
        pytest.approx(2e-2, abs=2e-4)
    np.testing.assert_allclose(foot[[0, 499, 999], 2], [-1.5e-2, 1.5e-2, -1.5e-2], atol=1e-9)
    np.testing.assert_allclose(foot[:, 0], 9e-2, atol=1e-9)
    np.testing.assert_allclose(np.gradient(q[:1000], 0.02, axis=0), qd[:1000])


def test_the_thesis_spike_tracks_under_both_controllers():
    """The first two seconds of the single-spike run: both controllers follow the script's
    trajectory on the script's links (continuous, stiff integration)."""
    from urchin_robot.spike_experiment import simulate
    for controller, limit in (('pid', 0.01), ('stiffness', 0.05)):
        run = simulate(controller, t_end=2.0)
        e = run.errors()
        assert e['theta_1']['max'] < limit and e['d_3']['max'] < 1e-3, (controller, e)
