"""master_console: the surgeon's console of two Omega.7 devices (mock: scripted or keyboard).

Samples its devices at ``rate_hz`` on the node's clock (simulated under lockstep: the samples
land on the grid k / rate_hz) and publishes, per hand (``left`` drives the lifter, ``right``
the dissector): ``console/<hand>/measured_cp`` (PoseStamped, m in the device frame) every
sample, its orientation the wrist's, ``console/<hand>/gripper/measured_js`` (JointState
``gripper``, rad) every ``gripper_every``-th, and for the console ``console/clutch`` and
``console/operator_present`` (sensor_msgs/Joy, buttons[0]) on change, before the sample they
change, plus a 1 Hz heartbeat. Accepts ``console/<hand>/servo_cf`` (WrenchStamped, N) and
``console/<hand>/gripper/servo_jf`` (JointState ``gripper``, effort N) and reports, on
/diagnostics, the forces the device would render (saturated at its 12 N and 8 N).

``source: scripted`` plays ``motion`` (circle | figure8 | hold) on the left hand, the
wrists of both hands swinging with it by ``wrist_amplitude_rad``, the right hand pressing
forward by ``press_mm`` at the tip and the left hand's gripper closing by ``grasp_rad`` once
per period (console.script), the hand where the tip of the arm named by ``script_arm``
goes (``module:function``, called as function(theta, arm_length_mm) -> tip mm; the ESD's
continuum section by default); ``exit_when_done`` ends the node when the script ends.
``source: keyboard`` reads the terminal the launch script was started from
(nodekit.keyboard): w/s a/d r/f move the selected hand in x/y/z, i/k j/l u/o turn its wrist in
pitch/roll/yaw, 1/2 select the hand, g/h close/open its gripper, c toggles the clutch, p
toggles operator presence, q ends the session (and the graph).
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseStamped, WrenchStamped
from sensor_msgs.msg import JointState, Joy

from console.script import (MOTIONS, ScriptConfig, duration, master_sample, press_path,
                            wrist_path)
from console.omega7 import GRIPPER_MAX_RAD, WRIST_RANGE_RAD, Omega7, Omega7Params
from nodekit import qos
from nodekit.conversions import fill_pose, joint_state
from nodekit.keyboard import KeyReader
from nodekit.lockstep import SamplingClock
from nodekit.node import LabNode, stamp_from_ns
from nodekit.runtime import run_node
from nodekit.params import Param, plugin

HANDS = ('left', 'right')
MM = 1e-3
KEY_HELP = ('w/s a/d r/f move the hand (x/y/z), i/k j/l u/o turn its wrist (pitch/roll/yaw), '
            '1/2 select the hand, g/h close/open the gripper, c clutch, p operator present, '
            'q quit')
MIRROR = np.array([-1.0, 1.0, -1.0])    # the right hand's scripted wrist: the left's mirrored
#                                         in the sagittal plane (roll and yaw turn over)
WRIST_KEYS = {'i': (1, 1.0), 'k': (1, -1.0), 'j': (0, -1.0), 'l': (0, 1.0), 'u': (2, 1.0),
              'o': (2, -1.0)}           # key -> (wrist axis: roll, pitch, yaw; direction)


# where the console's device frames sit in the robot's root frame (m): the operator's
# console beside the robot, the two Omega.7 a shoulder width apart, as in the seed's Fig. 6
CONSOLE_FRAMES = {'left': (-0.40, 0.15, 0.0), 'right': (-0.40, -0.15, 0.0)}


class MasterConsole(LabNode):
    PARAMS = {
        'rate_hz': Param(200.0, 'device sampling rate', range=(10.0, 2000.0)),
        'source': Param('scripted', 'where the hands come from', choices=('scripted', 'keyboard')),
        'motion': Param('circle', 'scripted motion of the left hand', choices=MOTIONS),
        'amplitude_rad': Param(0.6, 'bending amplitude of the scripted motion',
                               range=(0.0, 2.0)),
        'period_s': Param(8.0, 'period of the scripted motion', range=(0.5, 120.0)),
        'cycles': Param(2.0, 'scripted cycles', range=(0.0, 1000.0)),
        'ramp_s': Param(2.0, 'ramp onto the scripted motion', range=(0.1, 60.0)),
        'start_s': Param(1.0, 'scripted motion starts after this', range=(0.5, 60.0)),
        'wrist_amplitude_rad': Param(0.3, 'pitch amplitude of the scripted wrists',
                                     range=(0.0, float(WRIST_RANGE_RAD))),
        'press_mm': Param(3.0, 'the right hand\'s scripted forward press, at the tip',
                          range=(0.0, 20.0)),
        'grasp_rad': Param(0.18, 'the left gripper\'s scripted closing once per period',
                           range=(0.0, float(GRIPPER_MAX_RAD))),
        'teleop_scale': Param(0.25, 'teleop scaling the script is computed for',
                              range=(0.01, 10.0)),
        'script_arm': Param('esd_robot.kinematics:tip_position',
                            "the scripted hand's arm, module:function (theta rad, length "
                            'mm) -> tip mm'),
        'arm_length_mm': Param(30.0, 'the scripted arm\'s section length, mm',
                               range=(1.0, 500.0)),
        'exit_when_done': Param(False, 'end the node when the script ends'),
        'noise_mm': Param(0.005, 'device position noise (1 sigma)', range=(0.0, 1.0)),
        'resolution_mm': Param(0.01, 'device position resolution', range=(0.0, 1.0)),
        'frame_parent': Param('', 'the robot\'s root frame: console_left / console_right go on '
                              '/tf_static under it, the console beside the robot (empty: '
                              'not published)'),
        'gripper_every': Param(5, 'publish the gripper every N device samples',
                               range=(1, 1000), live=True),
        'keyboard_step_mm': Param(2.0, 'keyboard: position step per key press',
                                  range=(0.01, 50.0)),
        'keyboard_step_rad': Param(0.05, 'keyboard: wrist step per key press',
                                   range=(0.001, 0.5)),
        'wrist_noise_rad': Param(0.0005, 'device wrist noise (1 sigma)', range=(0.0, 0.1)),
        'wrist_resolution_rad': Param(float(np.deg2rad(0.09)), 'device wrist resolution',
                                      range=(0.0, 0.1)),
    }

    def __init__(self) -> None:
        super().__init__('master_console')
        p = self.p
        self.script = ScriptConfig(p.motion, p.amplitude_rad, p.period_s, p.cycles, p.ramp_s,
                                   p.start_s, p.teleop_scale,
                                   wrist_rad=p.wrist_amplitude_rad, press_mm=p.press_mm,
                                   grasp_rad=p.grasp_rad)
        tip = plugin(p.script_arm, 'script_arm')
        self.tip_of = lambda theta: tip(theta, p.arm_length_mm)
        self.devices = {h: Omega7(Omega7Params(
            noise_mm=p.noise_mm, resolution_mm=p.resolution_mm, wrist_noise_rad=p.wrist_noise_rad,
            wrist_resolution_rad=p.wrist_resolution_rad), seed=i) for i, h in enumerate(HANDS)}
        qs = self.qos_stream
        self.pose_pub = {h: self.create_publisher(PoseStamped, f'console/{h}/measured_cp', qs)
                         for h in HANDS}
        self.pose_msg = {h: PoseStamped() for h in HANDS}
        for h, m in self.pose_msg.items():
            m.header.frame_id = f'console_{h}'
        self.grip_pub = {h: self.create_publisher(JointState, f'console/{h}/gripper/measured_js',
                                                  qs) for h in HANDS}
        if p.frame_parent:
            self._publish_frames(p.frame_parent)
        self.clutch_pub = self.create_publisher(Joy, 'console/clutch', qos.STATE)
        self.present_pub = self.create_publisher(Joy, 'console/operator_present', qos.STATE)
        self.rendered = {h: np.zeros(3) for h in HANDS}
        self.rendered_grip = {h: 0.0 for h in HANDS}
        for h in HANDS:
            self.create_subscription(WrenchStamped, f'console/{h}/servo_cf',
                                     lambda m, h=h: self.on_force(h, m), qs)
            self.create_subscription(JointState, f'console/{h}/gripper/servo_jf',
                                     lambda m, h=h: self.on_grip_force(h, m), qs)
        # force feedback is welcome, not needed (the Delta teleop renders none)
        self.optional_inputs = {self.resolve_topic_name(f'console/{h}/{t}') for h in HANDS
                                for t in ('servo_cf', 'gripper/servo_jf')}
        # keyboard state
        self.kb_pos = {h: np.zeros(3) for h in HANDS}
        self.kb_grip = {h: 0.0 for h in HANDS}
        self.kb_wrist = {h: np.zeros(3) for h in HANDS}
        self.kb_hand = 'left'
        self.kb_clutch, self.kb_present = False, True
        self.keyboard: KeyReader | None = None
        if p.source == 'keyboard':
            self._setup_keyboard()
        self.setup_operating_state('ENABLED', self.on_state)
        self.t0_ns: int | None = None
        self._ticks = 0
        self.clutch, self.present = None, None
        self.sampler = SamplingClock(self, 'device', p.rate_hz, self.step)
        self.create_timer(1.0, self.publish_buttons)        # the heartbeat
        self.add_status('force rendering', lambda: (0, 'rendering', {
            **{f'{h}_force_n': np.array2string(self.rendered[h], precision=2) for h in HANDS},
            **{f'{h}_gripper_force_n': f'{self.rendered_grip[h]:.2f}' for h in HANDS}}))
        if p.source == 'scripted':
            self.get_logger().info(f'scripted {p.motion}: amplitude {p.amplitude_rad} rad, '
                                   f'period {p.period_s} s, {p.cycles} cycles, '
                                   f'{duration(self.script):.1f} s')

    # ------------------------------------------------------------------ sources
    def sample(self, t: float) -> dict:
        if self.p.source == 'scripted':
            pos, grip, present, clutch = master_sample(self.script, t, self.tip_of)
            wrist = wrist_path(self.script, t)
            return {'left': (pos, grip, wrist),
                    'right': (press_path(self.script, t), self.script.gripper_rad,
                              MIRROR * wrist),
                    'present': present, 'clutch': clutch}
        self._read_keys()
        return {h: (self.kb_pos[h], self.kb_grip[h], self.kb_wrist[h]) for h in HANDS} | {
            'present': self.kb_present, 'clutch': self.kb_clutch}

    def _setup_keyboard(self) -> None:
        self.keyboard = self.open_keyboard()
        if not self.keyboard.available:
            self.get_logger().warning('keyboard source without a terminal: the hands hold '
                                      'still (start the launch script from a terminal)')
            return
        self.get_logger().info(f'keyboard: {KEY_HELP}')

    def _read_keys(self) -> None:
        if self.keyboard is None:
            return
        step = self.p.keyboard_step_mm
        moves = {'w': (0, step), 's': (0, -step), 'd': (1, step), 'a': (1, -step),
                 'r': (2, step), 'f': (2, -step)}
        for ch in self.keyboard.keys():
            if ch in moves:
                axis, d = moves[ch]
                self.kb_pos[self.kb_hand][axis] += d
            elif ch in WRIST_KEYS:
                axis, sign = WRIST_KEYS[ch]
                w = self.kb_wrist[self.kb_hand]
                w[axis] = float(np.clip(w[axis] + sign * self.p.keyboard_step_rad,
                                        -WRIST_RANGE_RAD, WRIST_RANGE_RAD))
            elif ch in ('1', '2'):
                self.kb_hand = HANDS[int(ch) - 1]
            elif ch in ('g', 'h'):
                g = self.kb_grip[self.kb_hand] + (0.05 if ch == 'g' else -0.05)
                self.kb_grip[self.kb_hand] = float(np.clip(g, 0.0, GRIPPER_MAX_RAD))
            elif ch == 'c':
                self.kb_clutch = not self.kb_clutch
            elif ch == 'p':
                self.kb_present = not self.kb_present
            elif ch == 'q':
                self.request_exit(0, 'q pressed: ending the session')
        if self.keyboard.lost and self.kb_present:
            self.kb_present = False                 # the operator is gone: disengage
            self.get_logger().warning('the terminal hung up: operator absent, hands hold')

    # ------------------------------------------------------------------ loop
    def step(self, t_ns: int) -> None:
        if self.t0_ns is None:
            # the script's clock starts once teleop listens, so a slow start-up can never
            # make it engage in the middle of the motion (it would re-centre there); under
            # lockstep the graph is up before the first sample: the script starts with it
            if not self.sim_time and self.pose_pub['left'].get_subscription_count() == 0:
                return
            self.t0_ns = t_ns
        t = (t_ns - self.t0_ns) * 1e-9
        s = self.sample(t)
        stamp = stamp_from_ns(t_ns)
        changed = (s['present'], s['clutch']) != (self.present, self.clutch)
        self.present, self.clutch = s['present'], s['clutch']
        if changed:                       # before the sample it applies to
            self.publish_buttons(stamp)
        for h in HANDS:
            pos, grip, wrist = s[h]
            dev = self.devices[h]
            self.pose_pub[h].publish(fill_pose(self.pose_msg[h], dev.sense(pos) * MM,
                                               dev.sense_wrist(wrist), stamp))
            self.count(f'{h}/measured_cp')
            if self._ticks % self.p.gripper_every == 0:
                self.grip_pub[h].publish(joint_state(['gripper'], [grip], stamp))
        self._ticks += 1
        if self.p.source == 'scripted' and self.p.exit_when_done and t > duration(self.script):
            self.request_exit(0, 'script done')

    def publish_buttons(self, stamp=None) -> None:
        if self.present is None:
            return
        stamp = stamp or self.stamp_now()
        for pub, val in ((self.clutch_pub, self.clutch), (self.present_pub, self.present)):
            msg = Joy(buttons=[int(bool(val))])
            msg.header.stamp = stamp
            pub.publish(msg)

    def on_state(self, old: str, new: str) -> None:
        """CRTK states act on the haptics: anything but ENABLED renders no force (the hand
        positions are still reported, as an Omega.7 with its forces off does)."""
        if new != 'ENABLED':
            for h in HANDS:
                self.rendered[h] = self.devices[h].render_force(np.zeros(3))
                self.rendered_grip[h] = 0.0

    def _publish_frames(self, parent: str) -> None:
        """console_<hand> in ``parent`` on /tf_static (latched, as tf2's static broadcaster):
        the frame of each hand's measured_cp is in the graph's TF tree."""
        from tf2_msgs.msg import TFMessage

        from nodekit.shape import Frame, tf_message
        self._frames_pub = self.create_publisher(TFMessage, '/tf_static', qos.latched(1))
        self._frames_pub.publish(tf_message(
            [Frame(parent, f'console_{h}', np.array(o)) for h, o in CONSOLE_FRAMES.items()],
            self.stamp_now()))

    def on_force(self, hand: str, msg: WrenchStamped) -> None:
        if self.device_state is None or not self.device_state.enabled:
            return
        f = np.array([msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z])
        self.rendered[hand] = self.devices[hand].render_force(f)

    def on_grip_force(self, hand: str, msg: JointState) -> None:
        if self.device_state is None or not self.device_state.enabled:
            return
        self.rendered_grip[hand] = self.devices[hand].render_grip_force(
            msg.effort[0] if len(msg.effort) == 1 else float('nan'))


def main() -> None:
    run_node(MasterConsole)


if __name__ == '__main__':
    main()
