"""Foot trajectories and the gait scheduler (seed 001, section 2; Tables 2.1-2.2; eqs. 2.1-2.4).

One foot cycle of period T = T_stance + T_t: the stance phase moves the contact point at
constant velocity V = R / T_stance along the stroke, from +R/2 to -R/2 (eq. 2.1); the
transfer phase brings it back with quintic polynomials (eq. 2.2, solved from the boundary
conditions as in eq. 2.4), while the height coordinate y lifts from y0 to y_h at T_h and
returns (Table 2.2, the appendix script: 3 sqrt(3) cm -> 4.2 cm at 2 cm/s -> 3 sqrt(3) cm).
Table 2.2 asks for zero stroke velocity at both ends of the transfer, which does not match
the stance velocity -V: the stroke here keeps -V while the foot lifts off and touches down
(the first and last ``lift_fraction`` of the transfer; a foot that swung forward while still
on the ground would drag the body back) and a quintic from (-V, 0) to (-V, 0) swings it
forward in between, so position, velocity and acceleration are continuous at every switch.

The scheduler phases the six lower spikes (a wave gait, offsets i/6 of the cycle, duty
factor beta >= 0.5, so at least three are in stance at every instant) and maps the walking
velocity (speed, heading in the body frame) to each spike's stroke direction; the upper
spikes hold. Speed 0 stops the cycle with every lower spike in stance (feet centred).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from urchin_robot.kinematics import N_SPIKES, spike_frames


def quintic(t0: float, t1: float, start: tuple[float, float, float],
            end: tuple[float, float, float]) -> np.ndarray:
    """Coefficients a0..a5 with position, velocity, acceleration at t0 and t1 (eq. 2.4)."""
    rows = []
    for t in (t0, t1):
        rows += [[1, t, t ** 2, t ** 3, t ** 4, t ** 5], [0, 1, 2 * t, 3 * t ** 2, 4 * t ** 3,
                                                          5 * t ** 4],
                 [0, 0, 2, 6 * t, 12 * t ** 2, 20 * t ** 3]]
    return np.linalg.solve(np.array(rows, dtype=float), np.array([*start, *end], dtype=float))


def poly(a: np.ndarray, t: float) -> tuple[float, float, float]:
    p = a[0] + t * (a[1] + t * (a[2] + t * (a[3] + t * (a[4] + t * a[5]))))
    v = a[1] + t * (2 * a[2] + t * (3 * a[3] + t * (4 * a[4] + t * 5 * a[5])))
    acc = 2 * a[2] + t * (6 * a[3] + t * (12 * a[4] + t * 20 * a[5]))
    return p, v, acc


@dataclass(frozen=True)
class FootCycle:
    """The appendix script's numbers by default (m, s)."""

    stroke: float = 0.03           # R
    t_stance: float = 3.0
    t_transfer: float = 10.0       # T_t = T_h + T_f
    t_lift: float = 5.0            # T_h
    x0: float = 0.09               # x_e during stance (eq. 2.1)
    y0: float = 3 * math.sqrt(3) * 1e-2
    y_lift: float = 0.042
    y_lift_velocity: float = 0.02
    lift_fraction: float = 0.1     # of T_t at each end of the transfer: lift-off, touchdown

    @property
    def period(self) -> float:
        return self.t_stance + self.t_transfer

    @property
    def speed(self) -> float:
        return self.stroke / self.t_stance

    @property
    def t_off(self) -> float:
        return self.lift_fraction * self.t_transfer

    def coefficients(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # the swing forward happens in the air: during lift-off and touchdown the stroke
        # coordinate keeps the stance velocity -V, the quintic joins them in between
        v, off = -self.speed, self.t_off
        s = quintic(off, self.t_transfer - off, (-self.stroke / 2 + v * off, v, 0.0),
                    (self.stroke / 2 - v * off, v, 0.0))
        y1 = quintic(0.0, self.t_lift, (self.y0, 0.0, 0.0),
                     (self.y_lift, self.y_lift_velocity, 0.0))
        y2 = quintic(self.t_lift, self.t_transfer, (self.y_lift, self.y_lift_velocity, 0.0),
                     (self.y0, 0.0, 0.0))
        return s, y1, y2


class FootProfile:
    """Stroke coordinate s and height y (with derivatives) at a phase of the cycle; phase 0
    is the start of stance."""

    def __init__(self, c: FootCycle) -> None:
        self.c = c
        self.s, self.y1, self.y2 = c.coefficients()

    def at(self, tau: float) -> tuple[tuple[float, float, float], tuple[float, float, float],
                                      bool]:
        """((s, s_dot, s_ddot), (y, y_dot, y_ddot), in stance) at time tau in the cycle."""
        c = self.c
        tau = tau % c.period
        if tau < c.t_stance:         # eq. 2.1
            return (c.stroke / 2 - c.speed * tau, -c.speed, 0.0), (c.y0, 0.0, 0.0), True
        t = tau - c.t_stance
        y = poly(self.y1, t) if t < c.t_lift else poly(self.y2, t)
        v, off = -c.speed, c.t_off
        if t < off:
            s = (-c.stroke / 2 + v * t, v, 0.0)
        elif t > c.t_transfer - off:
            s = (c.stroke / 2 + v * (t - c.t_transfer), v, 0.0)
        else:
            s = poly(self.s, t)
        return s, y, False


class GaitScheduler:
    """Foot targets (contact points in each spike frame) of the twelve spikes."""

    def __init__(self, cycle: FootCycle, r_s: float, phases: np.ndarray | None = None) -> None:
        beta = cycle.t_stance / cycle.period
        if beta < 0.5 - 1e-9:      # e.g. the thesis's 3 s stance, 10 s transfer: 0.23
            raise ValueError(f'duty factor t_stance / period = {beta:.2f}: on average '
                             f'{6 * beta:.1f} of the six walking spikes would be in stance, '
                             'and three must be at every instant (duty factor >= 0.5)')
        self.cycle = cycle
        self.profile = FootProfile(cycle)
        self.frames = spike_frames(r_s)
        self.phases = np.arange(6) / 6.0 if phases is None else np.asarray(phases)
        # each foot's time in its own cycle (stance from 0 to t_stance), wave-phased
        self.tau = (self.phases * cycle.period) % cycle.period
        self.home = np.tile([cycle.x0, cycle.y0, 0.0], (N_SPIKES, 1))

    def stroke_directions(self, heading: float) -> np.ndarray:
        """(6, 3) unit stroke direction of each lower spike in its frame: the walking
        direction (cos h, sin h, 0) of the body frame; the stroke coordinate decreases during
        stance, so the stance foot moves against it and the body along it."""
        d_body = np.array([math.cos(heading), math.sin(heading), 0.0])
        rot = self.frames[:6, :3, :3]                       # spike -> body
        d = np.einsum('ikj,k->ij', rot, d_body)             # body vector in spike frames
        d[:, 1] = 0.0                                       # in the ground plane (x, z)
        n = np.linalg.norm(d, axis=1, keepdims=True)
        return d / np.where(n > 0, n, 1.0)

    def step(self, dt: float, speed: float, heading: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Advance by dt at ``speed`` (m/s; 0 stops) and return (targets (12, 3), target
        velocities (12, 3), in stance (12,) bool).

        The cycle runs at rate = speed / nominal speed (the stroke stays R). Stance feet all
        advance at the body's rate (they are on the ground: one rigid motion); transfer feet
        at the walking rate, or at the nominal rate to finish landing when stopping. A stance
        foot at the end of its stroke lifts only if three others stay in stance; otherwise,
        and when stopped, the body waits (stance feet hold)."""
        c = self.cycle
        rate = max(speed, 0.0) / c.speed
        stance_now = self.tau < c.t_stance
        body_rate = rate
        ending = stance_now & (self.tau + body_rate * dt >= c.t_stance)
        if ending.any() and stance_now.sum() - ending.sum() < 3:
            body_rate = 0.0                      # would leave fewer than three on the ground
        transfer_rate = rate if rate > 0 else 1.0
        adv = np.where(stance_now, body_rate, transfer_rate) * dt
        new = self.tau + adv
        # a transfer that completes lands at the start of the stroke
        landed = ~stance_now & (new >= c.period)
        self.tau = np.where(landed, 0.0 if rate == 0 else new - c.period, new)
        if rate == 0:
            self.tau = np.where(stance_now, np.minimum(self.tau, c.t_stance - 1e-9), self.tau)
        targets, vel = self.home.copy(), np.zeros((N_SPIKES, 3))
        stance = np.ones(N_SPIKES, dtype=bool)
        dirs = self.stroke_directions(heading)
        for i in range(6):
            (s_, sd, _), (y, yd, _), st = self.profile.at(self.tau[i])
            r_i = body_rate if st else transfer_rate
            targets[i] = self.home[i] + s_ * dirs[i]
            targets[i, 1] = y
            vel[i] = r_i * sd * dirs[i]
            vel[i, 1] = r_i * yd
            stance[i] = st
        return targets, vel, stance
