"""Spike kinematics of the sea-urchin robot (seed 001, section 1; Table 1.1).

Joints q = [theta_1, theta_2, d_3] per spike; arrays are (..., 3) and vectorised over spikes.
Spike frame O_spk: x radial outward, y down (towards the ground for the lower spikes), z
tangential. Body placement (first DH row): d = -/+ r_s/2 (lower/upper), a = r_s sqrt(3)/2,
theta = theta_spk_i = 60 (i - 1) deg (eq. 1.1), alpha = -90 deg.

The contact point model is the one the IK of eqs. 1.7-1.10 inverts: x_e = z_2 (r + k + d_3)
+ r j, with z_2 = [c1 s2, s1 s2, -c2] the cylinder axis (eq. 1.4), k the prism length and r
the contact-sphere offset. The text says r = 0.5 cm, the MATLAB trajectory script uses
k = r = 4 cm; with r = 0.5 cm the foot trajectory of Tables 2.1-2.2 needs d_3 up to 5.7 cm,
beyond the 4 cm stroke, so the defaults are the script's (K_PRISM = R_CONTACT = 0.04).
"""
from __future__ import annotations

import math

import numpy as np

N_SPIKES = 12
K_PRISM = 0.04            # prism length k, m
R_CONTACT = 0.04          # contact offset r, m (the script's value; the text: 0.005)
D3_LIMITS = (0.0, 0.04)   # prismatic stroke


def dh(d: float, a: float, theta: float, alpha: float) -> np.ndarray:
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d], [0.0, 0.0, 0.0, 1.0]])


def spike_frames(r_s: float) -> np.ndarray:
    """(12, 4, 4) body -> spike frame transforms: spikes 0-5 lower, 6-11 upper (Table 1.1)."""
    out = []
    for upper in (False, True):
        for i in range(6):
            out.append(dh(r_s / 2 if upper else -r_s / 2, r_s * math.sqrt(3) / 2,
                          math.radians(60.0 * i), -math.pi / 2))
    return np.array(out)


def spike_to_body(x: np.ndarray, frames: np.ndarray) -> np.ndarray:
    """(12, 3) points, each in its own spike frame -> the body frame (``frames``: spike_frames)."""
    return np.einsum('ijk,ik->ij', frames[:, :3, :3], x) + frames[:, :3, 3]


def body_to_spike(p: np.ndarray, frames: np.ndarray) -> np.ndarray:
    """(12, 3) points in the body frame -> point i in spike i's frame (spike_to_body's inverse)."""
    return np.einsum('ikj,ik->ij', frames[:, :3, :3], p - frames[:, :3, 3])


def axis(q: np.ndarray) -> np.ndarray:
    """z_2, the cylinder axis (third column of eq. 1.4)."""
    q = np.asarray(q, dtype=float)
    s2 = np.sin(q[..., 1])
    return np.stack([np.cos(q[..., 0]) * s2, np.sin(q[..., 0]) * s2, -np.cos(q[..., 1])], -1)


def cylinder_tip(q: np.ndarray) -> np.ndarray:
    """End of the cylinder in the spike frame (eq. 1.4, last column)."""
    q = np.asarray(q, dtype=float)
    return axis(q) * (q[..., 2:3] + 0.04)


def contact(q: np.ndarray, r: float = R_CONTACT, k: float = K_PRISM) -> np.ndarray:
    """Contact point x_e in the spike frame (eq. 1.7)."""
    q = np.asarray(q, dtype=float)
    x = axis(q) * (r + k + q[..., 2:3])
    x[..., 1] += r
    return x


def ik(x: np.ndarray, r: float = R_CONTACT, k: float = K_PRISM
       ) -> tuple[np.ndarray, np.ndarray]:
    """(q, within limits) for contact points x (..., 3): eqs. 1.8-1.10 (Fig. 1.3)."""
    x = np.asarray(x, dtype=float)
    xe, ye, ze = x[..., 0], x[..., 1] - r, x[..., 2]
    t1 = np.arctan2(ye, xe)
    t2 = np.arctan2(np.hypot(xe, ye), -ze)
    d3 = -ze / np.cos(t2) - r - k
    # -z / cos(t2) is singular at t2 = 90 deg; the distance form is the same elsewhere
    d3 = np.where(np.abs(np.cos(t2)) > 1e-6, d3, np.sqrt(xe ** 2 + ye ** 2 + ze ** 2) - r - k)
    q = np.stack([t1, t2, d3], -1)
    ok = np.isfinite(d3) & (d3 >= D3_LIMITS[0] - 1e-12) & (d3 <= D3_LIMITS[1] + 1e-12)
    return q, ok


def contact_jacobian(q: np.ndarray, r: float = R_CONTACT, k: float = K_PRISM) -> np.ndarray:
    """d x_e / dq (..., 3, 3): the tip Jacobian used for force control (cf. eq. 3.2)."""
    q = np.asarray(q, dtype=float)
    c1, s1 = np.cos(q[..., 0]), np.sin(q[..., 0])
    c2, s2 = np.cos(q[..., 1]), np.sin(q[..., 1])
    L = r + k + q[..., 2]
    zero = np.zeros_like(c1)
    return np.stack([np.stack([-s1 * s2 * L, c1 * c2 * L, c1 * s2], -1),
                     np.stack([c1 * s2 * L, s1 * c2 * L, s1 * s2], -1),
                     np.stack([zero, s2 * L, -c2], -1)], -2)


def angular_jacobian(q: np.ndarray) -> np.ndarray:
    """J_w of eq. 3.1: columns z_0, z_1, 0."""
    q = np.asarray(q, dtype=float)
    s1, c1 = np.sin(q[..., 0]), np.cos(q[..., 0])
    zero, one = np.zeros_like(s1), np.ones_like(s1)
    return np.stack([np.stack([zero, s1, zero], -1), np.stack([zero, -c1, zero], -1),
                     np.stack([one, zero, zero], -1)], -2)
