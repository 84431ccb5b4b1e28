"""Master -> arm mapping of one hand (pure logic; the teleop node wires it).

- Follows only when told to (``follow``: the teleop state machine, nodekit.safety.teleop_state,
  says ENABLED: devices ready, operator present, clutch released). Translation is relative:
  arm = scale * (master - master_at_engage) + arm_at_engage, so engaging (or re-engaging
  after a clutch) never makes the arm jump; not following holds the arm and re-centres.
- Tremor filter: a 2nd-order Butterworth low-pass on the master position.
- Targets outside the reachable set (the 120 deg bending limit, the insertion range) are
  held at the boundary; the excess is rendered as a spring force on the master.
- The wrist (seed 000, Fig. 6): the hand's pitch points the distal tool, the gripper opens
  it. The pitch is relative like the translation: tool pitch = pitch_at_engage +
  pitch_scale * (hand pitch - hand pitch at engage), within +/- ``pitch_limit_rad``; the
  opening is absolute, the gripper's share of ``opening_max_rad``. Both are rate-limited, so
  engaging never snaps them. ``tool_setpoints`` turns them into each arm's joints: the
  dissector's knife hinge (DoF 7) is the pitch; the lifter's jaws (DoFs 8, 9), angles about
  the tip x axis in one sense, are pitch +/- opening / 2, each within +/- ``jaw_limit_rad``.
- Non-finite master samples and out-of-range gripper values are rejected (last value held).
- Force feedback (``ForceFeedback``): the tip force the teleop estimated from the drives
  (esd_robot.statics, on its nominal model) and the boundary spring, rendered on the hand:
  scaled by ``force_scale``, low-passed, saturated at ``max_force_n``, and zero (the filter
  reset) whenever the arm is not engaged, so a disengaged hand never feels a force. The
  gripper likewise (``ForceFeedback(cfg, gripper=True)``): the force the lifter's jaws hold
  a fold with, estimated from their drives, scaled by ``grip_force_scale``, saturated at
  ``max_grip_force_n``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from console.omega7 import GRIPPER_MAX_RAD
from nodekit.arrays import clamp
from nodekit.filters import LowPass3

from . import kinematics as kin


@dataclass
class TeleopConfig:
    scale: float = 0.25                  # arm mm per master mm
    tremor_cutoff_hz: float = 8.0
    rate_hz: float = 500.0
    opening_max_rad: float = np.deg2rad(90.0)   # jaws' opening at the gripper's full opening
    jaw_limit_rad: float = np.deg2rad(60.0)     # each jaw about the tip x axis
    tool_rate_rad_s: float = 1.5         # opening / pitch rate limit
    pitch_limit_rad: float = np.deg2rad(60.0)
    pitch_scale: float = 1.0             # tool pitch per hand pitch
    spring_n_per_mm: float = 0.5         # boundary force, per master mm beyond the boundary
    force_scale: float = 1.0             # hand N per tip N
    force_cutoff_hz: float = 5.0         # low-pass of the rendered force
    max_force_n: float = 4.0             # saturation of the rendered force (the device: 12 N)
    grip_force_scale: float = 1.0        # gripper N per N at the jaws' tips
    max_grip_force_n: float = 4.0        # saturation of the gripper's force (the device: 8 N)
    insertion_min_mm: float = kin.INSERTION_RANGE_MM[0]
    insertion_max_mm: float = kin.INSERTION_RANGE_MM[1]


@dataclass
class TeleopOutput:
    target_mm: np.ndarray      # arm tip target (arm base frame)
    theta: np.ndarray          # its bending vector (for the boundary check)
    insertion_mm: float
    jaw_rad: float             # the jaws' opening (rad between them)
    pitch_rad: float           # the tool's pointing (rad about the tip x axis)
    engaged: bool
    force_n: np.ndarray        # spring force to render on the master
    at_boundary: bool


class ArmTeleop:
    def __init__(self, cfg: TeleopConfig, s_mm: float, home_insertion_mm: float) -> None:
        self.cfg, self.s = cfg, s_mm
        self.filter = LowPass3(cfg.tremor_cutoff_hz, cfg.rate_hz)
        self.arm = kin.tip_position(np.zeros(2), s_mm, home_insertion_mm)
        self.theta = np.zeros(2)
        self.insertion = home_insertion_mm
        self.engaged = False
        self.master_at_engage = np.zeros(3)
        self.arm_at_engage = self.arm.copy()
        self.pitch_master_at_engage = 0.0
        self.pitch_at_engage = 0.0
        self.jaw = 0.0
        self.pitch = 0.0
        self.rejected = 0
        self._last_master = np.zeros(3)
        self._last_gripper = 0.0
        self._last_pitch = 0.0

    def recentre(self) -> None:
        """Take the present master and arm positions as the engagement point (a new scale
        then applies from here: no jump)."""
        self.master_at_engage = self.filter.y.copy()
        self.arm_at_engage = self.arm.copy()
        self.pitch_master_at_engage = self._last_pitch
        self.pitch_at_engage = self.pitch

    def _reach(self, target: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, bool]:
        theta, d_ins, ok = kin.solve_tip_target(target, self.s)
        d_clamped = clamp(d_ins, self.cfg.insertion_min_mm, self.cfg.insertion_max_mm)
        ok = ok and d_clamped == d_ins
        return kin.tip_position(theta, self.s, d_clamped), theta, d_clamped, ok

    def update(self, master_mm: np.ndarray, pitch_rad: float, gripper_rad: float,
               follow: bool) -> TeleopOutput:
        cfg, dt = self.cfg, 1.0 / self.cfg.rate_hz
        master_mm = np.asarray(master_mm, dtype=float)
        if not np.all(np.isfinite(master_mm)) or not np.isfinite(pitch_rad):
            self.rejected += 1
            master_mm, pitch_rad = self._last_master, self._last_pitch
        if not (np.isfinite(gripper_rad) and 0.0 <= gripper_rad <= GRIPPER_MAX_RAD + 1e-9):
            self.rejected += 1
            gripper_rad = self._last_gripper
        self._last_master, self._last_pitch, self._last_gripper = (
            master_mm.copy(), pitch_rad, gripper_rad)

        want = bool(follow)
        if want and not self.engaged:            # (re-)engage: re-centre, no jump
            self.filter.reset(master_mm)
            self.master_at_engage = master_mm.copy()
            self.arm_at_engage = self.arm.copy()
            self.pitch_master_at_engage, self.pitch_at_engage = pitch_rad, self.pitch
        self.engaged = want
        filtered = self.filter(master_mm)
        force = np.zeros(3)
        at_boundary = False
        if self.engaged:
            target = self.arm_at_engage + cfg.scale * (filtered - self.master_at_engage)
            reached, theta, d_ins, ok = self._reach(target)
            if not ok:
                at_boundary = True
                force = -cfg.spring_n_per_mm * (target - reached) / cfg.scale
            self.arm, self.theta, self.insertion = reached, theta, d_ins
            jaw_goal = gripper_rad / GRIPPER_MAX_RAD * cfg.opening_max_rad
            pitch_goal = clamp(
                self.pitch_at_engage + cfg.pitch_scale * (pitch_rad - self.pitch_master_at_engage),
                -cfg.pitch_limit_rad, cfg.pitch_limit_rad)
            step = cfg.tool_rate_rad_s * dt
            self.jaw += clamp(jaw_goal - self.jaw, -step, step)
            self.pitch += clamp(pitch_goal - self.pitch, -step, step)
        return TeleopOutput(self.arm.copy(), self.theta.copy(), self.insertion, self.jaw,
                            self.pitch, self.engaged, force, at_boundary)


class ForceFeedback:
    """What the hand feels from one arm, updated every ``dt`` s (the force topic's period):
    a first-order low-pass at ``force_cutoff_hz`` (valid at any update rate). ``gripper``:
    the gripper's force (a 1-vector: the jaws' squeeze, its own scale and saturation)."""

    def __init__(self, cfg: TeleopConfig, gripper: bool = False) -> None:
        self.cfg, self.gripper = cfg, gripper
        self.y = np.zeros(1 if gripper else 3)

    def update(self, sensed_n: np.ndarray, spring_n: np.ndarray | float, engaged: bool,
               dt: float) -> np.ndarray:
        cfg = self.cfg
        scale, limit = ((cfg.grip_force_scale, cfg.max_grip_force_n) if self.gripper else
                        (cfg.force_scale, cfg.max_force_n))
        sensed_n = np.asarray(sensed_n, dtype=float)
        if not engaged or not np.all(np.isfinite(sensed_n)):
            self.y[:] = 0.0                      # and engaging starts from zero: no step
            return np.zeros_like(self.y)
        a = 1.0 - math.exp(-2.0 * math.pi * cfg.force_cutoff_hz * max(dt, 0.0))
        self.y += a * (scale * sensed_n - self.y)
        f = self.y + np.asarray(spring_n, dtype=float)
        n = float(np.linalg.norm(f))
        return f if n <= limit else f * (limit / n)


def tool_setpoints(arm: str, out: TeleopOutput, cfg: TeleopConfig) -> list[float]:
    """The arm's tool joints (esd_robot.joints.TOOLS) from the mapping's pitch and opening:
    the dissector's knife hinge points the knife; the lifter's jaws turn with the pitch and
    open about it (seed 000, Fig. 6), each held within the jaw limit."""
    if arm == 'dissector':
        return [out.pitch_rad]
    half, lim = 0.5 * out.jaw_rad, cfg.jaw_limit_rad
    return [clamp(out.pitch_rad + half, -lim, lim), clamp(out.pitch_rad - half, -lim, lim)]
