"""Wall-clock pacing of a simulated device: how many fixed physics steps a tick must run so
that simulated time keeps up with real time (a late tick runs more, a long stall is not
caught up beyond ``max_steps``)."""
from __future__ import annotations

import time
from typing import Callable


class SimClock:
    def __init__(self, dt: float, max_steps: int,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.dt, self.max_steps, self._clock = dt, max_steps, clock
        self.t = clock()

    def steps(self) -> int:
        now = self._clock()
        n = int(round((now - self.t) / self.dt))
        if n >= self.max_steps:
            self.t = now                 # a stall: resume from now instead of racing
            return self.max_steps
        self.t += n * self.dt
        return n
