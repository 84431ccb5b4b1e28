"""Tendon-sheath transmission between the motor side and the distal side of a wire pair.

The model of the seed authors' group (Do, Tjahjowidodo, Lau and Phee, 2014-2015): the
tendon slides in a curved sheath, friction along it grows with the tension and
exponentially with the sheath's accumulated curvature (the capstan law, T_out = T_in
exp(-mu Phi)), and the tendon stretches under it (compliance). The distal end follows the
proximal displacement through a hysteresis whose half-width is that friction-stretched
length,

    b(theta, mu) = compliance * (T_pre + k_section |theta|) * (exp(mu Phi) - 1)

(wider as the sheath is curved more, mu Phi, and as the section bends further, k_section
|theta|: the section's elastic return loads the tendon). The hysteresis has the play
operator's shape, with stick-slip: after every reversal of the proximal motion the tendon
sticks in the sheath until the stretch exceeds the static width b(theta, mu_s), then slips
onto the sliding width b(theta, mu): the distal end jumps by their difference. The static
friction varies from one reversal to the next (a lubricant film, the sheath's contacts
shifting): mu_s = mu (1 + X), X log-normal (median ``stick_excess``, log-SD
``stick_spread``), drawn at each reversal from the device's random stream. Past the width the
distal end follows with the transmission ``gain`` (< 1: the elongation under the
friction-raised tension) through a first-order lag ``tau_s`` (tendon compliance against the
section's stiffness).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class TendonSheathParams:
    compliance_mm_per_n: float = 0.08   # tendon stretch per newton of friction-raised tension
    pretension_n: float = 2.0           # tension of the pair at rest
    section_n_per_rad: float = 3.0      # tension the section's elastic return adds per rad
    friction: float = 0.1               # sliding friction coefficient mu of tendon on sheath
    sheath_bend_rad: float = 3.14       # accumulated curvature Phi of the sheath's path
    stick_excess: float = 0.5           # median of (mu_s / mu - 1), drawn per reversal
    stick_spread: float = 0.6           # log-SD of that excess
    stick_excess_max: float = 1.0       # the static coefficient never exceeds (1 + this) mu
    gain: float = 0.96
    tau_s: float = 0.01

    def half_width_mm(self, theta_abs: float, mu: float) -> float:
        """b(theta, mu): the friction-stretched length (mm) at bend |theta| (rad)."""
        tension = self.pretension_n + self.section_n_per_rad * theta_abs
        return self.compliance_mm_per_n * tension * math.expm1(mu * self.sheath_bend_rad)


class TendonSheath:
    """One transmission per wire pair (its own parameters each): proximal displacement x_p
    (mm) -> distal x_d (mm). ``d_mm`` converts the distal displacement to the pair's bend
    (theta = x_d / d), which loads the tendon."""

    def __init__(self, params: list[TendonSheathParams], d_mm: float,
                 rng: np.random.Generator | None = None) -> None:
        self.params = list(params)
        self.d = d_mm
        self.rng = rng if rng is not None else np.random.default_rng(0)
        n = len(self.params)
        self.play = [0.0] * n              # the distal side's slack position (play output)
        self.xd = [0.0] * n
        self.direction = [0] * n           # sliding: +1 / -1; stuck: 0
        self.static = [self._static_excess(p) for p in self.params]
        self.slips = 0                     # reversals that released with a jump

    def _static_excess(self, p: TendonSheathParams) -> float:
        if p.stick_excess <= 0.0:
            return 0.0
        x = p.stick_excess * math.exp(p.stick_spread * float(self.rng.standard_normal()))
        return min(x, p.stick_excess_max)

    @property
    def x_d(self) -> np.ndarray:
        return np.array(self.xd)

    def step(self, dt: float, x_p) -> np.ndarray:
        self.advance(dt, x_p)
        return np.array(self.xd)

    def advance(self, dt: float, x_p) -> None:
        """One step of each pair from its proximal displacement (mm); the distal ones in
        ``xd``. Two pairs: plain floats (numpy costs more than the arithmetic here)."""
        for i, x in enumerate(x_p):
            p = self.params[i]
            y = self.play[i]
            theta = abs(self.xd[i]) / self.d
            b = p.half_width_mm(theta, p.friction)
            s = self.direction[i]
            if s == 0:                                      # stuck: static width
                bs = p.half_width_mm(theta, p.friction * (1.0 + self.static[i]))
                if x - y > bs:
                    s, y = 1, x - b                         # slips forward onto b
                elif y - x > bs:
                    s, y = -1, x + b
                if s:
                    self.slips += bs > b
            elif s * (x - y) < b:                           # the proximal end reversed:
                s = 0                                       # the tendon sticks
                self.static[i] = self._static_excess(p)
            else:
                y = x - s * b                               # sliding: follows at b
            self.direction[i], self.play[i] = s, y
            a = 1.0 if p.tau_s <= 0 else min(1.0, dt / p.tau_s)
            self.xd[i] += a * (p.gain * y - self.xd[i])
