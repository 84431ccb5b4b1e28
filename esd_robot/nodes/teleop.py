"""teleop: the console's hands -> the arms' setpoints (left -> lifter, right -> dissector).

In: ``console/<hand>/measured_cp``, ``console/<hand>/gripper/measured_js``,
``console/clutch``, ``console/operator_present``. Out, per arm, on receipt of each console
sample: ``<arm>/setpoint_cp`` (PoseStamped: tip target in the arm base frame, m, stamped
with the console sample it came from; every ``publish_every``-th filtered sample: the 8 Hz
tremor filter is the anti-aliasing filter), ``<arm>/tool/setpoint_js`` (every
``tool_publish_every``-th: the hand's pitch points the tool, its gripper opens the lifter's
jaws: dissector knife_hinge = pitch, lifter jaw_upper / jaw_lower = pitch +/- opening / 2,
rad about the tip x axis; seed 000, Fig. 6), and the force the hand feels,
``console/<hand>/servo_cf`` (N, every ``tool_publish_every``-th): the tip force estimated
from the motors' efforts on ``<arm>/actuators/measured_js`` (in real time the newest, read
at that rate: a polled subscription; under sim time the bus cycle stamped at or before the
console sample's stamp less ``effort_delay_s``, waited for: the same in every run and
deployment, nodekit.lockstep.Gate) through the arm's statics on the teleop's nominal model
(esd_robot.statics), plus the boundary spring; scaled, filtered, saturated, zero while the
arm is not engaged (esd_robot.teleop_core.ForceFeedback); and the lifter's hand's gripper
force, ``console/left/gripper/servo_jf`` (JointState ``gripper``, effort N, as often): the
force its jaws hold a fold with, from the jaw motors' efforts on the nominal jaw length. The
mapping itself (scaling of the position and the pitch, tremor filter, boundary, tool rate
limits) is esd_robot.teleop_core; when it follows is the teleop state machine
(nodekit.safety.teleop_state: DISABLED -> ALIGNING -> ENABLED, on ``teleop/current_state``),
which watches the ``operating_state`` of the nodes in ``devices`` (default: the feedback
controller and the servo drive): either leaving ENABLED, or its state going stale, stops
following at once, in the callback that hears it. A console that goes silent, the clutch or
the operator leaving hold both arms (ALIGNING); the next engagement re-centres, without a
jump.
"""
from __future__ import annotations

from collections import deque

import numpy as np
from geometry_msgs.msg import PoseStamped, WrenchStamped
from sensor_msgs.msg import JointState

from esd_robot.actuation import Transmission, WireGeometry
from esd_robot.joints import TOOLS, motor_names
from esd_robot.parameters import (ARM_LENGTH, DRUM_RADIUS, HOME_INSERTION, INSERTION_MAX,
                                  INSERTION_MIN, LEAD, WIRE_OFFSET)
from esd_robot.statics import (friction_compensated, grip_force_from_efforts,
                               tip_force_from_efforts)
from esd_robot.teleop_core import ArmTeleop, ForceFeedback, TeleopConfig, tool_setpoints
from nodekit.conversions import fill_pose, joint_state, pitch, pose_parts
from nodekit.lockstep import Gate, Join
from nodekit.node import LabNode, stamp_ns
from nodekit.runtime import run_node
from nodekit.params import Param
from nodekit.teleop_watch import TELEOP_PARAMS, TeleopWatch

HAND_OF = {'lifter': 'left', 'dissector': 'right'}   # arm -> console hand
MM = 1e-3
Motors = tuple[tuple[str, ...], tuple[float, ...], tuple[float, ...]]   # name, effort, velocity


def motor_values(msg: JointState | None) -> Motors | None:
    """A motor sample's names, efforts and velocities, kept by value (a composed publisher
    reassigns the fields of its message: nodekit.container), or None if they do not match."""
    if msg is None or not len(msg.effort) == len(msg.velocity) == len(msg.name):
        return None
    return tuple(msg.name), tuple(msg.effort), tuple(msg.velocity)


_TC = TeleopConfig()       # the mapping's defaults are the node's


