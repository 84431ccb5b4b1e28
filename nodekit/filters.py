"""Signal filters shared by the robots' teleoperation cores."""
from __future__ import annotations

import numpy as np
from scipy.signal import butter


class LowPass3:
    """2nd-order Butterworth on a 3-vector (transposed direct form II, allocation-free)."""

    def __init__(self, cutoff_hz: float, rate_hz: float) -> None:
        b, a = butter(2, cutoff_hz, fs=rate_hz)
        self.b, self.a = b, a
        self.z = np.zeros((2, 3))
        self.y = np.zeros(3)

    def reset(self, x: np.ndarray) -> None:
        """Start at steady state x (no transient)."""
        b, a = self.b, self.a
        self.z[1] = (b[2] - a[2]) * x
        self.z[0] = (b[1] - a[1]) * x + self.z[1]
        self.y[:] = x

    def __call__(self, x: np.ndarray) -> np.ndarray:
        b, a, z = self.b, self.a, self.z
        y = b[0] * x + z[0]
        z[0] = b[1] * x - a[1] * y + z[1]
        z[1] = b[2] * x - a[2] * y
        self.y[:] = y
        return self.y
