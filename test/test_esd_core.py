"""ESD core without ROS: controller, tracker fit, teleop mapping, device models."""
import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from esd_robot import kinematics as kin
from esd_robot import tracker as trk
from esd_robot.actuation import WireGeometry
from console.script import ScriptConfig, master_sample, theta_path
from esd_robot.controller import CLOSED_LOOP, OPEN_LOOP, FeedbackConfig, KinematicFeedback
from esd_robot.devices.optical_tracker import OpticalTracker, TrackerParams
from esd_robot.devices.tendon_sheath import TendonSheath, TendonSheathParams
from esd_robot.teleop_core import ArmTeleop, ForceFeedback, TeleopConfig, tool_setpoints

D = 2.5


def test_wire_map_and_jacobian():
    g = WireGeometry(30.0, D)
    th = np.array([0.3, -0.7])
    l = g.wire_lengths(th)
    np.testing.assert_allclose(l[:2] + l[2:], 60.0)            # antagonists sum to 2 s
    np.testing.assert_allclose(g.theta_from_wires(l), th)
    np.testing.assert_allclose(g.jacobian @ g.pair_displacement(th), th)


def test_open_loop_is_the_inverse_map():
    c = KinematicFeedback(D, FeedbackConfig(), OPEN_LOOP)
    np.testing.assert_allclose(c.update(0.0, [0.2, -0.1], [0, 0]), [0.5, -0.25])


def _plant_run(mode, offset=np.array([0.05, -0.03]), seconds=4.0, dt=0.01, lose_after=None):
    """theta_m = u/d + offset (a constant model error), measured 10 ms late."""
    c = KinematicFeedback(D, FeedbackConfig(gain=8.0, measurement_timeout_s=0.05), mode)
    u = None
    errs, us = [], []
    for k in range(int(seconds / dt)):
        t = k * dt
        theta_d = np.array([0.4, 0.1])
        if u is not None and (lose_after is None or t < lose_after):
            c.measure(t - 0.01, u / D + offset)
        u = c.update(t, theta_d, np.zeros(2))
        us.append(u.copy())
        errs.append(np.linalg.norm(theta_d - (u / D + offset)))
    return np.array(errs), np.array(us)


def test_closed_loop_removes_a_model_error_open_loop_keeps_it():
    e_ol, _ = _plant_run(OPEN_LOOP)
    e_cl, _ = _plant_run(CLOSED_LOOP)
    assert e_ol[-1] == pytest.approx(np.hypot(0.05, 0.03))
    assert e_cl[-1] < 1e-3


def test_tracker_loss_falls_back_without_a_jump():
    e, us = _plant_run(CLOSED_LOOP, lose_after=2.0)
    jumps = np.abs(np.diff(us, axis=0)).max()
    assert jumps < 0.05                      # mm per 10 ms step: no jump at the fallback
    np.testing.assert_allclose(us[-1], us[int(2.2 / 0.01)], atol=1e-9)   # holds, no drift


def test_error_and_rate_saturation():
    c = KinematicFeedback(D, FeedbackConfig(gain=100.0, error_limit_rad=0.1,
                                            rate_limit_mm_s=1.0, measurement_timeout_s=10.0),
                          CLOSED_LOOP)
    c.update(0.0, [0.0, 0.0], [0, 0])
    c.measure(0.0, np.array([-2.0, 0.0]))
    assert np.linalg.norm(c.theta_e) == pytest.approx(0.1)
    u = c.update(0.04, [0.0, 0.0], [0, 0])
    assert np.abs(u).max() == pytest.approx(0.04)          # 1 mm/s for 0.04 s
    u = c.update(1.04, [0.0, 0.0], [0, 0])                 # after a 1 s hold: dt capped
    assert np.abs(u).max() == pytest.approx(0.04 + c.cfg.max_dt_s)


def test_rigid_fit_recovers_pose_with_noise_and_rejects_dropout():
    lay = trk.marker_layout(8.0)
    rot = Rotation.from_rotvec([0.4, -0.2, 0.0])
    p = np.array([3.0, -2.0, 45.0])
    m = trk.markers_world(rot, p, lay)
    q2, p2, rms = trk.fit_pose(m, lay)
    r2 = Rotation.from_quat(q2)
    assert rms < 1e-9 and np.allclose(p2, p) and (r2.inv() * rot).magnitude() < 1e-9
    noisy = m + np.random.default_rng(1).normal(0, 0.05, m.shape)
    q3, _, rms = trk.fit_pose(noisy, lay)
    assert 0 < rms < 0.2 and (Rotation.from_quat(q3).inv() * rot).magnitude() < 0.02
    # the fit is scipy's (align_vectors), whatever the pose
    rng = np.random.default_rng(2)
    for _ in range(200):
        r = Rotation.from_rotvec(rng.normal(size=3) * 1.5)
        mm = trk.markers_world(r, rng.normal(size=3) * 20, lay) + rng.normal(0, 0.05, (3, 3))
        ref, _ = Rotation.align_vectors(mm - mm.mean(0), lay - lay.mean(0))
        assert (Rotation.from_quat(trk.fit_pose(mm, lay)[0]).inv() * ref).magnitude() < 1e-9
    m[1] = np.nan
    assert trk.fit_pose(m, lay) is None
    assert trk.fit_pose(np.zeros((3, 3)), lay) is None


