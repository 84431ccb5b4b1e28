"""esd_robot.experiment: the checks a circle run must pass before it is reported."""
import numpy as np
import pytest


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
