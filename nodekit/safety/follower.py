"""What a node that commands devices makes of their CRTK states (pure logic; LabNode wires
it to the devices' ``operating_state`` topics).

A drive or controller follows the devices below it (the mock or real hardware it commands, the
drive under a controller): it is PAUSED while any of them reports anything but ENABLED, and
resumes when they all do again, so a drive does not wind up against hardware that takes no
commands and what watches it (a teleop) stops with it. A device never heard from counts as
ENABLED (a graph without it goes on as before).

A gap in the follower's own cycles (its process hung or starved while the hardware's
watchdog ran on) or a hardware input gone silent puts the devices it has heard from in
doubt: they count as UNKNOWN until each reports a state stamped at or after the moment the
doubt began (a state sent before then says what the device was, not what it is; a reliable
message lost while the process was stopped comes back only with the writer's next
heartbeat). Times are integer ns of device time.
"""
from __future__ import annotations

from typing import Sequence

from .operating_state import ENABLED, PAUSED, OperatingState

# a gap in a node's own cycles longer than this (a hang, a starved process) puts its devices
# in doubt: half the mocks' 0.5 s quick stop
RESYNC_GAP_S = 0.25

# the operating-state heartbeat of a node (a report on change besides)
HEARTBEAT_S = 1.0


def device_heartbeat_s(quick_stop_s: float) -> float:
    """The heartbeat of a device that quick-stops ``quick_stop_s`` after its commands were
    held. A follower in doubt stops commanding, so the device holds and says nothing new; the
    follower resumes on the device's next report, which must come before the quick stop
    (after a doubt of RESYNC_GAP_S or an input silence): a fifth of it, at most HEARTBEAT_S.
    At 1 Hz a doubt near its start ended, more often than not, in the quick stop it guards
    against (the urchin's start in CI: PAUSED, then FAULT 0.5 s later)."""
    return min(HEARTBEAT_S, quick_stop_s / 5.0)


class DeviceFollower:
    def __init__(self, names: Sequence[str]) -> None:
        self.states: dict[str, str] = {n: ENABLED for n in names}
        self.heard: set[str] = set()
        self.doubt_since: dict[str, int] = {}   # device -> a state must be stamped after this
        self.paused_for = ''                    # why the follower paused itself ('' if not)

    def blocking(self) -> str:
        """The first device that is not ENABLED, with its state ('' if none)."""
        return next((f'{n} {s}' for n, s in self.states.items() if s != ENABLED), '')

    def heard_state(self, name: str, state: str, t_ns: int) -> bool:
        """A device reported ``state`` stamped ``t_ns``; whether that changes anything."""
        self.heard.add(name)
        if name in self.doubt_since:
            if t_ns < self.doubt_since[name]:
                return False                  # from before the doubt: what it was
            del self.doubt_since[name]
        elif self.states.get(name) == state:
            return False
        self.states[name] = state
        return True

    def doubt(self, since_ns: int, why: str) -> bool:
        """Count the devices heard from so far as UNKNOWN until each reports a state stamped
        at or after ``since_ns``; whether any was (one never heard from is not doubted)."""
        heard = [n for n in self.states if n in self.heard]
        for n in heard:
            self.doubt_since[n] = since_ns
            self.states[n] = f'UNKNOWN ({why})'
        return bool(heard)

    @staticmethod
    def gap(t_ns: int, last_ns: int | None, max_gap_s: float = RESYNC_GAP_S) -> str:
        """Why the cycle at ``t_ns`` after the one at ``last_ns`` is a gap ('' if it is not)."""
        if last_ns is None or last_ns < 0 or t_ns - last_ns <= max_gap_s * 1e9:
            return ''
        return f'{(t_ns - last_ns) * 1e-9:.2f} s without a cycle'

    def apply(self, state: OperatingState) -> None:
        """Pause ``state`` while a device blocks, resume it when none does and it was this
        follower that paused it (an operator's pause stays)."""
        blocking = self.blocking()
        if blocking and state.state == ENABLED:
            state.command('pause')
            state.reason = self.paused_for = f'paused: {blocking}'
        elif not blocking and self.paused_for and state.state == PAUSED:
            state.command('resume')
            self.paused_for = ''
        elif blocking and self.paused_for:
            state.reason = self.paused_for = f'paused: {blocking}'
