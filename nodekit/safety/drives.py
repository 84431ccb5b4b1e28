"""The communication watchdogs of a device's drives, together (pure logic; integer ns of
device time).

A device has one or more command channels (the ESD's two arms, the Delta's valve block, the
urchin's joint drives), each with its own ``DriveWatchdog``: a command drives the channel's
actuators for at most the timeout after the device cycle it answered, then the channel is
held (HOLD: the device's own choice of safe action), and a quick stop later the device
FAULTs. ``update`` says, for one device cycle, which channels have just stopped being driven
and which have just quick-stopped, once each: the mock device (nodekit.mock_device) acts on
those. The device is busy (CRTK ``is_busy``) while a channel is LIVE.
"""
from __future__ import annotations

from typing import NamedTuple, Sequence

from .watchdog import DriveState, DriveWatchdog


class DriveEvents(NamedTuple):
    held: list[str]             # LIVE -> not LIVE at this cycle
    quick_stopped: list[str]    # entered QUICK_STOP at this cycle


class DriveGroup:
    def __init__(self, channels: Sequence[str], command_timeout_s: float,
                 quick_stop_s: float) -> None:
        if not channels:
            raise ValueError('a device has at least one drive channel')
        self.watchdogs = {c: DriveWatchdog(command_timeout_s, quick_stop_s) for c in channels}
        self.timeout_s, self.quick_stop_s = command_timeout_s, quick_stop_s

    def command(self, channel: str, cycle_ns: int, now_ns: int) -> bool:
        """Whether a command answering device cycle ``cycle_ns`` drives ``channel`` (at the
        device's present cycle ``now_ns``; DriveWatchdog.command says when it is refused)."""
        return self.watchdogs[channel].command(cycle_ns, now_ns)

    def update(self, now_ns: int) -> DriveEvents:
        held, stopped = [], []
        for c, wd in self.watchdogs.items():
            was_live, stops = wd.live, wd.quick_stops
            wd.update(now_ns)
            if was_live and not wd.live:
                held.append(c)
            if stops != wd.quick_stops:
                stopped.append(c)
        return DriveEvents(held, stopped)

    def rearm(self, now_ns: int) -> None:
        """Enabled at ``now_ns``: every channel IDLE until a command stamped at or after it."""
        for wd in self.watchdogs.values():
            wd.rearm(now_ns)

    def live(self, channel: str | None = None) -> bool:
        """Whether ``channel`` (None: any channel) is driven by its commands now."""
        if channel is not None:
            return self.watchdogs[channel].live
        return any(wd.live for wd in self.watchdogs.values())

    def state(self, channel: str) -> DriveState:
        return self.watchdogs[channel].state

    @property
    def holds(self) -> int:
        return sum(wd.holds for wd in self.watchdogs.values())

    @property
    def refused(self) -> int:
        return sum(wd.refused for wd in self.watchdogs.values())

    @property
    def quick_stops(self) -> int:
        return sum(wd.quick_stops for wd in self.watchdogs.values())
