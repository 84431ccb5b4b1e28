"""The ESD chain's FAULT paths, each node driven over DDS in this process (nodekit.testing
NodeRig): the feedback controller's Cartesian tracking-error fault and the servo drive's
following-error fault. Each must fault after its time above the limit (not before), hold
its output from then on, say why on ``operating_state``, and re-arm on ``enable``."""
import numpy as np
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from esd_robot import kinematics as kin
from esd_robot.joints import ACTUATOR_NAMES, CONFIG_NAMES, motor_names
from nodekit import qos
from nodekit.conversions import fill_pose
from nodekit.testing import NodeRig

MM = 1e-3


def _stamp(node):
    return node.get_clock().now().to_msg()


def test_tracking_error_faults_the_feedback_controller_and_holds(ros, node):
    from esd_robot.nodes.feedback_controller import FeedbackController
    r = NodeRig(node, FeedbackController())
    dev = r.dev
    sp_pub = node.create_publisher(JointState, '/lifter/configuration/setpoint_js', qos.STREAM)
    meas_pub = node.create_publisher(PoseStamped, '/lifter/measured_cp', qos.STREAM)
    out = []
    node.create_subscription(JointState, '/lifter/actuators/setpoint_js',
                             lambda m: out.append(list(m.position)), qos.STREAM)
    tip = kin.tip_position(np.zeros(2), 30.0, 20.0)
    off = {'mm': 0.0}

    def cycle(theta_x=0.0):
        stamp = _stamp(node)
        m = fill_pose(PoseStamped(), (tip + [off['mm'], 0.0, 0.0]) * MM, stamp=stamp)
        meas_pub.publish(m)
        sp = JointState(name=list(CONFIG_NAMES), position=[theta_x, 0.0, 20.0 * MM],
                        velocity=[0.0, 0.0, 0.0])
        sp.header.stamp = stamp
        sp_pub.publish(sp)
        r.spin(0.005)
    try:
        assert r.spin(5.0, lambda: r.states[-1:] == ['ENABLED'])
        for _ in range(60):
            cycle()
        assert out and dev.device_state.state == 'ENABLED'
        off['mm'] = 20.0                               # the tip 20 mm off its setpoint
        t0 = node.get_clock().now().nanoseconds * 1e-9
        while dev.device_state.state == 'ENABLED':
            cycle()
            assert node.get_clock().now().nanoseconds * 1e-9 - t0 < 5.0, 'no FAULT'
        dt = node.get_clock().now().nanoseconds * 1e-9 - t0
        assert dev.p.tracking_error_time_s < dt < dev.p.tracking_error_time_s + 1.0, dt
        assert r.spin(2.0, lambda: r.states[-1:] == ['FAULT'])
        n = len(out)
        for k in range(40):                            # new setpoints: the output holds
            cycle(theta_x=0.3)
        held = out[n + 2:]
        assert held and all(h == held[0] for h in held), 'the output moved in FAULT'
        off['mm'] = 0.0
        r.command('enable', 'ENABLED')
        for _ in range(40):
            cycle(theta_x=0.3)
        assert out[-1] != held[0], 're-enabled, but the output still holds'
    finally:
        r.close()


def test_following_error_faults_the_servo_drive_and_holds(ros, node):
    from esd_robot.nodes.servo_drive import ServoDrive
    r = NodeRig(node, ServoDrive())
    dev = r.dev
    names = motor_names('lifter')
    sp_pub = node.create_publisher(JointState, '/lifter/actuators/setpoint_js', qos.STREAM)
    enc_pub = node.create_publisher(JointState, '/lifter/actuators/measured_js', qos.STREAM)
    cmds = []
    node.create_subscription(JointState, '/lifter/actuators/servo_jp',
                             lambda m: cmds.append(np.array(m.position)), qos.STREAM)
    enc = np.zeros(len(names))

    def cycle(pair_mm):
        stamp = _stamp(node)
        sp = JointState(name=list(ACTUATOR_NAMES), position=[20.0 * MM, pair_mm * MM, 0.0],
                        velocity=[0.0, 0.0, 0.0])
        sp.header.stamp = stamp
        sp_pub.publish(sp)
        r.spin(0.002)
        e = JointState(name=names, position=enc.tolist())
        e.header.stamp = stamp
        enc_pub.publish(e)
        r.spin(0.005)
    try:
        assert r.spin(5.0, lambda: r.states[-1:] == ['ENABLED'])
        enc[0] = dev.tr.motor_from_insertion(20.0)
        for _ in range(30):
            cycle(0.0)
        assert cmds and dev.device_state.state == 'ENABLED'
        t0 = node.get_clock().now().nanoseconds * 1e-9
        while dev.device_state.state == 'ENABLED':     # 5 mm asked, the motor stuck at 0
            cycle(5.0)
            assert node.get_clock().now().nanoseconds * 1e-9 - t0 < 5.0, 'no FAULT'
        dt = node.get_clock().now().nanoseconds * 1e-9 - t0
        assert dev.p.following_error_time_s < dt < dev.p.following_error_time_s + 1.0, dt
        assert r.spin(2.0, lambda: r.states[-1:] == ['FAULT'])
        assert 'following error' in dev.device_state.reason
        n = len(cmds)
        for _ in range(30):
            cycle(5.0)
        held = cmds[n + 2:]
        assert held and all(np.array_equal(h, enc) for h in held), \
            'in FAULT the drive must hold where the motors are'
        r.command('enable', 'ENABLED')
        for _ in range(10):
            cycle(1.0)                                  # reachable: follows again
        assert cmds[-1][1] > 0.05
    finally:
        r.close()
