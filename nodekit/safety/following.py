"""A drive's following-error watch: the error between what it commands and what its
encoders read may stay above its limit for less than a time; once it has stayed there for
``time_s`` the drive holds and FAULTs (a stuck encoder, a blocked joint, a broken tendon).
Times are the samples' stamps (ns): the same sample faults in every run."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass
class FollowingError:
    limit: float                  # the error's unit (rad for the robots here)
    time_s: float
    over_since_ns: int | None = None

    def reset(self) -> None:
        """Start again (every change of the drive's state does)."""
        self.over_since_ns = None

    def check(self, error: float, t_ns: int) -> bool:
        """Whether ``error`` at ``t_ns`` ends ``time_s`` above the limit without a sample at
        or below it (True: fault)."""
        if error <= self.limit:              # (a NaN error counts as above it)
            self.over_since_ns = None
            return False
        if self.over_since_ns is None:
            self.over_since_ns = t_ns
        return t_ns - self.over_since_ns >= self.time_s * 1e9
