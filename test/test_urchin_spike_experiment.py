"""urchin_robot.spike_experiment: the thesis's single-spike trajectory and its tracking, without
ROS."""
import numpy as np
import pytest

from urchin_robot.kinematics import (contact)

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
