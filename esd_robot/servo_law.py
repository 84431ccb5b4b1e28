"""The ESD motors' position servo, one bus cycle at a time (pure; nodes/servo_drive.py wires
it to the encoder samples and setpoints).

Each cycle the command moves toward its goal (the setpoint extrapolated to the sample, the
tool angles, within the motor limits) by at most ``max_speed * dt``: a step change of the
setpoint never asks the motors for more than their speed. (The following error's watch is
every drive's: nodekit.safety.following.)
"""
from __future__ import annotations

import numpy as np

from nodekit.filters import extrapolated
from nodekit.arrays import clip


def servo_command(prev: np.ndarray, target: np.ndarray, vel: np.ndarray, tool: np.ndarray,
                  t_ns: int, t_sp_ns: int, lo: np.ndarray, hi: np.ndarray,
                  max_speed_rad_s: float, dt: float, max_extrapolation_s: float) -> np.ndarray:
    """The motor command of the bus cycle at ``t_ns`` after ``prev``: the insertion and pair
    motors toward ``target`` (rad, stamped ``t_sp_ns``, moving at ``vel``) extrapolated to
    ``t_ns`` (at most ``max_extrapolation_s``), the tool motors toward ``tool``, clamped to
    [lo, hi], at most ``max_speed_rad_s * dt`` from ``prev``."""
    goal = np.empty_like(prev)
    goal[:3] = extrapolated(target, vel, t_ns, t_sp_ns, max_extrapolation_s)
    goal[3:] = tool
    clip(goal, lo, hi, out=goal)
    step = max_speed_rad_s * dt
    return prev + clip(goal - prev, -step, step)
