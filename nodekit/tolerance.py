"""Manufacturing tolerance: a device's true parameters, drawn around its nominal values.

A mock device is built from its nominal parameters (a dataclass, the datasheet) and a table
of relative spreads (1 sigma), e.g. ``{'coulomb': 0.2}`` for +-20 % friction from unit to
unit. ``drawn`` returns the unit this run simulates: each listed field scaled by
(1 + scale * spread * z), z standard normal truncated to +-2 (no unit far outside its
tolerance band), from the run's random stream, so a noise seed fixes the unit too. A
controller never sees the drawn values: it has its own nominal model.
"""
from __future__ import annotations

import dataclasses
from typing import Any, Mapping

import numpy as np

TRUNCATE = 2.0


def drawn(nominal: Any, spread: Mapping[str, float], rng: np.random.Generator,
          scale: float = 1.0) -> Any:
    """One unit of ``nominal`` (a dataclass instance); ``scale`` 0 gives the nominal."""
    if scale < 0.0:
        raise ValueError(f'tolerance scale must be >= 0, got {scale}')
    names = {f.name for f in dataclasses.fields(nominal)}
    unknown = set(spread) - names
    if unknown:
        raise ValueError(f'no such parameters of {type(nominal).__name__}: {sorted(unknown)}')
    changes = {}
    for name in sorted(spread):             # a fixed order: the same unit for a seed
        z = float(np.clip(rng.standard_normal(), -TRUNCATE, TRUNCATE))
        changes[name] = getattr(nominal, name) * (1.0 + scale * spread[name] * z)
    return dataclasses.replace(nominal, **changes)


class Wander:
    """A parameter that wanders in service (friction with temperature and wear, a supply's
    pressure band): n relative deviations, each an Ornstein-Uhlenbeck process of SD ``sd``
    and correlation time ``tau_s``, stepped exactly (x <- x e^(-dt/tau) + sd sqrt(1 -
    e^(-2 dt/tau)) z), starting from its stationary distribution."""

    def __init__(self, sd: float, tau_s: float, rng: np.random.Generator, n: int = 1) -> None:
        if sd < 0.0 or tau_s <= 0.0:
            raise ValueError(f'wander needs sd >= 0 and tau_s > 0, got {sd}, {tau_s}')
        self.sd, self.tau, self.rng = sd, tau_s, rng
        self.x = sd * rng.standard_normal(n)

    def step(self, dt: float) -> np.ndarray:
        if self.sd == 0.0:
            return self.x
        a = np.exp(-dt / self.tau)
        self.x = self.x * a + self.sd * np.sqrt(1.0 - a * a) * self.rng.standard_normal(len(self.x))
        return self.x
