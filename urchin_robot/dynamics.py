"""Spike dynamics tau = D(q) q_ddot + C(q, q_dot) q_dot + g(q) (seed 001, eqs. 4.1-4.4).

Built as the seed's MATLAB script builds them: D from the centre-of-mass Jacobians of the
prism (m = 0.01 kg, centre at 0.02 m along z_2) and the cylinder (m = 0.05 kg, centre at
k + q3/2, k the prism length: 0.04 in the script), with the script's Jacobians (its
cylinder Jacobian has a unit third column although the centre moves at half the rate; kept,
so D33 = 0.05 as printed); C from the
Christoffel symbols of D (derived here, not copied: the printed C has typos); g from the
potential with gravity along the spike frame's y. The printed g(q) uses 9.807 m/s^2 (the
script says 10), so that is the default.
"""
from __future__ import annotations

import numpy as np

from urchin_robot.kinematics import K_PRISM

M_PRISM, M_CYL = 0.01, 0.05
C_PRISM = 0.02
I_LINK = 1e-15
GRAVITY = 9.807


def com_jacobians(q: np.ndarray, k: float = K_PRISM) -> tuple[np.ndarray, np.ndarray]:
    """Jv_rec, Jv_cyl (..., 3, 3) as in the script."""
    q = np.asarray(q, dtype=float)
    c1, s1 = np.cos(q[..., 0]), np.sin(q[..., 0])
    c2, s2 = np.cos(q[..., 1]), np.sin(q[..., 1])
    zero = np.zeros_like(c1)
    jr = C_PRISM * np.stack([np.stack([-s1 * s2, c2 * c1, zero], -1),
                             np.stack([c1 * s2, c2 * s1, zero], -1),
                             np.stack([zero, s2, zero], -1)], -2)
    r = k + 0.5 * q[..., 2]
    jc = np.stack([np.stack([-r * s1 * s2, r * c2 * c1, c1 * s2], -1),
                   np.stack([r * c1 * s2, r * c2 * s1, s1 * s2], -1),
                   np.stack([zero, r * s2, -c2], -1)], -2)
    return jr, jc


def inertia_from_jacobians(q: np.ndarray, k: float = K_PRISM) -> np.ndarray:
    """D(q) by the script's sum over the two links (eq. 4.1 before simplification)."""
    from urchin_robot.kinematics import angular_jacobian
    jr, jc = com_jacobians(q, k)
    jw = angular_jacobian(q)
    jwtjw = np.swapaxes(jw, -1, -2) @ jw * I_LINK          # R I R^T = I_LINK for I = c I
    return (M_PRISM * np.swapaxes(jr, -1, -2) @ jr + M_CYL * np.swapaxes(jc, -1, -2) @ jc
            + 2 * jwtjw)


def _f(q3: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray]:
    """m_rec c^2 + m_cyl (k + q3/2)^2 and its derivative in q3."""
    r = k + 0.5 * q3
    return M_PRISM * C_PRISM ** 2 + M_CYL * r * r, M_CYL * r


def inertia(q: np.ndarray, k: float = K_PRISM) -> np.ndarray:
    """D(q) in closed form (eq. 4.1): diagonal (..., 3)."""
    q = np.asarray(q, dtype=float)
    s2 = np.sin(q[..., 1])
    f, _ = _f(q[..., 2], k)
    return np.stack([s2 * s2 * f + 2 * I_LINK, f + 2 * I_LINK, np.full_like(f, M_CYL)], -1)


def coriolis_times_qdot(q: np.ndarray, qd: np.ndarray, k: float = K_PRISM) -> np.ndarray:
    """C(q, q_dot) q_dot from the Christoffel symbols of the diagonal D:
    (C qd)_k = sum_ij c_ijk qd_i qd_j, c_ijk = (dD_kj/dq_i + dD_ki/dq_j - dD_ij/dq_k) / 2."""
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    s2, c2 = np.sin(q[..., 1]), np.cos(q[..., 1])
    f, fp = _f(q[..., 2], k)
    d11_2 = 2 * s2 * c2 * f          # dD11/dq2
    d11_3 = s2 * s2 * fp             # dD11/dq3
    d22_3 = fp                       # dD22/dq3
    w1, w2, w3 = qd[..., 0], qd[..., 1], qd[..., 2]
    k1 = d11_2 * w1 * w2 + d11_3 * w1 * w3
    k2 = -0.5 * d11_2 * w1 * w1 + d22_3 * w2 * w3
    k3 = -0.5 * d11_3 * w1 * w1 - 0.5 * d22_3 * w2 * w2
    return np.stack([k1, k2, k3], -1)


def coriolis_matrix(q: np.ndarray, qd: np.ndarray, k: float = K_PRISM) -> np.ndarray:
    """C(q, q_dot) (..., 3, 3) with C_kj = sum_i c_ijk qd_i (the script's arrangement)."""
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    s2, c2 = np.sin(q[..., 1]), np.cos(q[..., 1])
    f, fp = _f(q[..., 2], k)
    a, b, c = 2 * s2 * c2 * f, s2 * s2 * fp, fp       # dD11/dq2, dD11/dq3, dD22/dq3
    w1, w2, w3 = qd[..., 0], qd[..., 1], qd[..., 2]
    z = np.zeros_like(a)
    return np.stack([np.stack([0.5 * (a * w2 + b * w3), 0.5 * a * w1, 0.5 * b * w1], -1),
                     np.stack([-0.5 * a * w1, 0.5 * c * w3, 0.5 * c * w2], -1),
                     np.stack([-0.5 * b * w1, -0.5 * c * w2, z], -1)], -2)


def gravity(q: np.ndarray, g: float = GRAVITY, k: float = K_PRISM) -> np.ndarray:
    """g(q) = dP/dq with P = g (m_rec y_rec + m_cyl y_cyl), gravity along y (eq. 4.3)."""
    q = np.asarray(q, dtype=float)
    c1, s1 = np.cos(q[..., 0]), np.sin(q[..., 0])
    c2, s2 = np.cos(q[..., 1]), np.sin(q[..., 1])
    lever = M_PRISM * C_PRISM + M_CYL * (k + 0.5 * q[..., 2])
    return np.stack([g * c1 * s2 * lever, g * s1 * c2 * lever, g * M_CYL * 0.5 * s1 * s2], -1)
