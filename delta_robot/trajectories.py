"""Prescribed platform trajectories p(t) = [x, y, z, alpha, beta, gamma] (mm, rad).

The generator block of the seed (section 3.3) offers linear, parabolic and sinusoidal
trajectories; the experiments use the sinusoidal ones of Tables 2-4 (``t`` in seconds, so
one period is 2 pi s) and the repeatability sequence of section 4.2 (eq. 24).

Reading of the extracted tables: three 1-D and three 2-D trajectories appear twice with the
same text and different results; PDF extraction drops minus signs elsewhere in the seed
(``sin(t pi/2)`` for ``sin(t - pi/2)``), so the second of each pair is taken with the sign
of its constant angle flipped. Each trajectory carries the seed's l (mm) without and with load.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

PI12 = math.pi / 12
NOMINAL = np.array([0.0, 0.0, 500.0, 0.0, 0.0, 0.0])


@dataclass(frozen=True)
class Sinusoid:
    """One coordinate: offset + amplitude sin(omega t + phase)."""

    offset: float = 0.0
    amplitude: float = 0.0
    omega: float = 1.0
    phase: float = 0.0


@dataclass(frozen=True)
class Trajectory:
    name: str
    dims: int
    coords: tuple[Sinusoid, ...]          # x, y, z, alpha, beta, gamma
    seed_l_mm: tuple[float, float]        # the seed's l without and with the 1.1 kg load
    text: str

    def __call__(self, t: np.ndarray | float) -> np.ndarray:
        """p at times t (..., ) -> (..., 6)."""
        t = np.asarray(t, dtype=float)
        return np.stack([c.offset + c.amplitude * np.sin(c.omega * t + c.phase)
                         for c in self.coords], axis=-1)

    def velocity(self, t: np.ndarray | float) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.stack([c.amplitude * c.omega * np.cos(c.omega * t + c.phase)
                         for c in self.coords], axis=-1)


def _traj(name: str, dims: int, text: str, seed_l: tuple[float, float], **coords: Sinusoid
          ) -> Trajectory:
    keys = ('x', 'y', 'z', 'alpha', 'beta', 'gamma')
    default = {'z': Sinusoid(500.0)}
    return Trajectory(name, dims, tuple(coords.get(k, default.get(k, Sinusoid())) for k in keys),
                      seed_l, text)


S = Sinusoid
_P2 = math.pi / 2
TRAJECTORIES: dict[str, Trajectory] = {t.name: t for t in [
    # Table 2: one-dimensional
    _traj('1d_x_alpha', 1, 'x = 100 sin t, alpha = pi/12', (0.634, 0.963),
          x=S(0, 100), alpha=S(PI12)),
    _traj('1d_x_alpha_neg', 1, 'x = 100 sin t, alpha = -pi/12', (0.523, 1.714),
          x=S(0, 100), alpha=S(-PI12)),
    _traj('1d_y_beta', 1, 'y = 100 sin t, beta = pi/12', (0.617, 1.653),
          y=S(0, 100), beta=S(PI12)),
    _traj('1d_y_beta_neg', 1, 'y = 100 sin t, beta = -pi/12', (0.824, 1.533),
          y=S(0, 100), beta=S(-PI12)),
    _traj('1d_z_gamma', 1, 'z = 500 + 60 sin t, gamma = pi/12', (0.389, 0.521),
          z=S(500, 60), gamma=S(PI12)),
    _traj('1d_z_gamma_neg', 1, 'z = 500 + 60 sin t, gamma = -pi/12', (0.403, 0.526),
          z=S(500, 60), gamma=S(-PI12)),
    _traj('1d_alpha', 1, 'alpha = pi/12 sin t', (0.347, 1.063), alpha=S(0, PI12)),
    _traj('1d_beta', 1, 'beta = pi/12 sin t', (0.328, 1.016), beta=S(0, PI12)),
    # Table 3: two-dimensional
    _traj('2d_xy_alpha', 2, 'x = 100 sin t, y = 100 sin(t + pi/2), alpha = pi/12',
          (0.737, 1.675), x=S(0, 100), y=S(0, 100, 1, _P2), alpha=S(PI12)),
    _traj('2d_xy_alpha_neg', 2, 'x = 100 sin t, y = 100 sin(t + pi/2), alpha = -pi/12',
          (0.765, 3.062), x=S(0, 100), y=S(0, 100, 1, _P2), alpha=S(-PI12)),
    _traj('2d_xz_beta', 2, 'x = 100 sin t, z = 500 + 50 sin(t + pi/2), beta = pi/12',
          (0.508, 1.022), x=S(0, 100), z=S(500, 50, 1, _P2), beta=S(PI12)),
    _traj('2d_xz_beta_neg', 2, 'x = 100 sin t, z = 500 + 50 sin(t + pi/2), beta = -pi/12',
          (0.595, 1.341), x=S(0, 100), z=S(500, 50, 1, _P2), beta=S(-PI12)),
    _traj('2d_yz_gamma', 2, 'y = 100 sin t, z = 500 + 50 sin(t + pi/2), gamma = pi/12',
          (0.718, 1.342), y=S(0, 100), z=S(500, 50, 1, _P2), gamma=S(PI12)),
    _traj('2d_yz_gamma_neg', 2, 'y = 100 sin t, z = 500 + 50 sin(t + pi/2), gamma = -pi/12',
          (0.781, 1.483), y=S(0, 100), z=S(500, 50, 1, _P2), gamma=S(-PI12)),
    _traj('2d_alpha_beta', 2, 'alpha = pi/12 sin t, beta = pi/12 sin(t + pi/2)',
          (0.315, 1.261), alpha=S(0, PI12), beta=S(0, PI12, 1, _P2)),
    _traj('2d_alpha_gamma', 2, 'alpha = pi/12 sin t, gamma = pi/12 sin(t + pi/2)',
          (0.334, 0.664), alpha=S(0, PI12), gamma=S(0, PI12, 1, _P2)),
    # Table 4: three-dimensional
    _traj('3d_xyz_slow', 3, 'x = 100 sin t, y = 100 sin(t + pi/2), z = 500 + 50 sin(0.1 t)',
          (0.763, 1.349), x=S(0, 100), y=S(0, 100, 1, _P2), z=S(500, 50, 0.1)),
    _traj('3d_xyz', 3, 'x = 100 sin t, y = 100 sin(t + pi/2), z = 500 + 50 sin(t - pi/2)',
          (1.039, 1.510), x=S(0, 100), y=S(0, 100, 1, _P2), z=S(500, 50, 1, -_P2)),
]}

# eq. 24, the repeatability points
POINTS: dict[str, np.ndarray] = {
    'P1': np.array([0.0, 0.0, 500.0, 0.0, 0.0, 0.0]),
    'P2': np.array([100.0, 100.0, 520.0, PI12, 0.0, 0.0]),
    'P3': np.array([50.0, 50.0, 480.0, 0.0, PI12, 0.0]),
    'P4': np.array([50.0, 50.0, 530.0, math.pi / 18, 0.0, math.pi / 18]),
    'P5': np.array([75.0, 75.0, 475.0, PI12, PI12, 0.0]),
}
# the seed's Tables 5-6 (mean abs, max, SD per coordinate, mm and rad)
SEED_REPEATABILITY = {
    'P1': {'mean_abs': [0.043, 0.140, 0.014, 0.000, 0.000, 0.001],
           'max': [0.333, 0.601, 0.133, 0.002, 0.004, 0.003],
           'sd': [0.063, 0.113, 0.019, 0.000, 0.001, 0.001]},
    'P5': {'mean_abs': [0.132, 0.057, 0.090, 0.001, 0.001, 0.000],
           'max': [0.218, 0.597, 0.168, 0.003, 0.003, 0.003],
           'sd': [0.033, 0.095, 0.014, 0.001, 0.000, 0.001]},
}


def linear(p0: np.ndarray, p1: np.ndarray, duration: float) -> Callable[[float], np.ndarray]:
    """Linear interpolation p0 -> p1 over ``duration`` s, then hold p1."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)

    def f(t: float) -> np.ndarray:
        s = min(max(t / duration, 0.0), 1.0) if duration > 0 else 1.0
        return p0 + s * (p1 - p0)
    return f


