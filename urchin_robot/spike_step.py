"""One physics step of the twelve spikes, compiled: the mock's inner loop (1 kHz).

What plant.SpikePlant documents, per spike: the contact point x_e (eq. 1.7) and the columns
of its Jacobian (kinematics.contact, contact_jacobian); the ground's spring-damper normal
force and Coulomb-limited stick at the touchdown point; D(q) diagonal (eq. 4.1,
dynamics.inertia), C(q, q_dot) q_dot from D's Christoffel symbols (dynamics.
coriolis_times_qdot) and g(q) (eq. 4.3, dynamics.gravity, gravity along the spike frame's
+y); the actuators' inertia and damping, the damping implicit; the d_3 stops. Then the
massless body sinks until its stance feet carry its weight and slides by their mean
deflection (the odometry). At twelve spikes numpy's per-call cost, not the arithmetic, is
what a vectorised step costs (~150 us); written out per spike and compiled with numba it is
a few microseconds. test/test_urchin_spike_step.py checks it against the functions of dynamics.py
and kinematics.py.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from urchin_robot.dynamics import I_LINK

N = 12
# the columns of the per-spike table ``units``: each spike as built
AI1, AI2, AI3, C1, C2, C3, M_PRISM_, M_CYL_, C_PRISM_ = range(9)
UNIT_COLUMNS = 9


@numba.njit(cache=True, fastmath=False)
def spike_step(q, qd, tau, anchor_x, anchor_z, in_contact, force, lower, rot, dt, sink,
               consts, units):   # pragma: no cover - compiled; tested through SpikePlant
    """Advance q, qd (3, 12, joint-major) by dt under tau (3, 12), in place, with the
    anchors, contact flags and forces (12, 3); returns (sink, body shift x, y). units[i]:
    spike i's actuator inertias, dampings and link masses (UNIT_COLUMNS)."""
    r_c, k_p, ground_y, k_g, c_g, mu, settle, weight, g = consts[0:9]
    lo, hi = consts[9], consts[10]
    x0n = np.empty(N)
    x1n = np.empty(N)
    x2n = np.empty(N)
    fn_sum = 0.0
    ground = ground_y - sink
    for i in range(N):
        th1, th2, d3 = q[0, i], q[1, i], q[2, i]
        w1, w2, w3 = qd[0, i], qd[1, i], qd[2, i]
        s1, c1 = math.sin(th1), math.cos(th1)
        s2, c2 = math.sin(th2), math.cos(th2)
        length = d3 + r_c + k_p
        s2l, c2l = s2 * length, c2 * length
        j1x, j1y = -s1 * s2l, c1 * s2l                      # dx/dtheta_1 (z: 0)
        j2x, j2y, j2z = c1 * c2l, s1 * c2l, s2l             # dx/dtheta_2
        j3x, j3y, j3z = c1 * s2, s1 * s2, -c2               # dx/dd_3
        x0, x1, x2 = j1y, s1 * s2l + r_c, -c2l              # eq. 1.7
        v0 = j1x * w1 + j2x * w2 + j3x * w3
        v1 = j1y * w1 + j2y * w2 + j3y * w3
        v2 = j2z * w2 + j3z * w3
        # ground contact
        depth = x1 - ground
        touching = lower[i] and depth > 0.0
        if not (touching and in_contact[i]):                # in the air, or touching down
            anchor_x[i], anchor_z[i] = x0, x2
        in_contact[i] = touching
        fx = fy = fz = 0.0
        if touching:
            fn = max(k_g * depth + c_g * v1, 0.0)
            fx = k_g * (anchor_x[i] - x0) - c_g * v0
            fz = k_g * (anchor_z[i] - x2) - c_g * v2
            tang = math.hypot(fx, fz)
            if tang > mu * fn:                              # Coulomb: limited, re-anchored
                scale = mu * fn / max(tang, 1e-12)
                fx *= scale
                fz *= scale
                anchor_x[i], anchor_z[i] = x0, x2
            fy = -fn                                        # pushes the foot up (-y)
            fn_sum += fn
        force[i, 0], force[i, 1], force[i, 2] = fx, fy, fz
        # D (diagonal), C q_dot, g, J^T F
        ai1, ai2, ai3 = units[i, 0], units[i, 1], units[i, 2]
        c1_d, c2_d, c3_d = units[i, 3], units[i, 4], units[i, 5]
        M_PRISM, M_CYL, C_PRISM = units[i, 6], units[i, 7], units[i, 8]
        rr = 0.5 * d3 + k_p                                 # the cylinder's centre
        fp = M_CYL * rr
        f = fp * rr + M_PRISM * C_PRISM ** 2
        d11_2 = 2.0 * s2 * c2 * f                           # dD11/dq2
        d11_3 = s2 * s2 * fp                                # dD11/dq3 (dD22/dq3 = fp)
        m1 = s2 * s2 * f + 2.0 * I_LINK + ai1
        m2 = f + 2.0 * I_LINK + ai2
        m3 = M_CYL + ai3
        lever = M_PRISM * C_PRISM + M_CYL * rr
        cq1 = d11_2 * w1 * w2 + d11_3 * w1 * w3
        cq2 = -0.5 * d11_2 * w1 * w1 + fp * w2 * w3
        cq3 = -0.5 * d11_3 * w1 * w1 - 0.5 * fp * w2 * w2
        g1 = -g * c1 * s2 * lever                           # gravity(q, -g)
        g2 = -g * s1 * c2 * lever
        g3 = -g * M_CYL * 0.5 * s1 * s2
        rhs1 = tau[0, i] + (j1x * fx + j1y * fy) - cq1 - g1
        rhs2 = tau[1, i] + (j2x * fx + j2y * fy + j2z * fz) - cq2 - g2
        rhs3 = tau[2, i] + (j3x * fx + j3y * fy + j3z * fz) - cq3 - g3
        w1 = (m1 * w1 + dt * rhs1) / (m1 + dt * c1_d)       # implicit in the damping
        w2 = (m2 * w2 + dt * rhs2) / (m2 + dt * c2_d)
        w3 = (m3 * w3 + dt * rhs3) / (m3 + dt * c3_d)
        th1 += dt * w1
        th2 += dt * w2
        d3 += dt * w3
        if d3 < lo or d3 > hi:                              # the d_3 stops
            d3 = min(max(d3, lo), hi)
            w3 = 0.0
        q[0, i], q[1, i], q[2, i] = th1, th2, d3
        qd[0, i], qd[1, i], qd[2, i] = w1, w2, w3
        x0n[i], x1n[i], x2n[i] = x0 + dt * v0, x1 + dt * v1, x2 + dt * v2
    # the body sinks until its stance feet carry its weight (massless, first order)
    sink += dt * settle * (weight - fn_sum) / k_g
    sink = min(max(sink, -0.02), 0.02)
    # odometry: the stance feet's mean deflection in the body frame (horizontal)
    n = 0
    sx = sy = 0.0
    ground = ground_y - sink
    for i in range(N):
        if in_contact[i]:
            d0, d1, d2 = x0n[i] - anchor_x[i], x1n[i] - ground, x2n[i] - anchor_z[i]
            sx += rot[i, 0, 0] * d0 + rot[i, 0, 1] * d1 + rot[i, 0, 2] * d2
            sy += rot[i, 1, 0] * d0 + rot[i, 1, 1] * d1 + rot[i, 1, 2] * d2
            n += 1
    if n == 0:
        return sink, 0.0, 0.0
    sx /= n
    sy /= n
    for i in range(N):                    # the stance anchors move by R^T (sx, sy, 0)
        if in_contact[i]:
            anchor_x[i] += rot[i, 0, 0] * sx + rot[i, 1, 0] * sy
            anchor_z[i] += rot[i, 0, 2] * sx + rot[i, 1, 2] * sy
    return sink, sx, sy
