"""urchin_robot.rolling: the body rolled by a kick, without ROS."""
import pytest

from urchin_robot.rolling import RollParams, kick

def test_rolling_kick_rolls_the_body():
    t, s = kick(RollParams(), force=20.0)
    assert s[-1, 2] == pytest.approx(0.04, abs=1e-6)       # ends at full extension
    assert s[-1, 3] > 0
    _, s0 = kick(RollParams(), force=0.0, duration=0.1)
    assert s0[-1, 2] < 0.04                                # no force: no kick