def test_tracker_device_rate_latency_dropout():
    tr = OpticalTracker(TrackerParams(rate_hz=50.0, latency_s=0.02, dropout_prob=1.0,
                                      dropout_s=0.1))
    m = np.zeros((3, 3))
    frames = []
    for k in range(100):
        t = k * 0.001
        if tr.capture_due(t):
            tr.capture(t, m)
        frames += [(t, tc, x) for tc, x in tr.delivered(t)]
    assert [round(tc, 3) for _, tc, _ in frames] == [0.0, 0.02, 0.04, 0.06]
    assert all(t - tc >= 0.02 - 1e-9 for t, tc, _ in frames)
    assert all(np.isnan(x).any() for _, _, x in frames)       # dropout every frame
    with pytest.raises(ValueError):
        OpticalTracker(TrackerParams(rate_hz=120.0))


def test_tendon_sheath_hysteresis_widens_with_the_sheath_and_the_bend():
    """The friction-stretched half-width b = c (T_pre + k |theta|) (exp(mu Phi) - 1): the play
    operator's width, wider on a more curved sheath and at a larger bend."""
    p = TendonSheathParams(stick_excess=0.0, gain=1.0, tau_s=0.0, section_n_per_rad=0.0)
    b = p.half_width_mm(0.0, p.friction)
    assert b == pytest.approx(p.compliance_mm_per_n * p.pretension_n
                              * math.expm1(p.friction * p.sheath_bend_rad))
    ts = TendonSheath([p], d_mm=2.5)
    assert ts.step(0.001, [0.5 * b])[0] == pytest.approx(0.0)          # inside the play
    assert ts.step(0.001, [1.0])[0] == pytest.approx(1.0 - b)
    assert ts.step(0.001, [1.0 - b])[0] == pytest.approx(1.0 - b)      # reversal: slack
    assert ts.step(0.001, [0.0])[0] == pytest.approx(b)
    curved = dataclasses.replace(p, sheath_bend_rad=2.0 * p.sheath_bend_rad)
    assert curved.half_width_mm(0.0, p.friction) > 2.0 * b              # capstan: exponential
    loaded = dataclasses.replace(p, section_n_per_rad=3.0)
    assert loaded.half_width_mm(0.6, p.friction) > loaded.half_width_mm(0.0, p.friction)


def test_tendon_sheath_sticks_after_a_reversal_and_slips_with_a_jump():
    """Static friction above the sliding one: after a reversal the distal end stays until the
    static width is exceeded, then jumps onto the sliding width."""
    p = TendonSheathParams(stick_excess=1.0, stick_spread=0.0, gain=1.0, tau_s=0.0,
                           section_n_per_rad=0.0)
    b, bs = p.half_width_mm(0.0, p.friction), p.half_width_mm(0.0, 2.0 * p.friction)
    ts = TendonSheath([p], d_mm=2.5)
    x = np.linspace(0.0, 1.0, 1001)
    out = [ts.step(0.001, [v])[0] for v in x]
    assert out[-1] == pytest.approx(1.0 - b)
    first = x[np.argmax(np.array(out) != 0.0)]
    assert first == pytest.approx(bs, abs=2e-3)                        # stuck up to b_s
    assert max(np.diff(out)) == pytest.approx(bs - b, abs=2e-3)        # then the jump
    assert ts.slips == 1
    down = [ts.step(0.001, [v])[0] for v in x[::-1]]                   # reversal: sticks again
    assert down[-1] == pytest.approx(b) and ts.slips == 2


def _teleop():
    return ArmTeleop(TeleopConfig(scale=0.5, rate_hz=500.0), 30.0, 20.0)


