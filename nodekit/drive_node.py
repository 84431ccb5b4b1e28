"""The base of every servo drive node (the ESD's servo_drive, the Delta's servo_drive, the
urchin's controller), as nodekit.mock_device is of the mocks: what a drive does with its
encoder samples and its cycles, so that a robot's drive holds only its law and its messages.

A drive answers each encoder sample with one command (one bus cycle), per channel (an ESD
arm, the Delta's valve block, the urchin's joints). ``DriveNode`` owns, per channel:

- which samples it answers (``take_sample``): the values of the drive's joints, all finite,
  stamped after the last sample it answered and not from the future (one stamped in the far
  future would make it refuse every later one: found by tools/fuzz_inputs.py);
- the start of a cycle (``begin_cycle``): the time since the last cycle answered, and the
  pause after a gap in its own cycles (``LabNode.pause_after_gap``: the process hung while
  the hardware's watchdog went on, so the hardware may have quick-stopped meanwhile);
- whether a setpoint still drives a cycle (``setpoint_live``: by the stamps, so the same
  sample in every run, however late the setpoint's message came);
- the following-error watch (nodekit.safety.following): whether the error has stayed above
  its limit for its time (``following_exceeded``: the drive then holds and FAULTs); every
  change of the drive's state restarts it.

A drive lists its ``CHANNELS``, calls ``setup_drive(limit, time_s)`` in its ``__init__``
once its parameters are read, and ``restart_following()`` from its state-change callback.
What a cycle does (the law, holding, relaxing) is the drive's own.
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .conversions import finite_joint_values
from .node import LabNode, stamp_ns
from .safety.following import FollowingError


class DriveNode(LabNode):
    CHANNELS: tuple[str, ...] = ('drives',)

    def setup_drive(self, following_limit: float = float('inf'),
                    following_time_s: float = 0.0) -> None:
        self.answered: dict[str, int | None] = {c: None for c in self.CHANNELS}
        self.following = {c: FollowingError(following_limit, following_time_s)
                          for c in self.CHANNELS}

    def take_sample(self, channel: str, msg: Any, names: Sequence[str]
                    ) -> tuple[np.ndarray, int] | None:
        """(positions of ``names``, stamp ns) of an encoder sample the drive answers, or None
        (not finite, not after the last one answered, or from the future)."""
        q = finite_joint_values(msg, names)
        t = stamp_ns(msg.header.stamp)
        last = self.answered[channel]
        if q is None or (last is not None and t <= last) or not self.stamp_plausible(t):
            return None
        return q, t

    def begin_cycle(self, channel: str, t_ns: int) -> tuple[int | None, bool]:
        """Start answering the sample stamped ``t_ns``: (ns since the last cycle answered,
        None for the first; whether that was a gap the node now pauses for)."""
        last = self.answered[channel]
        gap = self.pause_after_gap(t_ns, last)
        self.answered[channel] = t_ns
        return (None if last is None else t_ns - last), gap

    @staticmethod
    def setpoint_live(t_ns: int, t_sp_ns: int, timeout_s: float) -> bool:
        """Whether a setpoint stamped ``t_sp_ns`` still drives the cycle at ``t_ns``."""
        return t_ns - t_sp_ns <= timeout_s * 1e9

    def following_exceeded(self, channel: str, error: float, t_ns: int) -> bool:
        """Watch ``channel``'s following error at ``t_ns``: True once it stayed above its
        limit for its time (the drive holds and FAULTs)."""
        return self.following[channel].check(error, t_ns)

    def restart_following(self) -> None:
        for f in self.following.values():
            f.reset()

    def set_following_limits(self, limit: float, time_s: float) -> None:
        """Live parameters: the new limit and time from the next sample on."""
        for f in self.following.values():
            f.limit, f.time_s = limit, time_s