def parabolic(p0: np.ndarray, p1: np.ndarray, duration: float) -> Callable[[float], np.ndarray]:
    """Constant acceleration to the midpoint, constant deceleration to p1 (rest to rest)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)

    def f(t: float) -> np.ndarray:
        s = min(max(t / duration, 0.0), 1.0) if duration > 0 else 1.0
        blend = 2 * s * s if s < 0.5 else 1 - 2 * (1 - s) ** 2
        return p0 + blend * (p1 - p0)
    return f


@dataclass(frozen=True)
class Segment:
    """A piece of a program: ``name`` labels what it is (a trajectory, ``move``, a point)."""

    name: str
    duration: float
    f: Callable[[float], np.ndarray]
    measured: bool                   # part of the experiment's evaluation


class Program:
    """Segments played back to back; ``at(t)`` -> (p, segment index, time in segment)."""

    def __init__(self, segments: Sequence[Segment]) -> None:
        if not segments:
            raise ValueError('a program needs at least one segment')
        self.segments = list(segments)
        self.starts = np.cumsum([0.0] + [s.duration for s in self.segments])
        self.duration = float(self.starts[-1])

    def at(self, t: float) -> tuple[np.ndarray, int, float]:
        i = int(np.searchsorted(self.starts, t, side='right') - 1)
        i = min(max(i, 0), len(self.segments) - 1)
        local = min(t - self.starts[i], self.segments[i].duration)
        return self.segments[i].f(local), i, local


def tracking_program(names: Sequence[str], periods: float = 2.0, move_s: float = 3.0,
                     settle_s: float = 2.0, start: np.ndarray = NOMINAL) -> Program:
    """Each named trajectory in turn: a parabolic move to its start pose, a hold, then
    ``periods`` periods of the trajectory (the measured part), then back to NOMINAL."""
    segs: list[Segment] = []
    here = np.asarray(start, float)
    for n in names:
        if n not in TRAJECTORIES:
            raise KeyError(f'unknown trajectory {n!r}; known: {", ".join(TRAJECTORIES)}')
        tr = TRAJECTORIES[n]
        p0 = tr(0.0)
        segs.append(Segment('move', move_s, parabolic(here, p0, move_s), False))
        segs.append(Segment('settle', settle_s, linear(p0, p0, 0.0), False))
        segs.append(Segment(n, periods * 2 * math.pi, tr, True))
        here = tr(periods * 2 * math.pi)
    segs.append(Segment('move', move_s, parabolic(here, NOMINAL, move_s), False))
    return Program(segs)


def repeatability_program(cycles: int, move_s: float = 5.0, hold_s: float = 5.0,
                          points: Sequence[str] = tuple(POINTS)) -> Program:
    """Section 4.2: linear 5 s moves between the points, 5 s holds, ``cycles`` times."""
    segs: list[Segment] = []
    here = NOMINAL
    for _ in range(cycles):
        for n in points:
            segs.append(Segment('move', move_s, linear(here, POINTS[n], move_s), False))
            segs.append(Segment(n, hold_s, linear(POINTS[n], POINTS[n], 0.0), True))
            here = POINTS[n]
    return Program(segs)