def test_teleop_engages_without_jump_and_recentres_after_clutch():
    t = _teleop()
    home = t.arm.copy()
    out = t.update(np.array([40.0, 0, 0]), 0.0, 0.0, follow=True)
    np.testing.assert_allclose(out.target_mm, home)           # engaged far away: no jump
    for _ in range(500):
        out = t.update(np.array([42.0, 0, 0]), 0.0, 0.0, True)
    np.testing.assert_allclose(out.target_mm - home, [1.0, 0, 0], atol=1e-3)  # 0.5 x 2 mm
    moved = out.target_mm.copy()
    for _ in range(10):                       # not following (clutch): hand moves, arm holds
        out = t.update(np.array([10.0, 5.0, 0]), 0.0, 0.0, False)
    assert not out.engaged
    out = t.update(np.array([10.0, 5.0, 0]), 0.0, 0.0, True)
    np.testing.assert_allclose(out.target_mm, moved, atol=1e-9)
    out = t.update(np.array([10.0, 5.0, 0]), 0.0, 0.0, False)   # operator leaves
    assert not out.engaged


def test_teleop_boundary_force_and_bad_samples():
    t = _teleop()
    t.update(np.zeros(3), 0.0, 0.0, True)
    for _ in range(2000):
        out = t.update(np.array([80.0, 0, 0]), 0.0, 0.0, True)  # 40 mm sideways
    assert out.at_boundary and np.hypot(*out.theta) == pytest.approx(kin.BEND_LIMIT_RAD)
    assert out.force_n[0] < 0                                 # pulls the hand back
    before = out.target_mm.copy()
    out = t.update(np.array([np.nan, 0, 0]), 0.0, 0.0, True)
    out = t.update(np.array([80.0, 0, 0]), 0.0, 5.0, True)        # gripper out of range
    assert t.rejected == 2 and np.allclose(out.target_mm, before, atol=1e-6)


def test_jaw_is_rate_limited():
    t = _teleop()
    out = t.update(np.zeros(3), 0.0, 0.5, True)
    assert 0 < out.jaw_rad <= 1.5 / 500 + 1e-12


def _settle(t, pitch_rad, gripper_rad=0.0, follow=True, n=400):
    """Samples at one hand pitch until the rate-limited tools have arrived (0.8 s)."""
    for _ in range(n):
        out = t.update(np.zeros(3), pitch_rad, gripper_rad, follow)
    return out


def test_the_wrist_pitch_is_relative_to_the_engagement_and_re_based_by_the_clutch():
    t = _teleop()
    assert _settle(t, 0.4).pitch_rad == 0.0              # engaged at a pitched hand: no jump
    assert _settle(t, 0.5).pitch_rad == pytest.approx(0.1)
    _settle(t, -0.3, follow=False)                       # clutch: the hand turns back alone
    assert t.pitch == pytest.approx(0.1)
    assert _settle(t, -0.3).pitch_rad == pytest.approx(0.1)      # re-engaged: where it was
    assert _settle(t, -0.2).pitch_rad == pytest.approx(0.2)
    assert _settle(t, 5.0).pitch_rad == pytest.approx(np.deg2rad(60.0))     # its limit
    t.cfg.pitch_scale = 0.5
    t.recentre()                                         # a new scale: from here, no jump
    assert _settle(t, 5.0).pitch_rad == pytest.approx(np.deg2rad(60.0))
    assert _settle(t, 4.0).pitch_rad == pytest.approx(np.deg2rad(60.0) - 0.5)


def test_the_lifters_jaws_turn_with_the_pitch_and_open_about_it():
    """Seed 000, Fig. 6: pitch -> the pointing, gripper -> the opening (DoFs 8, 9)."""
    t = _teleop()
    _settle(t, 0.0)
    out = _settle(t, 0.3, gripper_rad=np.deg2rad(15.0))       # half the gripper's opening
    assert out.jaw_rad == pytest.approx(np.deg2rad(45.0)) and out.pitch_rad == pytest.approx(0.3)
    upper, lower = tool_setpoints('lifter', out, t.cfg)
    assert upper == pytest.approx(0.3 + np.deg2rad(22.5))
    assert lower == pytest.approx(0.3 - np.deg2rad(22.5))
    assert tool_setpoints('dissector', out, t.cfg) == [pytest.approx(0.3)]
    out = _settle(t, 2.0, gripper_rad=np.deg2rad(30.0))       # each jaw held at its limit
    assert tool_setpoints('lifter', out, t.cfg) == pytest.approx(      # pitch at its 60 deg
        [np.deg2rad(60.0), np.deg2rad(60.0 - 45.0)])


