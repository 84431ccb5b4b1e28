"""Position kinematics of the 6-DoF Delta manipulator (seed 002, section 3).

Poses are p = [x, y, z, alpha, beta, gamma] (mm, rad), orientation XYZ Euler intrinsic
(eq. 1). Arm i: base frame R2 = Rz(zeta_i) T(R, a_i, H) Ry(q_i1) Tz(b) Tx(l1) (eqs. 4-5; the
offset b along local Z as eq. 5 writes it), platform joint R1 = M_P Rz(zeta_i) T(r, d_i, h)
(eqs. 2-3), passive link |R1 - R2| = l2 (eq. 6).

- :func:`ik` solves eqs. 6-8 for all arms of many poses at once (both roots, the smaller
  |q| kept) and the secondary coordinates of eqs. 9-12, with the limits of eq. 21.
- :func:`fk` solves the six closure equations |R1_i(p) - R2_i(q_i1)|^2 = l2^2 for p by Newton
  with the analytic Jacobian, warm-started; it fails loudly (:class:`FKError`) when it does
  not converge or lands on another assembly mode, and never returns a wrong pose.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from nodekit.arrays import clip
from delta_robot.closure_newton import (NO_CONVERGENCE, NOT_FINITE, SINGULAR,
                                        actuator_jacobian_into, closure_newton, elbows_into)

Q1_LIMITS = (-math.pi / 2, math.pi / 6)        # eq. 21
Q3_LIMITS = (-math.pi / 9, math.pi / 9)        # eq. 21


@dataclass(frozen=True)
class Geometry:
    """Dimensions of the manipulator (mm, rad); per-arm values are arrays of six."""

    R: float
    H: float
    b: float
    l1: float
    l2: float
    r: float
    h: float
    zeta: np.ndarray           # (6,) arm directions
    a: np.ndarray              # (6,) base offsets along the arm's local Y
    d: np.ndarray              # (6,) platform offsets along the joint's local Y

    @classmethod
    def from_params(cls, R: float, H: float, b: float, l1: float, l2: float, r: float,
                    h: float, zeta_deg: list[float], a: list[float], d: list[float]
                    ) -> 'Geometry':
        arrays = [np.asarray(v, dtype=float) for v in (zeta_deg, a, d)]
        if any(v.shape != (6,) for v in arrays):
            raise ValueError('zeta_deg, a and d need six values each (one per arm)')
        return cls(R, H, b, l1, l2, r, h, np.radians(arrays[0]), arrays[1], arrays[2])

    @cached_property
    def base_points(self) -> np.ndarray:
        """(6, 3) centres of the actuator axes, Rz(zeta) [R, a, H] (computed once: the
        geometry is frozen)."""
        c, s = np.cos(self.zeta), np.sin(self.zeta)
        return _frozen(np.stack([self.R * c - self.a * s, self.R * s + self.a * c,
                                 np.full(6, self.H)], axis=1))

    @cached_property
    def directions(self) -> np.ndarray:
        """(6, 2) cos, sin of each arm's direction zeta (computed once)."""
        return _frozen(np.stack([np.cos(self.zeta), np.sin(self.zeta)], axis=1))

    @cached_property
    def platform_points(self) -> np.ndarray:
        """(6, 3) platform joints in the platform frame, Rz(zeta) [r, d, h] (eq. 2; computed
        once)."""
        c, s = np.cos(self.zeta), np.sin(self.zeta)
        return _frozen(np.stack([self.r * c - self.d * s, self.r * s + self.d * c,
                                 np.full(6, self.h)], axis=1))


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)             # cached: no caller may change it
    return a


def rotation(angles: np.ndarray) -> np.ndarray:
    """Rx(alpha) Ry(beta) Rz(gamma) (eq. 1) for angles (..., 3) -> (..., 3, 3)."""
    a = np.asarray(angles, dtype=float)
    ca, sa = np.cos(a[..., 0]), np.sin(a[..., 0])
    cb, sb = np.cos(a[..., 1]), np.sin(a[..., 1])
    cg, sg = np.cos(a[..., 2]), np.sin(a[..., 2])
    return np.stack([
        np.stack([cb * cg, -cb * sg, sb], -1),
        np.stack([sa * sb * cg + ca * sg, ca * cg - sa * sb * sg, -sa * cb], -1),
        np.stack([-ca * sb * cg + sa * sg, ca * sb * sg + sa * cg, ca * cb], -1)], -2)


