"""Scripted master-console motions: the circle of the experiment, a figure-eight, hold.

The circle is chosen so that the bending vector theta_d traces a circle of amplitude A
(rad) and period T (s): the master moves so that, through the teleop scaling, the arm tip
follows P(theta_d(t)) at constant insertion. A radial ramp (raised cosine) leads from the
straight posture onto the circle, so engaging at the centre never jumps.

The wrist moves with the motion (seed 000, Fig. 6: the pitch drives the distal tool): on the
circle and the figure-eight the pitch swings by +/- ``wrist_rad`` once per period (a sine),
the roll by half of that, the yaw out to half of it and back (1 - cos); all are zero at
every whole period, so the ramp and the end of the script hold the wrist level. The master
console's right hand mirrors the left's wrist (console.nodes.master_console.MIRROR), and
presses forward once per period (``press_mm`` at the tip, through the teleop scaling: the
dissector's knife pushed into the tissue ahead of it and back).

The arm is a plug-in: the hand follows ``tip(theta)``, the tip (mm) of the arm the script is
computed for at the bending ``theta`` (the master console names it by a parameter,
``script_arm``: the ESD's continuum section, esd_robot.kinematics.tip_position).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

MOTIONS = ('circle', 'figure8', 'hold')
TipOf = Callable[[np.ndarray], np.ndarray]     # bending theta (rad, 2) -> the arm's tip (mm)


@dataclass
class ScriptConfig:
    motion: str = 'circle'
    amplitude_rad: float = 0.6
    period_s: float = 8.0
    cycles: float = 2.0
    ramp_s: float = 2.0
    start_s: float = 1.0          # operator present at 0.5 s, motion from start_s
    scale: float = 0.25           # teleop scaling the script is computed for
    gripper_rad: float = 0.2
    wrist_rad: float = 0.3        # pitch amplitude of the wrist
    press_mm: float = 3.0         # the right hand's forward press, at the tip
    grasp_rad: float = 0.18       # the left hand's gripper closes by this once per period


def theta_path(cfg: ScriptConfig, t: float) -> np.ndarray:
    """theta_d at script time t (before the start: straight)."""
    tm = t - cfg.start_s
    if cfg.motion == 'hold' or tm <= 0.0:
        return np.zeros(2)
    A, w = cfg.amplitude_rad, 2.0 * np.pi / cfg.period_s
    if tm < cfg.ramp_s:
        a = A * (0.5 - 0.5 * np.cos(np.pi * tm / cfg.ramp_s))
        return np.array([a, 0.0]) if cfg.motion == 'circle' else np.zeros(2)
    tc = min(tm - cfg.ramp_s, cfg.cycles * cfg.period_s)
    if cfg.motion == 'circle':
        return A * np.array([np.cos(w * tc), np.sin(w * tc)])
    return A * np.array([np.sin(w * tc), 0.5 * np.sin(2.0 * w * tc)])     # figure-eight


def _swing_phase(cfg: ScriptConfig, t: float) -> float | None:
    """The phase (rad) of the swing after the ramp, once per period, frozen at the end of
    the cycles; None before it and while the motion holds."""
    tm = t - cfg.start_s - cfg.ramp_s
    if cfg.motion == 'hold' or tm <= 0.0:
        return None
    return 2.0 * np.pi / cfg.period_s * min(tm, cfg.cycles * cfg.period_s)


def wrist_path(cfg: ScriptConfig, t: float) -> np.ndarray:
    """The left hand's wrist (roll, pitch, yaw) rad at script time t: level until the ramp
    ends, then one swing per period (level again at every whole period)."""
    phase = _swing_phase(cfg, t)
    if phase is None:
        return np.zeros(3)
    s = np.sin(phase)
    return cfg.wrist_rad * np.array([0.5 * s, s, 0.25 * (1.0 - np.cos(phase))])


def press_path(cfg: ScriptConfig, t: float) -> np.ndarray:
    """The right hand's position (mm) at script time t: forward (+z) and back, raised cosine,
    once per period after the ramp; at rest otherwise."""
    phase = _swing_phase(cfg, t)
    if phase is None:
        return np.zeros(3)
    return np.array([0.0, 0.0, 0.5 * (1.0 - np.cos(phase)) * cfg.press_mm / cfg.scale])


def grip_path(cfg: ScriptConfig, t: float) -> float:
    """The left hand's gripper (rad) at script time t: ``gripper_rad`` open, closing by
    ``grasp_rad`` and opening again (raised cosine) once per period after the ramp."""
    phase = _swing_phase(cfg, t)
    close = 0.0 if phase is None else 0.5 * (1.0 - np.cos(phase)) * cfg.grasp_rad
    return max(cfg.gripper_rad - close, 0.0)


def duration(cfg: ScriptConfig) -> float:
    return cfg.start_s + cfg.ramp_s + cfg.cycles * cfg.period_s + 1.0


def master_sample(cfg: ScriptConfig, t: float, tip_of: TipOf
                  ) -> tuple[np.ndarray, float, bool, bool]:
    """(master position mm, gripper rad, operator present, clutch) at script time t: the hand
    where the arm's tip (``tip_of``) goes, from the straight arm, through the scaling."""
    tip = tip_of(theta_path(cfg, t)) - tip_of(np.zeros(2))
    return tip / cfg.scale, grip_path(cfg, t), t >= 0.5, False
