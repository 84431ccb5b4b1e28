"""The muscle drives' physics steps, compiled: the Delta mock's inner loop (1 kHz).

What plant.DeltaPlant documents, per step: the twelve valves' commanded pressures (after
their static map, devices.valve.ValveMap) through the dead time and each valve's first-order
lag (valve.ValveBank), each muscle's Tondu-Lopez force at its contraction
(muscle_model.static_force, its own coefficients) plus its braid's Dahl friction
(muscle_model.DahlFriction), the belt torque of each drive, and the arms' dynamics coupled
through the platform, M(q) q_ddot = tau - g(q) - c q_dot with M^-1 and g(q) as the plant last
refreshed them, semi-implicit Euler, the hard stops. numpy costs ~90 us a step on these 6-
and 12-vectors (its per-call overhead); written out and compiled with numba a step costs a
few microseconds. test_delta_kinematics checks it against those modules' numpy functions.
"""
from __future__ import annotations

import math

import numba
import numpy as np

# the columns of the per-muscle table ``mus``
A_V, C0, C1, C2, F_N, F_BAR, SIGMA = range(7)      # the kernel reads them by number
MUSCLE_COLUMNS = 7


@numba.njit(cache=True)
def drive_steps(n, dt, p_cmd, ring, head, pressure, q, qd, friction, tension, minv, gq, c,
                mus, side, side_rp, eps_offset):  # pragma: no cover - compiled, via the plant
    """``n`` steps of dt with the commanded pressures p_cmd (12): every state array in place.
    c = [r_p, viscous, stop_lo, stop_hi]; mus[m] = [valve a, c0, c1, c2, friction_n,
    friction_per_bar, sigma] of muscle m. Returns the valves' ring-buffer head."""
    r_p, visc, lo, hi = c[0], c[1], c[2], c[3]
    depth = ring.shape[0]
    rhs = np.empty(6)
    for _ in range(n):
        for m in range(12):
            # the valve: the command of `depth` steps ago, through its first-order lag
            target = ring[head, m]
            ring[head, m] = p_cmd[m]
            p = pressure[m] + mus[m, 0] * (target - pressure[m])
            pressure[m] = p
            i = m // 2
            eps = eps_offset[m] - side[m] * q[i]          # contraction
            static = max(p * (mus[m, 1] + eps * (mus[m, 2] + eps * mus[m, 3])), 0.0)
            v = side_rp[m] * qd[i]                        # lengthening velocity
            fc = max(mus[m, 4] + mus[m, 5] * p * 1e-5, 1e-6)
            fss = fc if v > 0.0 else (-fc if v < 0.0 else 0.0)
            f = fss + (friction[m] - fss) * math.exp(-mus[m, 6] * abs(v) * dt / fc)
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
