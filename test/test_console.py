"""The master console's cores: the Omega.7 device model (console.omega7) and the scripted
hands (console.script)."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from console.omega7 import WRIST_RANGE_RAD, Omega7, Omega7Params
from console.script import ScriptConfig, grip_path, master_sample, wrist_path
from nodekit.conversions import pitch


def test_the_scripted_wrist_is_level_at_the_start_and_every_whole_period_and_swings_between():
    cfg = ScriptConfig(period_s=8.0, cycles=2.0, wrist_rad=0.3)
    t0 = cfg.start_s + cfg.ramp_s
    for t in (0.0, t0 - 1e-6, t0, t0 + 8.0, t0 + 16.0, t0 + 30.0):
        np.testing.assert_allclose(wrist_path(cfg, t), 0.0, atol=1e-12)
    pitches = [wrist_path(cfg, t0 + u)[1] for u in np.linspace(0.0, 8.0, 801)]
    assert max(pitches) == pytest.approx(0.3) and min(pitches) == pytest.approx(-0.3)
    assert np.abs(np.diff(pitches)).max() < 0.3 * 2 * np.pi / 800 + 1e-9     # no step
    assert not wrist_path(ScriptConfig(motion='hold'), t0 + 2.0).any()


def test_the_omega7_wrist_reports_its_pitch_within_its_range_and_resolution():
    dev = Omega7(Omega7Params(wrist_noise_rad=0.0))
    q = dev.sense_wrist(np.array([0.1, 0.4, -0.2]))
    np.testing.assert_allclose(Rotation.from_quat(q).as_euler('xyz'), [0.1, 0.4, -0.2],
                               atol=dev.p.wrist_resolution_rad)
    assert abs(pitch(q) - 0.4) <= 0.5 * dev.p.wrist_resolution_rad + 1e-12
    assert pitch(dev.sense_wrist(np.array([0.0, 3.0, 0.0]))) == pytest.approx(
        WRIST_RANGE_RAD, abs=dev.p.wrist_resolution_rad)
    # its noise its own stream: the position's draws are a wristless device's
    a, b = Omega7(Omega7Params()), Omega7(Omega7Params())
    a.sense_wrist(np.zeros(3))
    np.testing.assert_array_equal(a.sense(np.ones(3)), b.sense(np.ones(3)))


def test_the_scripted_left_hand_closes_its_gripper_once_per_period():
    cfg = ScriptConfig(period_s=8.0, gripper_rad=0.2, grasp_rad=0.18)
    t0 = cfg.start_s + cfg.ramp_s
    assert grip_path(cfg, t0 - 0.5) == pytest.approx(0.2)       # open until the ramp ends
    assert grip_path(cfg, t0 + 4.0) == pytest.approx(0.02)      # closed half a period on
    assert grip_path(cfg, t0 + 8.0) == pytest.approx(0.2)
    assert master_sample(cfg, t0 + 4.0, lambda theta: np.zeros(3))[1] == pytest.approx(0.02)


def test_omega7_workspace_and_force_saturation():
    dev = Omega7(Omega7Params(noise_mm=0.0, resolution_mm=0.01))
    assert np.hypot(*dev.sense(np.array([200.0, 0, 0]))[:2]) == pytest.approx(80.0)
    np.testing.assert_allclose(dev.render_force(np.array([30.0, 0, 40.0])), [7.2, 0, 9.6])
    np.testing.assert_allclose(dev.render_force(np.array([np.nan, 0, 0])), 0.0)
    assert dev.render_grip_force(9.0) == 8.0 and dev.render_grip_force(-9.0) == -8.0
    assert dev.render_grip_force(float('nan')) == 0.0
