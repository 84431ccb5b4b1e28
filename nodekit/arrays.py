"""Clipping for the per-tick code: on a handful of values (or one) numpy's Python-level
wrappers cost more than the arithmetic."""
from __future__ import annotations

from typing import Any

import numpy as np


def clip(a: Any, lo: Any, hi: Any, out: np.ndarray | None = None) -> np.ndarray:
    """``np.clip(a, lo, hi)``: the same values (NaN stays NaN) without its wrappers (~3x
    cheaper on a 12-vector). A zero clipped at a zero bound may keep its sign."""
    return np.minimum(np.maximum(a, lo, out=out), hi, out=out)


def clamp(x: float, lo: float, hi: float) -> float:
    """One value within [lo, hi], as a float: ``float(np.clip(x, lo, hi))`` (NaN stays NaN)
    at a tenth of its cost."""
    return min(max(float(x), lo), hi)
