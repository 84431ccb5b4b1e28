"""urchin_robot.gait: the foot profile and the gait scheduler, without ROS."""
import numpy as np
import pytest

from urchin_robot.gait import FootCycle, FootProfile, GaitScheduler
from urchin_robot.kinematics import (ik)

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
