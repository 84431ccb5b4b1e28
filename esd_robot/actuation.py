"""Actuator <-> configuration map of one arm (robot-specific): two antagonistic wire pairs.

Seed convention (Appendix A15-A18): s - l_i = theta d cos(phi_i), so
l1 = s + d theta_x, l2 = s + d theta_y, l3 = s - d theta_x, l4 = s - d theta_y.
One motor drives each antagonistic pair (pulls one wire, pays out the other), so the
actuator coordinates are the pair displacements u = [l1 - s, l2 - s] = d theta, plus the
insertion. Motor angles follow from the drum radius (wires) and the lead screw (insertion).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WireGeometry:
    s_mm: float = 30.0           # backbone length of the continuum section
    d_mm: float = 2.5            # wire offset from the backbone

    def wire_lengths(self, theta: np.ndarray) -> np.ndarray:
        """[l1, l2, l3, l4] (A15-A16)."""
        tx, ty = theta
        s, d = self.s_mm, self.d_mm
        return np.array([s + d * tx, s + d * ty, s - d * tx, s - d * ty])

    def theta_from_wires(self, l: np.ndarray) -> np.ndarray:
        """theta_x = (l1 - s)/d, theta_y = (l2 - s)/d (A17)."""
        return np.array([(l[0] - self.s_mm) / self.d_mm, (l[1] - self.s_mm) / self.d_mm])

    def pair_displacement(self, theta: np.ndarray) -> np.ndarray:
        """u = [l1 - s, l2 - s] = d theta."""
        return self.d_mm * np.asarray(theta, dtype=float)

    @property
    def jacobian(self) -> np.ndarray:
        """J_q = dtheta/du = diag(1/d, 1/d) (A18); constant, so never singular."""
        return np.eye(2) / self.d_mm


@dataclass(frozen=True)
class Transmission:
    """Actuator coordinate <-> motor angle: wire pairs on a drum, insertion on a lead screw."""

    drum_radius_mm: float = 4.0
    lead_mm_per_rev: float = 2.0

    def motor_from_pair(self, u_mm: float) -> float:
        return u_mm / self.drum_radius_mm

    def pair_from_motor(self, phi: float) -> float:
        return phi * self.drum_radius_mm

    def motor_from_insertion(self, d_mm: float) -> float:
        return d_mm * 2.0 * np.pi / self.lead_mm_per_rev

    def insertion_from_motor(self, phi: float) -> float:
        return phi * self.lead_mm_per_rev / (2.0 * np.pi)


def motor_limits(tr: Transmission, insertion_mm: tuple[float, float], pair_limit_mm: float,
                 tool_limit_rad: float, n_tools: int) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) of one arm's motor angles, rad: [insertion, pair x, pair y, tools...]: the
    servo drive's clamp, and what a command outside of is out of limits."""
    lo_ins, hi_ins = (tr.motor_from_insertion(x) for x in insertion_mm)
    pair = tr.motor_from_pair(pair_limit_mm)
    lo = np.array([lo_ins, -pair, -pair] + [-tool_limit_rad] * n_tools)
    hi = np.array([hi_ins, pair, pair] + [tool_limit_rad] * n_tools)
    return lo, hi
