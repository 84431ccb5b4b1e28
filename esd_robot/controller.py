"""The kinematic feedback controller in configuration space (seed section 3.1, A23-A34).

Seed law (regulation): q_dot = J_q^-1 K theta_e, theta_e = theta_d - theta_m, K > 0.
Tracking form: q_dot = J_q^-1 (theta_d_dot + K theta_e); with theta_m_dot = eta J_q q_dot,
V = 1/2 theta_e^T K theta_e decreases for regulation (seed) and, with the feed-forward
term, while tracking. theta_e is saturated (gain saturation) and q_dot is limited (output
saturation). Open loop: q = J_q^-1 theta_d. Without a measurement (tracker lost) the
closed loop integrates the feed-forward alone, keeping the correction it has built up, so
falling back and returning never makes the actuators jump.

The measurement arrives late (tracker latency); it is compared with the setpoint of the
instant the markers were captured, from a short setpoint history.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from nodekit.arrays import clip

OPEN_LOOP, CLOSED_LOOP = 'open_loop', 'closed_loop'


@dataclass
class FeedbackConfig:
    """The controller's settings; their defaults are the node's (feedback_controller)."""
    gain: float = 15.0                 # K (1/s), isotropic (the graph's loop delay: ~25 ms)
    error_limit_rad: float = 0.3       # |theta_e| saturation
    rate_limit_mm_s: float = 20.0      # |u_dot| saturation per pair
    feedforward: bool = True           # tracking form (False: the seed's regulation law)
    history_s: float = 0.5             # setpoint history kept for latency compensation
    measurement_timeout_s: float = 0.1  # a setpoint this long after the last capture: lost
    backlash_comp_mm: float = 0.1      # inverse-backlash feed-forward (closed loop only)
    # the pair speed over which the compensation switches sides: small, so the slack is
    # taken up within ~0.05 s of a reversal (0.2 left half of it to the feedback, which
    # then overshot: max error 0.038 rad against 0.023 in the lockstep circle)
    backlash_comp_v_mm_s: float = 0.05
    max_dt_s: float = 0.05             # the longest step integrated (after a hold or a gap)


class KinematicFeedback:
    def __init__(self, d_mm: float, cfg: FeedbackConfig, mode: str = CLOSED_LOOP) -> None:
        if mode not in (OPEN_LOOP, CLOSED_LOOP):
            raise ValueError(f'mode must be {OPEN_LOOP} or {CLOSED_LOOP}, got {mode!r}')
        self.d = d_mm
        self.cfg = cfg
        self.mode = mode
        self.u: np.ndarray | None = None          # pair displacement command (mm)
        self.theta_e = np.zeros(2)
        self._hist: deque[tuple[float, float, float]] = deque()
        self._last_t: float | None = None
        self.t_measured: float | None = None      # capture time of the last measurement

    def _setpoint_at(self, t: float) -> np.ndarray | None:
        """Setpoint at time t, interpolated from the history (None if not covered)."""
        h = self._hist
        if not h or t < h[0][0] - 1e-3:
            return None
        if t >= h[-1][0]:
            return np.array(h[-1][1:])
        for (t0, x0, y0), (t1, x1, y1) in zip(h, list(h)[1:]):
            if t0 <= t <= t1:
                a = (t - t0) / (t1 - t0) if t1 > t0 else 1.0
                return np.array([x0 + a * (x1 - x0), y0 + a * (y1 - y0)])
        return np.array(h[0][1:])

    def measure(self, t_capture: float, theta_m: np.ndarray) -> None:
        """A tracker measurement captured at t_capture: update the configuration error."""
        theta_d = self._setpoint_at(t_capture)
        if theta_d is not None:
            self.t_measured = t_capture
            e = theta_d - np.asarray(theta_m, dtype=float)
            n = float(np.linalg.norm(e))
            lim = self.cfg.error_limit_rad
            self.theta_e = e if n <= lim else e * (lim / n)

    def has_measurement(self, t: float) -> bool:
        """A measurement captured within measurement_timeout_s (plus the latency it
        arrives with, which the caller's clock already includes) is current."""
        return (self.t_measured is not None
                and t - self.t_measured <= self.cfg.measurement_timeout_s)

    def update(self, t: float, theta_d: np.ndarray, theta_d_dot: np.ndarray,
               measured: bool = True) -> np.ndarray:
        """New setpoint at time t -> pair displacement command u (mm). ``measured=False``
        forces the open-loop fallback; a stale measurement does so by itself."""
        measured = measured and self.has_measurement(t)
        if not measured:
            self.theta_e = np.zeros(2)
        theta_d = np.asarray(theta_d, dtype=float)
        self._hist.append((t, theta_d[0], theta_d[1]))
        while self._hist and self._hist[0][0] < t - self.cfg.history_s:
            self._hist.popleft()
        dt = 0.0 if self._last_t is None else min(max(0.0, t - self._last_t),
                                                  self.cfg.max_dt_s)
        self._last_t = t
        if self.mode == OPEN_LOOP or self.u is None:
            self.u = self.d * theta_d
            return self.u.copy()
        v = np.asarray(theta_d_dot, dtype=float) if self.cfg.feedforward else np.zeros(2)
        if measured:
            v = v + self.cfg.gain * self.theta_e
        u_dot = self.d * v                                   # J_q^-1 (...)
        lim = self.cfg.rate_limit_mm_s
        u_dot = clip(u_dot, -lim, lim)
        self.u = self.u + dt * u_dot
        if self.cfg.backlash_comp_mm > 0.0:
            # take up the tendon-sheath slack ahead of a reversal: +/- delta in the
            # direction of the feed-forward motion (smooth sign)
            v_ff = self.d * np.asarray(theta_d_dot, dtype=float)
            return self.u + self.cfg.backlash_comp_mm * np.tanh(
                v_ff / self.cfg.backlash_comp_v_mm_s)
        return self.u.copy()

    def set_mode(self, mode: str) -> None:
        if mode not in (OPEN_LOOP, CLOSED_LOOP):
            raise ValueError(mode)
        self.mode = mode