def euler_from_matrix(m: np.ndarray) -> np.ndarray:
    """XYZ Euler angles of a rotation matrix with beta in (-pi/2, pi/2) (eq. 19)."""
    alpha = math.atan2(-m[1, 2], m[2, 2])
    beta = math.atan2(m[0, 2], math.hypot(m[0, 0], m[0, 1]))
    gamma = math.atan2(-m[0, 1], m[0, 0])
    return np.array([alpha, beta, gamma])


def platform_joints(g: Geometry, p: np.ndarray) -> np.ndarray:
    """Origins of the frames R1,i in the base frame (eq. 3): p (..., 6) -> (..., 6, 3)."""
    return np.stack(_platform_joint_coords(g, np.asarray(p, dtype=float)), axis=-1)


def _platform_joint_coords(g: Geometry, p: np.ndarray
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x, y, z (..., 6) of the platform joints: R s_i + p written out element by element
    (nine broadcast multiply-adds are several times faster than a batched matmul here)."""
    ca, sa = np.cos(p[..., 3:4]), np.sin(p[..., 3:4])
    cb, sb = np.cos(p[..., 4:5]), np.sin(p[..., 4:5])
    cg, sg = np.cos(p[..., 5:6]), np.sin(p[..., 5:6])
    s = g.platform_points
    sx, sy, sz = s[:, 0], s[:, 1], s[:, 2]
    x = (cb * cg) * sx - (cb * sg) * sy + sb * sz + p[..., 0:1]
    y = (sa * sb * cg + ca * sg) * sx + (ca * cg - sa * sb * sg) * sy - (sa * cb) * sz \
        + p[..., 1:2]
    z = (sa * sg - ca * sb * cg) * sx + (ca * sb * sg + sa * cg) * sy + (ca * cb) * sz \
        + p[..., 2:3]
    return x, y, z


def elbows(g: Geometry, q1: np.ndarray) -> np.ndarray:
    """Origins of the frames R2,i (eq. 5): q1 (..., 6) -> (..., 6, 3)."""
    q1 = np.asarray(q1, dtype=float)
    cq, sq = np.cos(q1), np.sin(q1)
    radial = g.l1 * cq + g.b * sq                   # along the arm's local X
    up = g.b * cq - g.l1 * sq                       # along Z
    c, s = np.cos(g.zeta), np.sin(g.zeta)
    base = g.base_points
    return np.stack([base[:, 0] + radial * c, base[:, 1] + radial * s, base[:, 2] + up], -1)


@dataclass
class IKResult:
    q1: np.ndarray          # (..., 6) actuator angles, rad
    q2: np.ndarray          # (..., 6) secondary coordinates (lower spherical joint)
    q3: np.ndarray
    reachable: np.ndarray   # (...,) every arm has a real root
    within_limits: np.ndarray   # (...,) reachable and inside eq. 21

    @property
    def ok(self) -> np.ndarray:
        return self.within_limits


def ik(g: Geometry, p: np.ndarray, q1_limits: tuple[float, float] = Q1_LIMITS,
       q3_limits: tuple[float, float] = Q3_LIMITS) -> IKResult:
    """Inverse kinematics of every arm for poses p (..., 6), vectorised (eqs. 6-12)."""
    x, y, z = _platform_joint_coords(g, np.asarray(p, dtype=float))     # (..., 6) each
    base = g.base_points
    x, y = x - base[:, 0], y - base[:, 1]                   # from the actuator axis
    c, s = np.cos(g.zeta), np.sin(g.zeta)
    dx = x * c + y * s                                      # along the arm's local X
    dy = y * c - x * s                                      # along its local Y
    dz = z - base[:, 2]
    # eq. 6 as A cos q + B sin q = K, with the elbow offset u(q) = l1 (cq, -sq) + b (sq, cq)
    A = g.l1 * dx + g.b * dz
    B = g.b * dx - g.l1 * dz
    K = 0.5 * (dx * dx + dy * dy + dz * dz + g.l1 ** 2 + g.b ** 2 - g.l2 ** 2)
    # eqs. 7-8: (K + A) t^2 - 2 B t + (K - A) = 0, t = tan(q/2); written in the equivalent
    # form q = atan2(B, A) +/- acos(K / |(A, B)|), which has no division by K + A
    rho = np.hypot(A, B)
    ratio = K / np.where(rho > 0, rho, np.nan)
    reachable_arm = np.abs(ratio) <= 1.0
    phi = np.arctan2(B, A)
    delta = np.arccos(clip(ratio, -1.0, 1.0))
    qa = _wrap(phi + delta)
    qb = _wrap(phi - delta)
    q1 = np.where(np.abs(qa) <= np.abs(qb), qa, qb)         # the root of smaller |q|
    # eqs. 9-12: the platform joint in frame R2 (w), then q3 = asin(wy/l2), q2 from wx, wz
    cq, sq = np.cos(q1), np.sin(q1)
    wx = cq * dx - sq * dz - g.l1
    wz = sq * dx + cq * dz - g.b
    wy = dy
    q3 = np.arcsin(clip(wy / g.l2, -1.0, 1.0))
    q2 = np.arctan2(-wz, wx)        # Ry(q2) Rz(q3) Tx(l2) = w (eq. 11 with Ry's sign)
    reachable = np.all(reachable_arm, axis=-1)
    inside = ((q1 >= q1_limits[0]) & (q1 <= q1_limits[1])
              & (q3 >= q3_limits[0]) & (q3 <= q3_limits[1]))
    return IKResult(q1, q2, q3, reachable, reachable & np.all(inside, axis=-1))


def _max_abs(a: np.ndarray) -> float:
    """max |a| of a small array (two reductions: cheaper than np.abs(a).max())."""
    return max(a.max(), -a.min())


def _wrap(q: np.ndarray) -> np.ndarray:
    return (q + np.pi) % (2 * np.pi) - np.pi


class FKError(RuntimeError):
    """The forward kinematics did not find a pose consistent with the actuator angles."""


class ForwardKinematics:
    """Newton solver of the six closure equations for p, warm-started from the last pose.

    f_i(p) = |R s_i + p_xyz - e_i(q_i1)|^2 - l2^2 = 0 (eqs. 3, 5, 6 read as closure
    equations); df_i/dp_xyz = 2 v_i, df_i/d angle_k = 2 v_i . (w_k x R s_i) with w_alpha = x,
    w_beta = Rx(alpha) y, w_gamma = Rx(alpha) Ry(beta) z (the derivatives of eq. 1).

    ``solve(q1)`` returns p (6,) or raises :class:`FKError`. It is written for one pose at
    the control rate: six unknowns, where numpy's per-call overhead would dominate, so the
    iteration itself is compiled (closure_newton).

    The closure equations have other solutions for the same angles: the platform turned by
    about pi (about z, at z ~ 305 mm instead of 500 mm for the home angles; or flipped about
    x or y at z ~ 400 mm), and the IK maps those back to the same angles on the same branch,
    so the IK cannot tell them apart. The orientation can: every solution's Euler angles
    (canonical, |beta| <= pi/2, wrapped) must stay within ``max_angle_rad`` (the platform's
    joints allow far less; the seed's trajectories turn it by pi/12), checked at every solve.
    A solve whose result moved more than ``check_jump_mm`` from the last pose (or a cold
    start) is also checked against the IK branch. The warm start is predicted from the last
    change only while that change is a steady-rate one (``predict_mm``, ``predict_rad``).
    """

    def __init__(self, g: Geometry, p0: np.ndarray, tol_mm: float = 1e-10,
                 max_iter: int = 20, max_step: float = 50.0, check_jump_mm: float = 20.0,
                 max_angle_rad: float = math.pi / 3, predict_mm: float = 1.0,
                 predict_rad: float = 0.01) -> None:
        self.g = g
        self.p = np.array(p0, dtype=float)
        self._dp = np.zeros(6)                 # the last solve's change: the predictor
        self.tol, self.max_iter, self.max_step = tol_mm, max_iter, max_step
        self.check_jump_mm = check_jump_mm
        self.max_angle = max_angle_rad
        self.predict_mm, self.predict_rad = predict_mm, predict_rad
        self.iterations = 0
        self._cold = True
        self._s = np.ascontiguousarray(g.platform_points, dtype=float)      # (6, 3)
        self._base = np.ascontiguousarray(g.base_points, dtype=float)
        self._dir = np.ascontiguousarray(g.directions)
        self._l2sq = g.l2 * g.l2
        self._elbow = np.empty((6, 3))
        self._work = np.empty((23, 6))                     # the compiled iteration's scratch
        self._piv = np.empty(6, dtype=np.int64)
        # compiled (or loaded from numba's cache) now, not at the first sample
        elbows_into(np.zeros(6), self._base, self._dir, g.l1, g.b, self._elbow)
        closure_newton(self.p.copy(), self._elbow, self._s, self._l2sq, 0.0, 0, 0.0,
                       self._work, self._piv)

    def reset(self, p0: np.ndarray) -> None:
        self.p[:] = p0
        self._dp[:] = 0.0
        self._cold = True

    def solve(self, q1: np.ndarray) -> np.ndarray:
        q1 = np.ascontiguousarray(q1, dtype=float)
        if q1.shape != (6,):
            raise ValueError(f'six actuator angles expected, got shape {q1.shape}')
        g = self.g
        elbows_into(q1, self._base, self._dir, g.l1, g.b, self._elbow)
        # warm start: the last pose moved on by its last change (samples at a steady rate
        # differ by a second-order term, so one Newton step fewer than from the last pose)
        p = self.p + self._dp
        it, worst = closure_newton(p, self._elbow, self._s, self._l2sq,
                                   2.0 * g.l2 * self.tol,            # |f| ~ 2 l2 |dp|
                                   self.max_iter, self.max_step, self._work, self._piv)
        if it == NOT_FINITE:
            raise FKError('closure residual not finite')
        if it == SINGULAR:
            raise FKError(f'singular closure Jacobian at p = {p}')
        if it == NO_CONVERGENCE:
            raise FKError(f'no convergence in {self.max_iter} iterations '
                          f'(closure residual {worst:.3g} mm^2)')
        self.iterations = it
        turn = _max_abs(p[3:])
        if turn > self.max_angle:
            p[3:] = euler_from_matrix(rotation(p[3:]))   # the same rotation (eq. 19)
            turn = _max_abs(p[3:])
            if turn > self.max_angle:
                raise FKError(f'converged to a pose of another assembly mode (turned by '
                              f'{turn:.2f} rad, z = {p[2]:.1f} mm)')
        jump = float(np.abs(p[:3] - self.p[:3]).max())
        if self._cold or jump > self.check_jump_mm:
            # another assembly mode also closes the chains: accept p only if the IK maps it
            # back to the same actuator angles (the seed's smaller-|q| branch)
            back = ik(self.g, p, (-math.pi, math.pi), (-math.pi, math.pi))
            if not back.reachable or float(np.abs(back.q1 - q1).max()) > 1e-6:
                raise FKError('converged to a pose of another assembly mode')
        self._cold = False
        np.subtract(p, self.p, out=self._dp)
        if _max_abs(self._dp[:3]) > self.predict_mm or _max_abs(self._dp[3:]) > self.predict_rad:
            self._dp[:] = 0.0                  # not a steady-rate change: do not extrapolate
        self.p[:] = p
        return p.copy()


def actuator_jacobian(g: Geometry, p: np.ndarray, q1: np.ndarray | None = None) -> np.ndarray:
    """dq1/dp (6 x 6; rad per mm, rad per rad) at pose ``p`` with the angles ``q1`` (the IK's
    if not given), from the closure equations (closure_newton.actuator_jacobian_into,
    compiled: a few microseconds; the plant takes it for the platform's inertia and weight as
    the actuators see them, and the servo for its gravity feed-forward)."""
    p = np.ascontiguousarray(p, dtype=float)
    q1 = ik(g, p, (-7.0, 7.0), (-7.0, 7.0)).q1 if q1 is None else \
        np.ascontiguousarray(q1, dtype=float)
    elbow, out, work = np.empty((6, 3)), np.empty((6, 6)), np.empty((23, 6))
    elbows_into(q1, g.base_points, g.directions, g.l1, g.b, elbow)
    actuator_jacobian_into(p, q1, elbow, g.platform_points, g.directions, g.l1, g.b, work, out)
    return out
