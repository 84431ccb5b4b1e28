"""urchin_robot.controller: the PID and stiffness laws, without ROS."""
import numpy as np

from urchin_robot.controller import Pid, PidGains, Stiffness, StiffnessGains
from urchin_robot.kinematics import (contact_jacobian)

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
