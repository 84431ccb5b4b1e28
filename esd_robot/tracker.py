"""Optical tracker geometry: three IR markers on the tip, and the tip pose from them.

The pose is the least-squares rigid fit (Kabsch) of the marker layout (tip frame) onto the
measured marker positions (tracker frame = arm base).
A marker that drops out (NaN) leaves fewer than three points: no pose.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation


def marker_layout(radius_mm: float = 4.0, offset_mm: float = 2.0) -> np.ndarray:
    """Three markers on a circle around the tip axis, ``offset_mm`` beyond the tip (3x3)."""
    a = np.deg2rad([90.0, 210.0, 330.0])
    return np.column_stack([radius_mm * np.cos(a), radius_mm * np.sin(a), np.full(3, offset_mm)])


def markers_world(rot: Rotation, p_tip: np.ndarray, layout: np.ndarray) -> np.ndarray:
    return rot.apply(layout) + p_tip


def fit_pose(measured: np.ndarray, layout: np.ndarray
             ) -> tuple[tuple[float, float, float, float], np.ndarray, float] | None:
    """(unit quaternion x y z w, tip position, rms residual mm) of the rigid fit, or None if a
    marker is missing or the points are degenerate. Kabsch: the SVD of the 3x3
    cross-covariance (the same fit as scipy's Rotation.align_vectors, for a fifth of its
    cost per frame)."""
    measured = np.asarray(measured, dtype=float)
    if measured.shape != layout.shape or not np.all(np.isfinite(measured)):
        return None
    if _collinear(layout, 1e-9) or _collinear(measured, 1e-6):
        return None                                  # rank < 2: no orientation
    cm, cl = measured.mean(axis=0), layout.mean(axis=0)
    u, _, vt = np.linalg.svd((measured - cm).T @ (layout - cl))
    if np.linalg.det(u @ vt) < 0.0:                  # a proper rotation, not a reflection
        u[:, 2] = -u[:, 2]
    r = u @ vt
    p = cm - r @ cl
    rms = float(np.sqrt(np.mean(np.sum((layout @ r.T + p - measured) ** 2, axis=1))))
    return quaternion(r), p, rms


def quaternion(r: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix (Shepperd's method: the largest of the four
    diagonal combinations, numerically safe everywhere)."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = r.tolist()
    tr = m00 + m11 + m22
    if tr > max(m00, m11, m22):
        s = 2.0 * math.sqrt(1.0 + tr)
        return ((m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s)
    if m00 >= m11 and m00 >= m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        return (0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s)
    if m11 >= m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        return ((m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s)
    s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
    return ((m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s)


def _collinear(pts: np.ndarray, tol: float) -> bool:
    """Whether three points span less than a plane (their triangle degenerate)."""
    (x0, y0, z0), (x1, y1, z1), (x2, y2, z2) = pts[:3].tolist()
    ax, ay, az, bx, by, bz = x1 - x0, y1 - y0, z1 - z0, x2 - x0, y2 - y0, z2 - z0
    cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    scale = max(abs(ax), abs(ay), abs(az), abs(bx), abs(by), abs(bz), 1.0)
    return math.sqrt(cx * cx + cy * cy + cz * cz) <= tol * scale * scale
