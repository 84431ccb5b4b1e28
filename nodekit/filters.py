"""Signal filters shared by the robots' teleoperation cores."""
from __future__ import annotations

import math

import numpy as np


def butter2(cutoff_hz: float, rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """(b, a) of the 2nd-order Butterworth low-pass: ``scipy.signal.butter(2, cutoff_hz,
    fs=rate_hz)`` to the bit (a test holds them equal), by its own steps for N = 2 (the
    analogue prototype's poles, prewarped to the cutoff, the bilinear transform, the
    polynomials), without importing scipy.signal: ~0.5 s of every teleop process's start."""
    if not 0.0 < cutoff_hz < rate_hz / 2.0:
        raise ValueError(f'cutoff {cutoff_hz} Hz must lie in (0, {rate_hz / 2.0}) Hz')
    fs = 2.0                                              # normalised: Nyquist = 1
    warped = 2.0 * fs * math.tan(math.pi * (2.0 * cutoff_hz / rate_hz) / fs)
    poles = warped * -np.exp(1j * np.pi * np.arange(-1, 2, 2) / 4.0)     # buttap(2), lp2lp
    gain = warped ** 2
    fs2 = 2.0 * fs                                        # bilinear_zpk
    poles_z = (fs2 + poles) / (fs2 - poles)
    gain_z = gain * np.real(1.0 / np.prod(fs2 - poles))
    return gain_z * np.poly(-np.ones(2)), np.poly(poles_z).real.copy()


class LowPass3:
    """2nd-order Butterworth on a 3-vector (transposed direct form II, allocation-free)."""

    def __init__(self, cutoff_hz: float, rate_hz: float) -> None:
        b, a = butter2(cutoff_hz, rate_hz)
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


def extrapolated(q: np.ndarray, v: np.ndarray, t_ns: int, t_sp_ns: int,
                 max_s: float) -> np.ndarray:
    """A setpoint ``q`` stamped ``t_sp_ns`` carried to ``t_ns`` with its velocity ``v``, for
    at most ``max_s`` and never backwards: how a drive answering a sample at t uses the
    newest setpoint, so that the delay of the chain that brought it is not a lag."""
    ahead = min(max((t_ns - t_sp_ns) * 1e-9, 0.0), max_s)
    return q + v * ahead


class VelocityEstimator:
    """The velocity of a sampled signal: the finite difference between consecutive samples
    (by their stamps), low-passed with weight ``weight`` per sample (1: no filtering). A
    sample not newer than the last changes nothing; a gap longer than ``max_gap_s`` restarts
    the estimate at zero (no difference is taken over stale data). Shape-agnostic."""

    def __init__(self, weight: float, max_gap_s: float = 0.25) -> None:
        if not 0.0 < weight <= 1.0:
            raise ValueError(f'weight must be in (0, 1], got {weight}')
        self.weight, self.max_gap_s = weight, max_gap_s
        self.vel: np.ndarray | None = None
        self._last: tuple[float, np.ndarray] | None = None

    def update(self, t: float, q: np.ndarray) -> np.ndarray:
        """The estimate after the sample ``q`` stamped ``t`` (s)."""
        q = np.asarray(q, dtype=float)
        if self.vel is None:
            self.vel = np.zeros_like(q)
        last = self._last
        if last is not None and t <= last[0]:
            return self.vel
        if last is None or t - last[0] > self.max_gap_s:
            self.vel[...] = 0.0
        else:
            a = self.weight
            self.vel = (1.0 - a) * self.vel + a * (q - last[1]) / (t - last[0])
        self._last = (t, q.copy())
        return self.vel

    def zero(self) -> None:
        """The signal was held: the estimate restarts from zero at the next sample."""
        if self.vel is not None:
            self.vel[...] = 0.0