class Teleop(LabNode):
    PARAMS = {
        'rate_hz': Param(200.0, 'console sample rate (filter design)', range=(10.0, 2000.0)),
        'scale': Param(_TC.scale, 'arm mm per master mm', range=(0.01, 10.0), live=True),
        'tremor_cutoff_hz': Param(_TC.tremor_cutoff_hz, 'tremor filter cut-off',
                                  range=(0.5, 100.0)),
        'arm_length_mm': ARM_LENGTH,
        'wire_offset_mm': WIRE_OFFSET,
        'drum_radius_mm': DRUM_RADIUS,
        'lead_mm_per_rev': LEAD,
        'home_insertion_mm': HOME_INSERTION,
        'insertion_min_mm': INSERTION_MIN,
        'insertion_max_mm': INSERTION_MAX,
        'pitch_scale': Param(_TC.pitch_scale, 'tool pitch per hand pitch (relative to the '
                             'engagement, as the position)', range=(0.0, 5.0), live=True),
        'tool_rate_rad_s': Param(_TC.tool_rate_rad_s, 'jaw opening / tool pitch rate limit',
                                 range=(0.01, 20.0), live=True),
        'spring_n_per_mm': Param(_TC.spring_n_per_mm, 'boundary force stiffness',
                                 range=(0.0, 10.0), live=True),
        'force_scale': Param(_TC.force_scale, 'hand force per estimated tip force (0: no '
                             'force feedback from the arm)', range=(0.0, 20.0), live=True),
        'force_cutoff_hz': Param(_TC.force_cutoff_hz, 'low-pass of the rendered force',
                                 range=(0.1, 100.0)),
        'drive_friction_nm': Param([2e-4, 2e-4, 2e-4], 'the insertion and pair drives\' '
                                   'Coulomb friction (N m: the motor data sheet\'s, or '
                                   'identified in free motion), taken off their efforts'),
        'max_force_n': Param(_TC.max_force_n, 'saturation of the rendered force',
                             range=(0.0, 12.0), live=True),
        'grip_force_scale': Param(_TC.grip_force_scale, 'gripper force per estimated force at '
                                  'the jaws\' tips (0: none)', range=(0.0, 20.0), live=True),
        'max_grip_force_n': Param(_TC.max_grip_force_n, 'saturation of the gripper\'s force',
                                  range=(0.0, 8.0), live=True),
        'jaw_length_mm': Param(5.0, 'the lifter\'s jaws\' length (the nominal build)',
                               range=(0.5, 50.0)),
        'jaw_friction_nm': Param(2e-4, 'the jaw drives\' Coulomb friction (N m), taken off '
                                 'their efforts', range=(0.0, 0.1)),
        'publish_every': Param(5, 'publish the tip setpoints every N console samples '
                               '(filtered at the console rate)', range=(1, 1000), live=True),
        'tool_publish_every': Param(25, 'publish tool setpoints and forces every N samples',
                                    range=(1, 1000), live=True),
        'console_timeout_s': Param(0.1, 'console watchdog', range=(0.005, 10.0)),
        'effort_delay_s': Param(0.005, 'under sim time: the force for a console sample comes '
                                'from the bus cycle this much before it, or earlier (one bus '
                                'cycle: in real time the newest is about that old)',
                                range=(0.0, 1.0)),
        'devices': Param(['feedback_controller', 'servo_drive'], 'the nodes whose '
                         'operating_state must be ENABLED for the teleop to follow'),
        **TELEOP_PARAMS,
    }

    def __init__(self) -> None:
        super().__init__('teleop')
        p = self.p
        cfg = TeleopConfig(scale=p.scale, tremor_cutoff_hz=p.tremor_cutoff_hz,
                           rate_hz=p.rate_hz, tool_rate_rad_s=p.tool_rate_rad_s,
                           pitch_scale=p.pitch_scale, force_scale=p.force_scale,
                           force_cutoff_hz=p.force_cutoff_hz, max_force_n=p.max_force_n,
                           grip_force_scale=p.grip_force_scale,
                           max_grip_force_n=p.max_grip_force_n,
                           spring_n_per_mm=p.spring_n_per_mm,
                           insertion_min_mm=p.insertion_min_mm,
                           insertion_max_mm=p.insertion_max_mm)
        self.cfg = cfg
        self.maps = {a: ArmTeleop(cfg, p.arm_length_mm, p.home_insertion_mm) for a in HAND_OF}
        self.feedback = {a: ForceFeedback(cfg) for a in HAND_OF}
        self.grip_feedback = ForceFeedback(cfg, gripper=True)       # the lifter's jaws
        self.geom = WireGeometry(p.arm_length_mm, p.wire_offset_mm)     # the nominal build
        self.tr = Transmission(p.drum_radius_mm, p.lead_mm_per_rev)
        self.effort_names = {a: motor_names(a)[:3] for a in HAND_OF}
        self.jaw_names = motor_names('lifter')[3:]
        # the drives' efforts: in real time the newest when the force is due (no wake-up
        # per bus cycle); under sim time every cycle, by stamp, and the force waits for it
        if self.sim_time:
            self.effort_gate = {a: Gate(True, p.effort_delay_s) for a in HAND_OF}
            for a in HAND_OF:
                self.create_subscription(JointState, f'{a}/actuators/measured_js',
                                         lambda m, a=a: self.on_motors(a, m), self.qos_stream)
            self.force_join = {a: Join([self.effort_gate[a]], lambda t, out, stamp, dt, a=a:
                                       self.publish_force(a, out, stamp, dt, self.efforts_at(a, t)))
                               for a in HAND_OF}
            # a graph without the arms (a replayed console) renders the boundary spring only
            self.motor_topics = {a: self.resolve_topic_name(f'{a}/actuators/measured_js')
                                 for a in HAND_OF}
            self.optional_inputs = set(self.motor_topics.values())
            self._drives_seen: set[str] = set()
        else:
            self.motors = {a: self.create_polled_subscription(
                JointState, f'{a}/actuators/measured_js') for a in HAND_OF}
        self.gripper = {h: 0.0 for h in HAND_OF.values()}
        self.grip_samples: dict[str, deque[tuple[int, float]]] = {
            h: deque(maxlen=64) for h in HAND_OF.values()}      # sim time: by stamp
        self.samples = {a: 0 for a in HAND_OF}
        qs = self.qos_stream
        self.sp_pub = {a: self.create_publisher(PoseStamped, f'{a}/setpoint_cp', qs)
                       for a in HAND_OF}
        self.sp_msg = {a: PoseStamped() for a in HAND_OF}
        for a, m in self.sp_msg.items():
            m.header.frame_id = f'{a}_base'
        self.tool_pub = {a: self.create_publisher(JointState, f'{a}/tool/setpoint_js', qs)
                         for a in HAND_OF}
        self.force_pub = {h: self.create_publisher(WrenchStamped, f'console/{h}/servo_cf', qs)
                          for h in HAND_OF.values()}
        self.grip_force_pub = self.create_publisher(
            JointState, f'console/{HAND_OF["lifter"]}/gripper/servo_jf', qs)
        for arm, hand in HAND_OF.items():
            self.create_subscription(PoseStamped, f'console/{hand}/measured_cp',
                                     lambda m, a=arm: self.on_pose(a, m), qs)
            self.create_subscription(JointState, f'console/{hand}/gripper/measured_js',
                                     lambda m, h=hand: self.on_gripper(h, m), qs)
        self.watch = TeleopWatch(self, p.devices, p.state_timeout_s, p.auto_enable,
                                 on_change=self.on_teleop_state)
        self.console_wd = self.create_watchdog(
            'console', p.console_timeout_s, 'hold', action='both arms held',
            stale_cb=lambda _: self.watch.console(False),
            fresh_cb=lambda _: self.watch.console(True))
        self.add_status('mapping', lambda: (0, ', '.join(
            f'{a} {"engaged" if m.engaged else "idle"}' for a, m in self.maps.items()), {
            'rejected_samples': sum(m.rejected for m in self.maps.values())}))

    def on_parameters(self, names: set[str]) -> None:
        """The live mapping settings into the running mapping (both hands share it); a new
        scale applies from the engagement point on, so the arm does not jump."""
        p, cfg = self.p, self.cfg
        cfg.scale, cfg.tool_rate_rad_s, cfg.pitch_scale = p.scale, p.tool_rate_rad_s, p.pitch_scale
        cfg.spring_n_per_mm = p.spring_n_per_mm
        cfg.force_scale, cfg.max_force_n = p.force_scale, p.max_force_n
        cfg.grip_force_scale, cfg.max_grip_force_n = p.grip_force_scale, p.max_grip_force_n
        cfg.insertion_min_mm, cfg.insertion_max_mm = p.insertion_min_mm, p.insertion_max_mm
        if names & {'scale', 'pitch_scale'}:
            for m in self.maps.values():
                m.recentre()

    def on_teleop_state(self, old: str, new: str) -> None:
        """Leaving ENABLED: both arms hold at once (the next engagement re-centres)."""
        if not self.watch.following:
            for m in self.maps.values():
                m.engaged = False

    def on_gripper(self, hand: str, msg: JointState) -> None:
        if not msg.position:
            return
        if self.sim_time:
            self.grip_samples[hand].append((stamp_ns(msg.header.stamp), float(msg.position[0])))
        else:
            self.gripper[hand] = float(msg.position[0])

    def gripper_before(self, hand: str, t_ns: int) -> float:
        """Sim time: the hand's gripper opening of its latest sample stamped before ``t_ns``.
        The console publishes a sample's pose before its gripper, and across processes which
        of the two comes first is DDS's: the same tick's gripper is never used, in any
        deployment (in real time nothing is queued: simply the latest)."""
        q = self.grip_samples[hand]
        while q and q[0][0] < t_ns:
            self.gripper[hand] = q.popleft()[1]
        return self.gripper[hand]

    def on_pose(self, arm: str, msg: PoseStamped) -> None:
        self.console_wd.feed()
        self.count(f'{HAND_OF[arm]}/measured_cp')
        self.record_latency(msg.header.stamp, 'from_console')
        hand = HAND_OF[arm]
        parsed = pose_parts(msg.pose)
        m = self.maps[arm]
        if parsed is None:
            pos, master_pitch = np.full(3, np.nan), float('nan')
        else:
            pos, quat = parsed
            pos = pos / MM                     # the core in mm
            master_pitch = pitch(quat)
        if self.console_wd.stale:
            return
        stamp = msg.header.stamp
        out = m.update(pos, master_pitch, self.gripper_before(hand, stamp_ns(stamp)),
                       self.watch.following)
        self.samples[arm] += 1
        n = self.samples[arm]
        if n % self.p.publish_every == 0:      # the tremor filter is the anti-alias filter
            self.sp_pub[arm].publish(fill_pose(self.sp_msg[arm], out.target_mm * MM,
                                               stamp=stamp))
            self.count(f'{arm}/setpoint_cp')
        if n % self.p.tool_publish_every == 0:
            self.tool_pub[arm].publish(joint_state(TOOLS[arm], tool_setpoints(arm, out, self.cfg),
                                                   stamp))
            dt = self.p.tool_publish_every / self.p.rate_hz
            if not self.sim_time:
                self.publish_force(arm, out, stamp, dt, motor_values(self.motors[arm].latest()))
            elif not self.drives_publish(arm):            # a graph without the arms
                self.publish_force(arm, out, stamp, dt, None)
            else:
                self.force_join[arm].trigger(stamp_ns(stamp), out, stamp, dt)

    def drives_publish(self, arm: str) -> bool:
        """Sim time: whether the arm's drives publish their samples, by discovery (known
        before t = 0: the clock master starts a settling second after every node is ready),
        not by whether one has come yet: across processes the order of the first drive
        sample and the first console sample is DDS's, and the force must not depend on it.
        Once true, kept."""
        if arm not in self._drives_seen:
            if self.count_publishers(self.motor_topics[arm]) == 0:
                return False
            self._drives_seen.add(arm)
        return True

    def on_motors(self, arm: str, msg: JointState) -> None:
        """Sim time: every bus cycle of the arm's drives, by stamp."""
        self.effort_gate[arm].put(stamp_ns(msg.header.stamp), motor_values(msg))
        self.force_join[arm].retry()

    def efforts_at(self, arm: str, t_ns: int) -> Motors | None:
        """Sim time: the arm's drives at the bus cycle the gate gives for a console sample
        stamped ``t_ns``."""
        got = self.effort_gate[arm].at(t_ns)
        return None if got is None else got[1]

    def publish_force(self, arm: str, out, stamp, dt: float, motors: Motors | None) -> None:
        """The force the hand feels (and, for the lifter, the gripper's), from ``motors``
        (the drives' names, efforts and velocities)."""
        f = self.feedback[arm].update(self.tip_force(arm, out.theta, motors), out.force_n,
                                      out.engaged, dt)
        w = WrenchStamped()
        w.header.stamp = stamp
        w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = (float(v) for v in f)
        self.force_pub[HAND_OF[arm]].publish(w)
        if arm == 'lifter':
            g = self.grip_feedback.update([self.grip_force(motors)], 0.0, out.engaged, dt)
            self.grip_force_pub.publish(joint_state(['gripper'], [], stamp,
                                                    effort=[float(g[0])]))

    @staticmethod
    def _efforts(motors: Motors | None, names: list[str],
                 friction: list[float]) -> np.ndarray | None:
        """The efforts (N m) of the motors ``names``, their drives' friction taken off; None
        without them."""
        if motors is None:
            return None
        name, effort, velocity = motors
        try:
            idx = [name.index(n) for n in names]
        except ValueError:                       # a motor missing from the message
            return None
        return friction_compensated([effort[i] for i in idx], [velocity[i] for i in idx],
                                    friction)

    def tip_force(self, arm: str, theta: np.ndarray, motors: Motors | None) -> np.ndarray:
        """The tip force (N, arm base frame) the arm's drives hold against, from the efforts
        of its insertion and pair motors, at the commanded bend; zero without them."""
        tau = None if self.p.force_scale == 0.0 else self._efforts(
            motors, self.effort_names[arm], self.p.drive_friction_nm)
        return np.zeros(3) if tau is None else tip_force_from_efforts(theta, self.geom,
                                                                      self.tr, tau)

    def grip_force(self, motors: Motors | None) -> float:
        """The force (N) the lifter's jaws hold a fold with, from their drives' efforts on
        the nominal jaw length; zero without them."""
        tau = None if self.p.grip_force_scale == 0.0 else self._efforts(
            motors, self.jaw_names, [self.p.jaw_friction_nm] * 2)
        return 0.0 if tau is None else grip_force_from_efforts(tau, self.p.jaw_length_mm)


def main() -> None:
    run_node(Teleop)


if __name__ == '__main__':
    main()
