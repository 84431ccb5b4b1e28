"""The forward kinematics' Newton iteration on the six closure equations, compiled.

What kinematics.ForwardKinematics documents: f_i(p) = |R(p) s_i + p_xyz - e_i(q_i1)|^2 - l2^2
(eqs. 1, 3, 5, 6), the Jacobian rows [v_i, w_k . (R s_i x v_i)] with w_alpha = x,
w_beta = Rx(alpha) y, w_gamma = R z, a chord (simplified Newton) iteration that refactors the
Jacobian when the residual stops contracting by 100x, steps clipped to max_step. In numpy a
solve costs ~110 us on this VM (per-call overhead on 6-vectors); written out and compiled
with numba a few microseconds. test_delta_kinematics checks the solver through the IK
(round trips over the seed's trajectories, assembly modes, failures).
"""
from __future__ import annotations

import math

import numba
import numpy as np

NOT_FINITE = -1
NO_CONVERGENCE = -2
SINGULAR = -3


@numba.njit(cache=True)
def rotation_xyz(a: float, b: float, c: float, out: np.ndarray) -> None:
    """R = Rx(a) Ry(b) Rz(c) (eq. 1) into out (3, 3)."""
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    cg, sg = math.cos(c), math.sin(c)
    out[0, 0], out[0, 1], out[0, 2] = cb * cg, -cb * sg, sb
    out[1, 0], out[1, 1], out[1, 2] = sa * sb * cg + ca * sg, ca * cg - sa * sb * sg, -sa * cb
    out[2, 0], out[2, 1], out[2, 2] = sa * sg - ca * sb * cg, ca * sb * sg + sa * cg, ca * cb


@numba.njit(cache=True)
def _lu_factor(a: np.ndarray, piv: np.ndarray) -> bool:
    """In-place LU with partial pivoting of a (n, n); False when singular."""
    n = a.shape[0]
    for k in range(n):
        m, best = k, abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > best:
                m, best = i, abs(a[i, k])
        if best < 1e-300:
            return False
        piv[k] = m
        if m != k:
            for j in range(n):
                a[k, j], a[m, j] = a[m, j], a[k, j]
        for i in range(k + 1, n):
            a[i, k] /= a[k, k]
            f = a[i, k]
            for j in range(k + 1, n):
                a[i, j] -= f * a[k, j]
    return True


@numba.njit(cache=True)
def _lu_solve(lu: np.ndarray, piv: np.ndarray, x: np.ndarray) -> None:
    """Solve in place with the factors of _lu_factor."""
    n = lu.shape[0]
    for k in range(n):
        m = piv[k]
        if m != k:
            x[k], x[m] = x[m], x[k]
    for i in range(n):
        for j in range(i):
            x[i] -= lu[i, j] * x[j]
    for i in range(n - 1, -1, -1):
        for j in range(i + 1, n):
            x[i] -= lu[i, j] * x[j]
        x[i] /= lu[i, i]


@numba.njit(cache=True)
def elbows_into(q1: np.ndarray, base: np.ndarray, direction: np.ndarray, l1: float, b: float,
                out: np.ndarray) -> None:
    """The elbows e_i(q_i1) (eqs. 4-5) into out (6, 3); direction (6, 2) = cos, sin zeta."""
    for i in range(6):
        cq, sq = math.cos(q1[i]), math.sin(q1[i])
        radial = l1 * cq + b * sq
        out[i, 0] = base[i, 0] + radial * direction[i, 0]
        out[i, 1] = base[i, 1] + radial * direction[i, 1]
        out[i, 2] = base[i, 2] + b * cq - l1 * sq


@numba.njit(cache=True)
def closure_vectors(p: np.ndarray, s: np.ndarray, elbow: np.ndarray, l2sq: float,
                    rot: np.ndarray, rs: np.ndarray, v: np.ndarray, res: np.ndarray) -> float:
    """At p: R (rot), R s_i (rs), v_i = R s_i + p_xyz - e_i (v) and the closure residuals
    f_i = |v_i|^2 - l2^2 (res), in place; returns max |f_i| (inf if one is not finite)."""
    rotation_xyz(p[3], p[4], p[5], rot)
    worst = 0.0
    for i in range(6):
        acc = 0.0
        for r in range(3):
            x = rot[r, 0] * s[i, 0] + rot[r, 1] * s[i, 1] + rot[r, 2] * s[i, 2]
            rs[i, r] = x
            vi = x + p[r] - elbow[i, r]
            v[i, r] = vi
            acc += vi * vi
        res[i] = acc - l2sq
        if abs(res[i]) > worst or not math.isfinite(res[i]):
            worst = abs(res[i])
    return worst


