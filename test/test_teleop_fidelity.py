"""tools/teleop_fidelity.py on a scripted ESD session in lockstep: the console's wrist
reaches the tools (seed 000, Fig. 6) through console -> teleop -> servo drive -> mock arm,
and the tissue the tips press into reaches the hands.

The scripted hands swing their wrists with the circle; the dissector's knife hinge follows
the right hand's pitch, the lifter's jaws the left's (pitch +/- opening / 2), and the tool
motors follow their setpoints. The lifter's circle touches the tissue beside it, the
dissector's press pushes into the tissue ahead: the force rendered on each hand follows the
tissue's force on the tip, and is zero before the teleop is ENABLED. The left gripper closes
the lifter's jaws on a fold of the tissue once per circle: the gripper's rendered force follows
the fold's force on the jaws, and is zero before ENABLED too.
"""
import numpy as np

from nodekit.bags.report import decoded
from nodekit.stamps import stamp_to_s
from nodekit.testing import tool_module


def test_the_wrist_moves_the_tools_and_the_tissue_pushes_back_on_both_hands(tmp_path):
    tf = tool_module('teleop_fidelity')
    bag = tmp_path / 'esd_teleop'
    assert tf.run('esd', bag, cycles=1.0) == 0
    w = tf.wrist(bag)
    for arm in ('lifter', 'dissector'):
        assert w[arm]['hand_pitch_range_rad'] > 0.1, w
        # the tool's pointing follows the hand: a few ms of rate limit, filter and motor lag
        # against a 0.24 rad/s swing (a tool that held still would be 0.2 rad RMS off)
        assert w[arm]['hand -> tool']['rms_rad'] < 0.02, w
    sp = decoded(bag, ['/esd/lifter/tool/setpoint_js', '/esd/dissector/tool/setpoint_js'])
    lifter = np.array([m.position for _, m in sp['/esd/lifter/tool/setpoint_js']])
    knife = np.array([m.position for _, m in sp['/esd/dissector/tool/setpoint_js']])
    assert np.ptp(knife[:, 0]) > 0.1
    assert np.abs(lifter[:, 0] - lifter[:, 1]).max() > 0.05       # the jaws open about it
    assert np.ptp(lifter.mean(axis=1)) > 0.1                      # and turn together
    f = tf.force(bag)
    for arm in ('lifter', 'dissector'):
        assert f[arm]['contact_samples'] > 20 and f[arm]['contact_max_n'] > 0.5, f
        assert f[arm]['rendered_range_n'] > 0.5, f
        # within the drives' friction (the insertion's lead screw: 0.63 N per 2e-4 N m)
        assert f[arm]['rms_n'] < 0.3 * f[arm]['contact_max_n'], f
    cf = decoded(bag, ['/esd/console/left/servo_cf', '/esd/console/right/servo_cf',
                       '/esd/teleop/current_state'])
    t_on = min(stamp_to_s(m.header.stamp) for _, m in cf['/esd/teleop/current_state']
               if m.string == 'ENABLED')
    for hand in ('left', 'right'):
        before = [m.wrench.force for _, m in cf[f'/esd/console/{hand}/servo_cf']
                  if stamp_to_s(m.header.stamp) < t_on]
        assert before and all((v.x, v.y, v.z) == (0.0, 0.0, 0.0) for v in before)
    g = tf.grip(bag)
    assert g['held_samples'] > 20 and g['held_max_n'] > 0.5, g
    assert g['rendered_range_n'] > 0.5 and g['rms_n'] < 0.3 * g['held_max_n'], g
    assert g['free_rms_n'] < 0.05, g                       # nothing held, nothing rendered
    jf = decoded(bag, ['/esd/console/left/gripper/servo_jf'])['/esd/console/left/gripper/servo_jf']
    before = [m.effort[0] for _, m in jf if stamp_to_s(m.header.stamp) < t_on]
    assert before and all(v == 0.0 for v in before)
