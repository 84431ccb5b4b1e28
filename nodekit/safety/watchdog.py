"""Input watchdogs: an input older than its timeout triggers the node's safe behaviour."""
from __future__ import annotations

import time
from enum import Enum
from typing import Callable


class OnStale(str, Enum):
    """What a node does when an input goes stale."""

    HOLD = 'hold'     # keep the last valid command, stop integrating new motion
    STOP = 'stop'     # command zero motion / current position
    FAULT = 'fault'   # move the device to FAULT (needs an explicit re-enable)


class Watchdog:
    """Tracks the age of one input. ``check()`` reports the fresh -> stale and stale ->
    fresh transitions once each, through the callbacks; ``stale`` is the current verdict.
    A watchdog that never received anything is stale from the start (``armed_at_start``)."""

    def __init__(self, name: str, timeout_s: float, on_stale: OnStale | str,
                 stale_cb: Callable[['Watchdog'], None] | None = None,
                 fresh_cb: Callable[['Watchdog'], None] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        if not timeout_s > 0.0:
            raise ValueError(f'watchdog {name}: timeout must be positive, got {timeout_s}')
        self.name = name
        self.timeout_s = timeout_s
        self.on_stale = OnStale(on_stale)
        self._stale_cb, self._fresh_cb, self._clock = stale_cb, fresh_cb, clock
        self._last: float | None = None
        self.stale = True
        self.trips = 0

    def feed(self) -> None:
        """The input arrived: fresh from now on (the transition reported at once)."""
        self._last = self._clock()
        if self.stale:
            self.check()

    def age(self) -> float:
        return float('inf') if self._last is None else self._clock() - self._last

    def deadline(self) -> float:
        """When, on its clock, it goes stale if nothing arrives (inf when already stale)."""
        return float('inf') if self.stale or self._last is None else self._last + self.timeout_s

    def check(self) -> bool:
        """Update and return the stale verdict, firing the transition callbacks."""
        stale = self.age() > self.timeout_s
        if stale and not self.stale:
            self.trips += 1
            if self._stale_cb:
                self._stale_cb(self)
        elif not stale and self.stale and self._fresh_cb:
            self._fresh_cb(self)
        self.stale = stale
        return stale


class DriveState(str, Enum):
    """What a drive's communication watchdog lets the actuators do."""

    IDLE = 'idle'              # no command yet since power-on / enable: held, not armed
    LIVE = 'live'              # the last command is fresh: it drives the actuators
    HOLD = 'hold'              # command timeout: hold (brake / relaxed pair)
    QUICK_STOP = 'quick_stop'  # held for quick_stop_s more: the device FAULTs


class DriveWatchdog:
    """A drive's communication watchdog on *device* time, as EtherCAT/CANopen drives and
    dVRK's controllers have it: a command drives the actuators for at most
    ``command_timeout_s`` after the device cycle it answered, then the drive holds (HOLD);
    ``quick_stop_s`` later it quick-stops (QUICK_STOP, reported once: the device FAULTs and
    takes commands again only after ``rearm()``, i.e. an explicit enable).

    ``command(cycle_ns, now_ns)`` takes a command answering device cycle ``cycle_ns``; it is
    refused (False) when that cycle is more than the timeout before the device's present
    ``now_ns`` (a late command: stale already) or more than ``FUTURE_S`` after it (a stamp no
    cycle of this device has had; a device thread that ran late is behind the wall clock by
    less). A command stamped ahead ages from ``now_ns``: a future stamp does not extend its
    life. ``update(now_ns)`` returns the state at ``now_ns``. After ``rearm(now_ns)`` a
    command stamped before ``now_ns`` is refused too: it was sent to the disabled device
    and only arrived after the enable (DDS orders no two topics), so re-arming never
    drives the actuators to a command from before. Pure logic, integer ns."""

    FUTURE_S = 1.0

    def __init__(self, command_timeout_s: float, quick_stop_s: float) -> None:
        if not command_timeout_s > 0.0:
            raise ValueError(f'command_timeout_s must be positive, got {command_timeout_s}')
        if not quick_stop_s >= 0.0:
            raise ValueError(f'quick_stop_s must be >= 0, got {quick_stop_s}')
        self.timeout_ns = int(round(command_timeout_s * 1e9))
        self.quick_stop_ns = int(round(quick_stop_s * 1e9))
        self.future_ns = int(self.FUTURE_S * 1e9)
        self.last_ns: int | None = None     # when the last command taken began to age
        self.armed_ns: int | None = None    # commands stamped before this are refused
        self.state = DriveState.IDLE
        self.refused = self.holds = self.quick_stops = 0

    def command(self, cycle_ns: int, now_ns: int) -> bool:
        if self.state == DriveState.QUICK_STOP or now_ns - cycle_ns > self.timeout_ns \
                or cycle_ns - now_ns > self.future_ns \
                or (self.armed_ns is not None and cycle_ns < self.armed_ns):
            self.refused += 1
            return False
        self.last_ns = min(cycle_ns, now_ns)
        self.state = DriveState.LIVE
        return True

    def update(self, now_ns: int) -> DriveState:
        """The state at ``now_ns``; entering QUICK_STOP counts ``quick_stops`` once (a
        device FAULTs when it grows: a hardware thread and an enable may race on ``state``,
        the count says the transition happened on this call)."""
        last = self.last_ns                   # rearm() may run in another thread
        if last is None or self.state in (DriveState.IDLE, DriveState.QUICK_STOP):
            return self.state
        age = now_ns - last
        if age > self.timeout_ns + self.quick_stop_ns:
            self.quick_stops += 1
            self.state = DriveState.QUICK_STOP
        elif age > self.timeout_ns:
            if self.state == DriveState.LIVE:
                self.holds += 1
            self.state = DriveState.HOLD
        else:
            self.state = DriveState.LIVE
        return self.state

    @property
    def live(self) -> bool:
        return self.state == DriveState.LIVE

    def rearm(self, now_ns: int) -> None:
        """Enabled again at device time ``now_ns``: commands are taken from the next one
        stamped at or after it on (IDLE until then)."""
        self.last_ns, self.state, self.armed_ns = None, DriveState.IDLE, now_ns
