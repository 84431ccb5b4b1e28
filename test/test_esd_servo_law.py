"""esd_robot.servo_law: the ESD motors' servo, one bus cycle at a time, without ROS."""
import numpy as np

from esd_robot.servo_law import servo_command

LO, HI = np.full(5, -2.0), np.full(5, 2.0)


def test_the_command_moves_toward_the_goal_at_most_the_speed_limit():
    prev = np.zeros(5)
    target, vel, tool = np.array([1.0, -1.0, 0.001]), np.zeros(3), np.array([0.5, -3.0])
    cmd = servo_command(prev, target, vel, tool, 10_000_000, 10_000_000, LO, HI, 30.0, 0.005,
                        0.02)
    # 30 rad/s * 5 ms = 0.15 rad at most per cycle; the tool's -3 clamped to the -2 limit first
    np.testing.assert_allclose(cmd, [0.15, -0.15, 0.001, 0.15, -0.15])
    for _ in range(40):
        cmd = servo_command(cmd, target, vel, tool, 10_000_000, 10_000_000, LO, HI, 30.0,
                            0.005, 0.02)
    np.testing.assert_allclose(cmd, [1.0, -1.0, 0.001, 0.5, -2.0])


def test_the_setpoint_is_extrapolated_to_the_sample_for_at_most_max_extrapolation():
    prev, tool = np.zeros(5), np.zeros(2)
    target, vel = np.zeros(3), np.array([1.0, 0.0, 0.0])
    ahead = servo_command(prev, target, vel, tool, 15_000_000, 10_000_000, LO, HI, 1e3, 0.005,
                          0.02)
    far = servo_command(prev, target, vel, tool, 110_000_000, 10_000_000, LO, HI, 1e3, 0.005,
                        0.02)
    assert np.isclose(ahead[0], 0.005) and np.isclose(far[0], 0.02)