@numba.njit(cache=True)
def closure_rows(p: np.ndarray, rot: np.ndarray, rs: np.ndarray, v: np.ndarray,
                 jac: np.ndarray) -> None:
    """Half the closure Jacobian df/dp into jac (6, 6): rows [v_i, w_k . (R s_i x v_i)], from
    R (rot), R s_i (rs) and v_i = R s_i + p_xyz - e_i (v) at p."""
    ca, sa = math.cos(p[3]), math.sin(p[3])
    for i in range(6):
        c0 = rs[i, 1] * v[i, 2] - rs[i, 2] * v[i, 1]     # rs_i x v_i
        c1 = rs[i, 2] * v[i, 0] - rs[i, 0] * v[i, 2]
        c2 = rs[i, 0] * v[i, 1] - rs[i, 1] * v[i, 0]
        jac[i, 0], jac[i, 1], jac[i, 2] = v[i, 0], v[i, 1], v[i, 2]  # half df/dp
        jac[i, 3] = c0                                   # w_alpha = x
        jac[i, 4] = ca * c1 + sa * c2                    # w_beta = Rx(alpha) y
        jac[i, 5] = rot[0, 2] * c0 + rot[1, 2] * c1 + rot[2, 2] * c2   # w_gamma = R z


@numba.njit(cache=True)
def actuator_jacobian_into(p: np.ndarray, q1: np.ndarray, elbow: np.ndarray, s: np.ndarray,
                           direction: np.ndarray, l1: float, b: float, work: np.ndarray,
                           out: np.ndarray) -> None:   # pragma: no cover - compiled; tested
    """dq1/dp (6, 6) at p with the angles q1 (elbow = e_i(q1_i)): the closure f_i = |v_i|^2 -
    l2^2 held along a motion, half df_i/dp dp = (v_i . de_i/dq_i) dq_i, so row i is the
    closure row over v_i . de_i/dq_i (de/dq from eqs. 4-5). work (23, 6) scratch."""
    rot = work[0:3, 0:3]
    v = work[9:15, 0:3]
    rs = work[15:21, 0:3]
    closure_vectors(p, s, elbow, 0.0, rot, rs, v, work[21])
    closure_rows(p, rot, rs, v, out)
    for i in range(6):
        cq, sq = math.cos(q1[i]), math.sin(q1[i])
        radial = b * cq - l1 * sq                        # d/dq of l1 cos q + b sin q
        den = (v[i, 0] * radial * direction[i, 0] + v[i, 1] * radial * direction[i, 1]
               + v[i, 2] * (-b * sq - l1 * cq))
        for j in range(6):
            out[i, j] /= den


@numba.njit(cache=True)
def closure_newton(p: np.ndarray, elbow: np.ndarray, s: np.ndarray, l2sq: float,
                   tol_res: float, max_iter: int, max_step: float, work: np.ndarray,
                   piv: np.ndarray) -> tuple:   # pragma: no cover - compiled; tested
    """Iterate p (6, in place) until max |f_i| < tol_res. elbow (6, 3) = e_i(q_i1),
    s (6, 3) the platform points; work (23, 6) scratch, piv (6,) int. Returns
    (iterations or NOT_FINITE / NO_CONVERGENCE / SINGULAR, the last max |f_i|)."""
    rot = work[0:3, 0:3]
    jac = work[3:9]
    v = work[9:15, 0:3]
    rs = work[15:21, 0:3]
    res = work[21]
    step = work[22]
    have_lu = False
    last = math.inf
    worst = math.inf
    for it in range(max_iter + 1):
        worst = closure_vectors(p, s, elbow, l2sq, rot, rs, v, res)
        if worst < tol_res:
            return it, worst
        if not math.isfinite(worst):
            return NOT_FINITE, worst
        if not have_lu or worst > 0.01 * last:
            closure_rows(p, rot, rs, v, jac)
            if not _lu_factor(jac, piv):
                return SINGULAR, worst
            have_lu = True
        last = worst
        n = 0.0
        for i in range(6):
            step[i] = 0.5 * res[i]
        _lu_solve(jac, piv, step)
        for i in range(6):
            n = max(n, abs(step[i]))
        scale = max_step / n if n > max_step else 1.0
        for i in range(6):
            p[i] -= scale * step[i]
    return NO_CONVERGENCE, worst
