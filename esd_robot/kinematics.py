"""Constant-curvature continuum section in the axis-angle configuration space (robot-independent).

Configuration: the bending vector theta = [theta_x, theta_y], a rotation vector in the base
XY plane (|theta| = bending angle, theta/|theta| = bending axis). Task: pointing direction t
(the tip's z axis) and tip position P of a section of backbone length s, plus an insertion
d_ins along the channel axis. Every map here is smooth through theta = 0: the functions of
th = |theta| that would divide by th are evaluated by their Taylor series for small th.
Equations of the ESD platform paper's Appendix A1-A22 (docs/references.md).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

BEND_LIMIT_RAD = np.deg2rad(120.0)          # seed section 2.3
INSERTION_RANGE_MM = (0.0, 60.0)            # the insertion stage's travel (project's choice)
_SMALL = 1e-4                               # below this th, use the series


def _f(th: float) -> tuple[float, float, float, float]:
    """f1 = sin(th)/th, f2 = (1 - cos th)/th^2, g1 = f1'(th)/th, g2 = f2'(th)/th."""
    if th < _SMALL:
        t2 = th * th
        return (1.0 - t2 / 6.0 + t2 * t2 / 120.0,
                0.5 - t2 / 24.0 + t2 * t2 / 720.0,
                -1.0 / 3.0 + t2 / 30.0 - t2 * t2 / 840.0,
                -1.0 / 12.0 + t2 / 180.0 - t2 * t2 / 6720.0)
    s, c = math.sin(th), math.cos(th)        # scalars: math, not numpy (10x cheaper)
    return (s / th, (1.0 - c) / th**2, (th * c - s) / th**3,
            (th * s - 2.0 * (1.0 - c)) / th**4)


def rotation(theta: np.ndarray) -> Rotation:
    """Tip frame rotation R = I + sin(th) K + (1 - cos th) K^2 (Rodrigues, A5)."""
    return Rotation.from_rotvec([theta[0], theta[1], 0.0])


def pointing(theta: np.ndarray) -> np.ndarray:
    """t(theta) = R z = [ty sin(th)/th, -tx sin(th)/th, cos th] (A6)."""
    tx, ty = theta
    th = math.hypot(tx, ty)
    f1 = _f(th)[0]
    return np.array([ty * f1, -tx * f1, math.cos(th)])


def tip_position(theta: np.ndarray, s: float, d_ins: float = 0.0) -> np.ndarray:
    """P(theta) = s (1-cos th)/th^2 [ty, -tx, 0] + s sin(th)/th z, plus d_ins z (A7-A8)."""
    tx, ty = theta
    f1, f2, _, _ = _f(math.hypot(tx, ty))
    return np.array([s * f2 * ty, -s * f2 * tx, s * f1 + d_ins])


def jacobian_pointing(theta: np.ndarray) -> np.ndarray:
    """dt/dtheta (3x2), -> [[0,1],[-1,0],[0,0]] at theta = 0 (A19)."""
    tx, ty = theta
    f1, _, g1, _ = _f(float(np.hypot(tx, ty)))
    return np.array([[g1 * tx * ty, f1 + g1 * ty * ty],
                     [-(f1 + g1 * tx * tx), -g1 * tx * ty],
                     [-f1 * tx, -f1 * ty]])


def jacobian_position(theta: np.ndarray, s: float) -> np.ndarray:
    """dP/dtheta (3x2) of the bent section (A20)."""
    tx, ty = theta
    _, f2, g1, g2 = _f(float(np.hypot(tx, ty)))
    return s * np.array([[g2 * tx * ty, f2 + g2 * ty * ty],
                         [-(f2 + g2 * tx * tx), -g2 * tx * ty],
                         [g1 * tx, g1 * ty]])


def theta_from_pointing(t: np.ndarray) -> np.ndarray:
    """Inverse of t(theta): th = atan2(|t_xy|, t_z), theta = th/sin(th) [-t_y, t_x] (A9)."""
    x, y, z = (float(v) for v in t)
    n = math.sqrt(x * x + y * y + z * z)
    x, y, z = x / n, y / n, z / n
    th = math.atan2(math.hypot(x, y), z)
    k = 1.0 / _f(th)[0]
    return np.array([-y * k, x * k])


def theta_from_tip(p: np.ndarray, s: float) -> np.ndarray:
    """Inverse of P(theta) for a bent-section tip position (insertion removed) (A10)."""
    x, y, z = p
    th = 2.0 * float(np.arctan2(np.hypot(x, y), z))
    k = 1.0 / (s * _f(th)[1])
    return np.array([-y * k, x * k])


def radial_reach(th: float, s: float) -> float:
    """rho(th) = s (1 - cos th)/th: distance of the tip from the channel axis."""
    return s * th * _f(th)[1]


def solve_tip_target(p: np.ndarray, s: float, limit: float = BEND_LIMIT_RAD
                     ) -> tuple[np.ndarray, float, bool]:
    """3-D tip target with the insertion free -> (theta, d_ins, reachable).

    rho = |p_xy| = s (1 - cos th)/th fixes th (monotonic on [0, 2.33] rad); the direction of
    p_xy fixes the bending axis; d_ins = z - s sin(th)/th (A11-A12). A target farther from the
    axis than the bending limit allows is projected onto the boundary (reachable = False).
    """
    x, y, z = (float(v) for v in p)
    rho = math.hypot(x, y)
    rho_max = radial_reach(limit, s)
    reachable = rho <= rho_max
    if rho < 1e-12:
        return np.zeros(2), z - s, True
    th = limit if not reachable else _bend_for_reach(rho, s, limit)
    theta = th * np.array([-y, x]) / rho
    return theta, z - s * _f(th)[0], reachable


def _bend_for_reach(rho: float, s: float, limit: float) -> float:
    """th in [0, limit] with radial_reach(th) = rho: Newton from th = 2 rho / s (the small
    bend value), kept inside a bisection bracket; 1e-14 rad in 3-6 steps."""
    lo, hi = 0.0, limit
    th = min(2.0 * rho / s, limit)
    for _ in range(60):
        f1, f2, _, g2 = _f(th)
        err = s * th * f2 - rho                      # radial_reach(th) - rho
        if err > 0.0:
            hi = th
        else:
            lo = th
        slope = s * (f2 + th * th * g2)              # d/dth (s th f2) = s (f2 + th f2')
        step = err / slope if slope > 0.0 else 0.0
        nxt = th - step
        if not lo < nxt < hi:
            nxt = 0.5 * (lo + hi)
        if abs(nxt - th) < 1e-14:
            return nxt
        th = nxt
    return th


def clamp_bend(theta: np.ndarray, limit: float = BEND_LIMIT_RAD) -> tuple[np.ndarray, bool]:
    """Scale theta back onto |theta| <= limit; returns (theta, was_inside)."""
    th = math.hypot(theta[0], theta[1])
    if th <= limit:
        return np.asarray(theta, dtype=float), True
    return np.asarray(theta, dtype=float) * (limit / th), False