def test_the_statics_estimate_inverts_the_load_a_tip_force_puts_on_the_motors():
    from esd_robot.actuation import Transmission
    from esd_robot.statics import friction_compensated, motor_loads, tip_force_from_efforts
    tr = Transmission()
    for theta in (np.zeros(2), np.array([0.6, -0.2]), np.array([-1.2, 0.9])):
        f = np.array([0.3, -0.5, 0.8])
        held = -motor_loads(theta, WireGeometry(), tr, f)     # the drives hold the load
        np.testing.assert_allclose(tip_force_from_efforts(theta, WireGeometry(), tr, held), f,
                                   atol=1e-9)
    c = np.full(3, 2e-4)
    # still: stiction holds anything within +/- c (no load); beyond it, the excess is load
    np.testing.assert_allclose(friction_compensated([1e-4, -3e-4, 5e-4], np.zeros(3), c),
                               [0.0, -1e-4, 3e-4], atol=1e-15)
    # moving: the drive also pushes its friction, against the motion
    np.testing.assert_allclose(friction_compensated([3e-4, -3e-4, 0.0], [1.0, -1.0, 1.0], c),
                               [1e-4, -1e-4, -2e-4], atol=1e-15)


def test_a_tip_pressed_into_the_tissue_loads_the_drives_and_its_force_is_estimated():
    """The mock's contact (devices.tissue) against the teleop's estimate from the efforts:
    close while the drive moves into it, never more than it once the drive stands still."""
    from esd_robot.devices.tissue import TissueParams
    from esd_robot.plant import ArmModel, ArmParams
    from esd_robot.statics import friction_compensated, tip_force_from_efforts
    p = ArmParams(tissue=TissueParams(0.5, (0.0, 0.0, 51.0), (0.0, 0.0, -1.0)))
    arm = ArmModel('dissector', p)
    tr = p.transmission
    c = np.full(3, p.motor.coulomb)

    def estimate():
        m = arm.motors
        return tip_force_from_efforts(arm.theta, p.geometry, tr,
                                      friction_compensated(m.tau[:3], m.omega[:3], c))
    phi, omega = arm.motors.phi.copy(), np.zeros(len(arm.names))
    phi[0] = tr.motor_from_insertion(20.0)             # the tip at z = 50: 1 mm short
    for _ in range(500):
        arm.step(1e-3, phi, omega, True)
    assert not arm.contact.any() and np.abs(estimate()).max() < 1e-9
    omega[0] = tr.motor_from_insertion(4.0 / 3.0)      # in at 1.33 mm/s, 3 mm past the plane
    for k in range(3000):
        phi[0] = tr.motor_from_insertion(20.0 + 4.0 * (k + 1) / 3000)
        arm.step(1e-3, phi, omega, True)
        if k >= 1000:
            np.testing.assert_allclose(estimate(), arm.contact, atol=0.05)
    assert arm.contact[2] == pytest.approx(-1.5, rel=0.02)           # k * 3 mm
    omega[0] = 0.0
    for k in range(1000):            # held still, pressed (after the drive's braking transient)
        arm.step(1e-3, phi, omega, True)
        if k >= 200:
            assert -0.02 <= -estimate()[2] <= -arm.contact[2] + 0.02


def test_the_jaws_closed_on_a_fold_load_their_drives_and_its_force_is_estimated():
    """The fold between the lifter's jaws (devices.tissue.GraspParams) against the gripper's
    estimate from the jaw drives' efforts (statics.grip_force_from_efforts): none while the
    jaws are open beyond it, the fold's force once they close on it."""
    from esd_robot.devices.tissue import GraspParams, grasp_force, grasp_loads
    from esd_robot.plant import ArmModel, ArmParams
    from esd_robot.statics import friction_compensated, grip_force_from_efforts
    g = GraspParams(20.0, 0.25, 5.0)
    assert grasp_force(0.2, -0.2, g) == 0.0                     # open wider than the fold
    assert grasp_force(0.05, -0.05, g) == pytest.approx(20.0 * 0.15)
    assert grasp_loads(3.0, g) == pytest.approx((0.015, -0.015))
    assert grasp_force(0.0, 0.0, GraspParams()) == 0.0          # nothing held
    p = ArmParams(grasp=g)
    arm = ArmModel('lifter', p)
    c = [p.motor.coulomb] * 2

    def estimate() -> float:
        m = arm.motors
        return grip_force_from_efforts(friction_compensated(m.tau[3:], m.omega[3:], c), 5.0)
    phi, omega = arm.motors.phi.copy(), np.zeros(len(arm.names))
    phi[3:] = 0.2, -0.2
    for _ in range(1000):
        arm.step(1e-3, phi, omega, True)
    assert arm.grasp_n == 0.0 and estimate() == pytest.approx(0.0, abs=1e-9)
    phi[3:] = 0.0, 0.0                                         # closed on it: it holds them apart
    for _ in range(2000):
        arm.step(1e-3, phi, omega, True)
    assert arm.grasp_n > 0.5
    assert 0.0 < estimate() <= arm.grasp_n + 1e-9
    assert estimate() == pytest.approx(arm.grasp_n, abs=2 * p.motor.coulomb / 5e-3)
    # the estimate inverts the loads exactly, friction aside
    assert grip_force_from_efforts([-x for x in grasp_loads(1.7, g)], 5.0) == pytest.approx(1.7)
    dissector = ArmModel('dissector', p)                       # no jaws: nothing held
    dissector.step(1e-3, dissector.motors.phi, np.zeros(4), True)
    assert dissector.grasp_n == 0.0


