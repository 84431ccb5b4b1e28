"""esd_robot.teleop_core: engagement, clutch, mapping, boundary, tools and the rendered forces,
without ROS."""
import numpy as np
import pytest

from esd_robot import kinematics as kin
from console.script import ScriptConfig, master_sample, theta_path
from esd_robot.teleop_core import ArmTeleop, ForceFeedback, TeleopConfig, tool_setpoints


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
