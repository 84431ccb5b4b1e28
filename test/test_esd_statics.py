"""esd_robot.statics: the tip and grip forces estimated from the drives' efforts, on the arm model
(esd_robot.plant), without ROS."""
import numpy as np
import pytest

from esd_robot.actuation import WireGeometry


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