def test_the_gripper_force_is_zero_when_not_engaged_and_saturates_at_its_own_limit():
    cfg = TeleopConfig(max_force_n=4.0, max_grip_force_n=2.0, grip_force_scale=2.0)
    ff = ForceFeedback(cfg, gripper=True)
    assert ff.update([1.5], 0.0, False, 0.025).tolist() == [0.0]
    for _ in range(40):
        f = ff.update([0.5], 0.0, True, 0.025)
    assert f[0] == pytest.approx(1.0, abs=1e-3)                 # scaled
    for _ in range(40):
        f = ff.update([3.0], 0.0, True, 0.025)
    assert f[0] == pytest.approx(2.0)                           # its limit, not the hand's
    assert ff.update([1.0], 0.0, False, 0.025).tolist() == [0.0]


def test_the_rendered_force_is_zero_when_not_engaged_never_steps_and_saturates():
    cfg = TeleopConfig(max_force_n=4.0)
    ff = ForceFeedback(cfg)
    tip = np.array([0.0, 0.0, -2.0])
    assert not ff.update(tip, np.zeros(3), False, 0.025).any()
    first = ff.update(tip, np.zeros(3), True, 0.025)
    assert 0.0 < np.linalg.norm(first) < 0.6 * 2.0                 # filtered in, no step
    for _ in range(40):
        f = ff.update(tip, np.zeros(3), True, 0.025)
    np.testing.assert_allclose(f, tip, atol=1e-3)
    assert not ff.update(tip, np.zeros(3), False, 0.025).any()    # disengaged: at once
    big = np.array([30.0, 0.0, 0.0])
    for _ in range(40):
        f = ff.update(big, np.array([0.0, 3.0, 0.0]), True, 0.025)
    assert np.linalg.norm(f) == pytest.approx(4.0)
    assert not ff.update(np.array([np.nan, 0.0, 0.0]), np.zeros(3), True, 0.025).any()


def test_console_circle_traces_theta_circle_through_the_mapping():
    cfg = ScriptConfig(amplitude_rad=0.6, period_s=8.0, scale=0.25)
    for t in (3.5, 5.0, 7.25, 9.0):
        pos, _, present, clutch = master_sample(cfg, t, lambda th: kin.tip_position(th, 30.0))
        tip = kin.tip_position(np.zeros(2), 30.0, 20.0) + cfg.scale * pos
        theta, _, ok = kin.solve_tip_target(tip, 30.0)
        assert ok and present and not clutch
        np.testing.assert_allclose(theta, theta_path(cfg, t), atol=1e-9)
        assert np.hypot(*theta) == pytest.approx(0.6)


def test_the_setpoint_circle_check_holds_for_any_window_and_catches_a_re_engagement():
    from esd_robot.experiment import RunRefused, check_setpoint_circle
    A = 0.6
    for turns in (0.3, 0.8, 1.0, 1.37, 2.0):          # any recorded window
        a = np.linspace(0.4, 0.4 + 2 * np.pi * turns, 500)
        qd = A * np.column_stack([np.cos(a), np.sin(a)])
        fit = check_setpoint_circle('open_loop', qd, A)
        assert np.hypot(*fit['centre_rad']) < 1e-9 and abs(fit['radius_rad'] - A) < 1e-9
        assert abs(qd.mean(axis=0)).max() > 0.05 or turns in (1.0, 2.0)   # the mean is not
    # teleop re-engaged half-way: the rest of the circle is drawn about a shifted centre
    a = np.linspace(0.0, 2 * np.pi, 400)
    qd = A * np.column_stack([np.cos(a), np.sin(a)])
    qd[200:] += [0.0, 0.12]
    with pytest.raises(RunRefused, match='teleop re-engaged'):
        check_setpoint_circle('closed_loop', qd, A)
