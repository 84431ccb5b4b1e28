"""Sensors of the drives: 16-bit absolute SSI encoders and strain-gauge force sensors."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nodekit.arrays import clip

ENCODER_BITS = 16
COUNTS = 1 << ENCODER_BITS
RAD_PER_COUNT = 2 * math.pi / COUNTS


def encoder_counts(angle_rad: np.ndarray, zero_rad: float = -math.pi) -> np.ndarray:
    """Absolute counts (uint16) of angles; count 0 at ``zero_rad``."""
    c = np.floor((np.asarray(angle_rad) - zero_rad) / RAD_PER_COUNT).astype(np.int64)
    return (c % COUNTS).astype(np.uint16)


def counts_to_angle(counts: np.ndarray, zero_rad: float = -math.pi) -> np.ndarray:
    """Angle at the centre of each count."""
    return zero_rad + (np.asarray(counts, dtype=float) + 0.5) * RAD_PER_COUNT


@dataclass
class ForceSensorParams:
    range_n: float = 2000.0          # +/-2 kN -> +/-10 V
    range_v: float = 10.0
    noise_v: float = 0.02            # electromagnetic interference, RMS
    offset_v: float = 0.0


def force_to_volts(p: ForceSensorParams, force_n: np.ndarray, rng: np.random.Generator,
                   samples: int) -> np.ndarray:
    """``samples`` noisy readings of each force: (samples, n) volts, clipped to the range."""
    v = np.asarray(force_n) * (p.range_v / p.range_n) + p.offset_v
    v = v + rng.normal(0.0, p.noise_v, (samples, v.size))
    return clip(v, -p.range_v, p.range_v)


def volts_to_force(p: ForceSensorParams, volts: np.ndarray) -> np.ndarray:
    return (np.asarray(volts) - p.offset_v) * (p.range_n / p.range_v)
