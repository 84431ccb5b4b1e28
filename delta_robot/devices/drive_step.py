"""The muscle drives' physics steps, compiled: the Delta mock's inner loop (1 kHz).

What plant.DeltaPlant documents, per step: the twelve proportional valves (first order
behind a dead time, valve.ValveBank), each muscle's Tondu-Lopez force at its contraction
(muscle.static_force) plus its braid's Dahl friction (muscle.DahlFriction), the belt torque
of each drive, and the arms' dynamics coupled through the platform, M(q) q_ddot = tau - g(q)
- c q_dot with M^-1 and g(q) as the plant last refreshed them, semi-implicit Euler, the hard
stops. numpy costs ~90 us a step on these 6- and 12-vectors (its per-call overhead); written
out and compiled with numba a step costs a few microseconds. test_delta_kinematics checks it
against those modules' numpy functions.
"""
from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def drive_steps(n, dt, u, ring, head, pressure, q, qd, friction, tension, minv, gq, c,
                side, side_rp, eps_offset):   # pragma: no cover - compiled; tested via the plant
    """``n`` steps of dt with the valve voltages u (12): every state array in place.
    c = [u_max, p_max, valve a, area, a, b, k, friction_n, friction_per_bar, sigma, r_p,
    viscous, stop_lo, stop_hi]. Returns the valves' ring-buffer head."""
    u_max, p_max, a_v, area, a_tl, b_tl, k_tl = c[0], c[1], c[2], c[3], c[4], c[5], c[6]
    f_n, f_bar, sigma, r_p, visc, lo, hi = c[7], c[8], c[9], c[10], c[11], c[12], c[13]
    depth = ring.shape[0]
    rhs = np.empty(6)
    for _ in range(n):
        for m in range(12):
            # the valve: the command of `depth` steps ago, through its first-order lag
            target = ring[head, m]
            ring[head, m] = min(max(u[m], 0.0), u_max) / u_max * p_max
            p = pressure[m] + a_v * (target - pressure[m])
            pressure[m] = p
            i = m // 2
            eps = eps_offset[m] - side[m] * q[i]          # contraction
            x = 1.0 - k_tl * eps
            static = max(area * p * (a_tl * x * x - b_tl), 0.0)
            v = side_rp[m] * qd[i]                        # lengthening velocity
            fc = max(f_n + f_bar * p * 1e-5, 1e-6)
            fss = fc if v > 0.0 else (-fc if v < 0.0 else 0.0)
            f = fss + (friction[m] - fss) * math.exp(-sigma * abs(v) * dt / fc)
            friction[m] = f
            tension[m] = static + f
        for i in range(6):
            rhs[i] = r_p * (tension[2 * i] - tension[2 * i + 1]) + gq[i] - visc * qd[i]
        for i in range(6):
            acc = 0.0
            for j in range(6):
                acc += minv[i, j] * rhs[j]
            qd[i] += dt * acc
        for i in range(6):
            qi = q[i] + dt * qd[i]
            if qi < lo or qi > hi:
                qi = min(max(qi, lo), hi)
                qd[i] = 0.0
            q[i] = qi
        head = (head + 1) % depth
    return head
