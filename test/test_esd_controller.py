"""esd_robot.controller: the seed's kinematic feedback law, its open-loop inverse and its
saturations, without ROS."""
import numpy as np
import pytest

from esd_robot.controller import CLOSED_LOOP, OPEN_LOOP, FeedbackConfig, KinematicFeedback

D = 2.5                 # wire offset, mm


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
