"""Optical tracker geometry: three IR markers on the tip, and the tip pose from them.

The pose is the least-squares rigid fit (Kabsch, via scipy's Rotation.align_vectors) of the
marker layout (tip frame) onto the measured marker positions (tracker frame = arm base).
A marker that drops out (NaN) leaves fewer than three points: no pose.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def marker_layout(radius_mm: float = 4.0, offset_mm: float = 2.0) -> np.ndarray:
    """Three markers on a circle around the tip axis, ``offset_mm`` beyond the tip (3x3)."""
    a = np.deg2rad([90.0, 210.0, 330.0])
    return np.column_stack([radius_mm * np.cos(a), radius_mm * np.sin(a), np.full(3, offset_mm)])


def markers_world(rot: Rotation, p_tip: np.ndarray, layout: np.ndarray) -> np.ndarray:
    return rot.apply(layout) + p_tip


def fit_pose(measured: np.ndarray, layout: np.ndarray
             ) -> tuple[Rotation, np.ndarray, float] | None:
    """(rotation, tip position, rms residual mm) of the rigid fit, or None if a marker is
    missing or the points are degenerate."""
    measured = np.asarray(measured, dtype=float)
    if measured.shape != layout.shape or not np.all(np.isfinite(measured)):
        return None
    cm, cl = measured.mean(axis=0), layout.mean(axis=0)
    a, b = measured - cm, layout - cl
    if np.linalg.matrix_rank(b, tol=1e-9) < 2 or np.linalg.matrix_rank(a, tol=1e-6) < 2:
        return None
    rot, _ = Rotation.align_vectors(a, b)
    p = cm - rot.apply(cl)
    rms = float(np.sqrt(np.mean(np.sum((rot.apply(layout) + p - measured) ** 2, axis=1))))
    return rot, p, rms
