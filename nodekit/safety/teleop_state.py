"""The teleop state machine, dVRK-style (pure logic; nodekit.teleop_watch wires it).

States:
- DISABLED: not following. Entered at once when the teleop is commanded ``disable``, or when
  any device it drives reports anything but ENABLED (FAULT, DISABLED, PAUSED) or its
  operating state goes stale (nothing for ``state_timeout_s``).
- ALIGNING: every device ENABLED and fresh, the teleop enabled; waiting for the operator:
  present, clutch released, console samples coming. The mapping re-centres when it leaves
  this state, so engaging never makes an arm jump.
- ENABLED: following. The clutch, the operator leaving or a silent console -> ALIGNING (the
  arms hold; releasing the clutch re-engages without a jump); a device leaving ENABLED ->
  DISABLED.

While the devices that were ready have stopped being so (a fault, a pause, a stale state),
``hold_measured`` is true: the arms are not driven, so the teleop's setpoints should follow
their measured poses (dVRK: an arm that is not enabled takes its measured position as its
setpoint), and resuming starts from where the arm is, not from where the setpoint was.

Commands (``state_command``): ``enable`` (DISABLED -> ALIGNING once the devices are ready;
how an operator resumes after a device fault was cleared), ``disable`` (any -> DISABLED,
until ``enable``). Times are seconds on the caller's clock.
"""
from __future__ import annotations

from typing import Iterable

DISABLED, ALIGNING, ENABLED = 'DISABLED', 'ALIGNING', 'ENABLED'
STATES = (DISABLED, ALIGNING, ENABLED)
COMMANDS = ('enable', 'disable')
DEVICE_ENABLED = 'ENABLED'


class TeleopStateMachine:
    def __init__(self, devices: Iterable[str], state_timeout_s: float,
                 enabled: bool = True) -> None:
        if not state_timeout_s > 0.0:
            raise ValueError(f'state_timeout_s must be positive, got {state_timeout_s}')
        self.devices = tuple(devices)
        self.timeout = state_timeout_s
        self.commanded = enabled
        self.state = DISABLED
        self.reason = 'waiting for ' + (', '.join(self.devices) or 'the operator')
        self.transitions = 0
        self._device: dict[str, tuple[str, float]] = {}
        self.present = self.clutch = False
        self.console_ok = False
        self.was_ready = False                 # every device ENABLED and fresh, once
        self.hold_measured = False

    # ------------------------------------------------------------------ inputs
    def device_state(self, name: str, state: str, t: float) -> bool:
        """A device's operating state arrived at time t; returns whether the state changed."""
        if name in self.devices:
            self._device[name] = (state, t)
        return self.update(t)

    def operator(self, present: bool, clutch: bool, t: float) -> bool:
        self.present, self.clutch = bool(present), bool(clutch)
        return self.update(t)

    def console(self, fresh: bool, t: float) -> bool:
        """Whether console samples are coming (the caller's watchdog)."""
        self.console_ok = bool(fresh)
        return self.update(t)

    def command(self, cmd: str, t: float) -> tuple[bool, str]:
        cmd = cmd.strip().lower()
        if cmd not in COMMANDS:
            return False, f'unknown teleop command {cmd!r} (expected one of {", ".join(COMMANDS)})'
        self.commanded = cmd == 'enable'
        self.update(t)
        return True, f'commanded {cmd}'

    # ------------------------------------------------------------------ verdict
    def devices_blocking(self, t: float) -> str:
        """Why the devices do not allow following ('' when they all do)."""
        for name in self.devices:
            got = self._device.get(name)
            if got is None:
                return f'no operating state from {name}'
            state, t_rx = got
            if state != DEVICE_ENABLED:
                return f'{name} {state}'
            if t - t_rx > self.timeout:
                return f'{name} operating state stale ({t - t_rx:.2f} s)'
        return ''

    def update(self, t: float) -> bool:
        """Re-evaluate at time t (also what a periodic check calls, for staleness); returns
        whether the state changed."""
        blocking = self.devices_blocking(t)
        self.was_ready = self.was_ready or not blocking
        self.hold_measured = self.was_ready and bool(blocking)
        if not self.commanded:
            new, why = DISABLED, 'commanded disable'
        elif blocking:
            new, why = DISABLED, blocking
        elif not self.console_ok:
            new, why = ALIGNING, 'console silent'
        elif not self.present:
            new, why = ALIGNING, 'operator not present'
        elif self.clutch:
            new, why = ALIGNING, 'clutch pressed'
        else:
            new, why = ENABLED, 'following'
        changed = new != self.state
        if changed:
            self.transitions += 1
        self.state, self.reason = new, why
        return changed

    @property
    def following(self) -> bool:
        return self.state == ENABLED

    def next_deadline(self) -> float:
        """The earliest time a device state can go stale (inf when none is tracked)."""
        return min((t + self.timeout for _, t in self._device.values()), default=float('inf'))
