"""The base of every mock device node (as ros2_control's ``mock_components`` are of its
hardware interfaces): what a device does with its commands and its state, so that a robot's
mock holds only its physics, its messages and its explicit choice of what its actuators do
when they are not driven.

``MockDevice`` owns:
- the clock master (nodekit.lockstep.ClockMaster), on the wall clock or in lockstep: it runs
  ``cycle(t_ns)``, one device cycle: the cycle commands age from, then the robot's
  ``tick(t_ns)``;
- the drives' communication watchdogs (nodekit.safety.drives.DriveGroup, one per channel in
  ``CHANNELS``, device time): a command drives its channel for ``command_timeout_s`` after
  the cycle it answered; then the channel is held (``on_hold``), and ``quick_stop_s`` later
  the device FAULTs;
- the CRTK state (``~/operating_state``, ENABLED at power-on, its heartbeat a fifth of the
  quick stop: a follower in doubt hears it before the quick stop): leaving ENABLED turns the
  drives off (``on_drives_off``) and enabling re-arms the watchdogs (``on_enable``): each
  channel is IDLE, its actuators as they were left, until a command stamped at or after the
  enable, so re-enabling never drives to a command sent before it. Both act between two
  device cycles, never inside one (the clock's lock);
- ``is_busy``: a channel is driven by its commands now.

A robot's mock defines ``CHANNELS``, ``HOLD_ACTION`` (what ``on_hold`` does, in words, for
the log), the parameters ``command_timeout_s`` and ``quick_stop_s``, the three hooks, and
takes each command through ``with self.command(channel, stamp, answers) as take:``, storing
it only ``if take``. Its ``tick`` calls ``watch_drives(t_ns)`` every cycle (or every physics
step). It calls ``start_device()`` last in its ``__init__``.
"""
from __future__ import annotations

from contextlib import contextmanager
from typing import Any, Iterator

from .lockstep import ClockMaster
from .node import LabNode, stamp_ns
from .safety.drives import DriveGroup
from .safety.follower import device_heartbeat_s
from .safety.operating_state import ENABLED


class MockDevice(LabNode):
    CHANNELS: tuple[str, ...] = ('drives',)
    HOLD_ACTION = 'held'                # what on_hold does, in words
    LATENCY = 'sample_to_command'       # the hop latency of a taken command (real time)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.drives = DriveGroup(self.CHANNELS, self.p.command_timeout_s, self.p.quick_stop_s)
        self.cycle_ns: int | None = None       # the present device cycle: commands age from it

    def start_device(self) -> None:
        """The CRTK state (ENABLED: switched on as the robot is) and the clock master
        ticking ``tick``; last in the subclass's ``__init__``, once what they act on
        exists."""
        self.setup_operating_state(ENABLED, self._on_state,
                                   heartbeat_s=device_heartbeat_s(self.p.quick_stop_s))
        self.clock = ClockMaster.of(self, self.cycle)
        self.add_status('drives', lambda: (0, ', '.join(
            f'{c} {self.drives.state(c).value}' for c in self.CHANNELS), {
            'holds': self.drives.holds, 'refused_commands': self.drives.refused,
            'quick_stops': self.drives.quick_stops}))

    # --------------------------------------------------------------- the robot's choices
    def tick(self, t_ns: int) -> None:
        """One device cycle ending at ``t_ns``."""
        raise NotImplementedError

    def on_hold(self, channel: str) -> None:
        """``channel``'s commands stopped (its watchdog timed out): make it safe."""
        raise NotImplementedError

    def on_drives_off(self) -> None:
        """The device left ENABLED (disabled, paused, FAULT): every actuator safe."""
        raise NotImplementedError

    def on_enable(self) -> None:
        """The device is ENABLED again; the channels stay IDLE until their next command."""

    # --------------------------------------------------------------- the shared part
    @contextmanager
    def command(self, channel: str, stamp: Any, answers: str) -> Iterator[bool]:
        """A command for ``channel`` stamped ``stamp`` (the device cycle it answers). Yields
        whether it drives the actuators: the device ENABLED and the channel's watchdog taking
        it (not late, not from before an enable, not far ahead). The body stores it under
        the clock's lock (a command never lands inside a device cycle); the clock master
        hears the answer ``answers`` after the body, taken or not (lockstep)."""
        t = stamp_ns(stamp)
        try:
            if not self._state().enabled:           # drives off: commands are not taken
                yield False
                return
            self.record_latency(stamp, self.LATENCY)    # (in real time only)
            with self.clock.lock:
                yield self.cycle_ns is not None and self.drives.command(channel, t,
                                                                        self.cycle_ns)
        finally:
            self.clock.answer(answers, t)

    def watch_drives(self, t_ns: int) -> bool:
        """The drives' watchdogs at device time ``t_ns`` (every cycle, or every physics
        step): a channel whose commands stopped is held, a quick stop FAULTs the device,
        ``is_busy`` follows. Returns whether a channel is driven."""
        events = self.drives.update(t_ns)
        timeout = self.drives.timeout_s
        for c in events.held:
            self.on_hold(c)
            self.report_recurring(f'{c} commands', f'{c}: no command for {timeout:g} s of '
                                  f'device time: {self.HOLD_ACTION}')
        for c in events.quick_stopped:
            self.fault(f'{c}: no command for {timeout + self.drives.quick_stop_s:g} s of '
                       'device time: quick stop')
        live = self.drives.live()
        self.set_busy(self._state().enabled and live, t_ns)
        return live

    def cycle(self, t_ns: int) -> None:
        """One device cycle ending at ``t_ns`` (what the clock master runs, under its lock):
        commands from now on age from it, then the robot's ``tick``."""
        self.cycle_ns = t_ns
        self.tick(t_ns)

    def _on_state(self, old: str, new: str) -> None:
        with self.clock.lock:                  # between two device cycles, not inside one
            if new == ENABLED:
                self.drives.rearm(self.clock.device_now_ns())
                self.on_enable()
            else:
                self.on_drives_off()
