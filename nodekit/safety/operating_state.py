"""CRTK operating state of a device: DISABLED, ENABLED, PAUSED, FAULT (pure logic).

Commands (CRTK ``state_command``): ``enable``, ``disable``, ``pause``, ``resume``.
- enable: DISABLED or FAULT -> ENABLED (re-enabling is how an operator clears a fault)
- disable: any -> DISABLED
- pause: ENABLED -> PAUSED; resume: PAUSED -> ENABLED
- fault(reason): any -> FAULT (raised by the node itself, e.g. a watchdog)
Only ENABLED lets a device move; every other state holds the actuators.
"""
from __future__ import annotations

DISABLED, ENABLED, PAUSED, FAULT = 'DISABLED', 'ENABLED', 'PAUSED', 'FAULT'
STATES = (DISABLED, ENABLED, PAUSED, FAULT)
COMMANDS = ('enable', 'disable', 'pause', 'resume')

_TRANSITIONS = {
    ('enable', DISABLED): ENABLED, ('enable', FAULT): ENABLED, ('enable', ENABLED): ENABLED,
    ('disable', DISABLED): DISABLED, ('disable', ENABLED): DISABLED,
    ('disable', PAUSED): DISABLED, ('disable', FAULT): DISABLED,
    ('pause', ENABLED): PAUSED, ('pause', PAUSED): PAUSED,
    ('resume', PAUSED): ENABLED, ('resume', ENABLED): ENABLED,
}


class OperatingState:
    def __init__(self, initial: str = DISABLED) -> None:
        if initial not in STATES:
            raise ValueError(f'unknown operating state {initial!r}')
        self.state = initial
        self.reason = ''

    @property
    def enabled(self) -> bool:
        return self.state == ENABLED

    def command(self, cmd: str) -> tuple[bool, str]:
        """Apply a CRTK state command; returns (accepted, explanation)."""
        cmd = cmd.strip().lower()
        if cmd not in COMMANDS:
            return False, f'unknown state command {cmd!r} (expected one of {", ".join(COMMANDS)})'
        new = _TRANSITIONS.get((cmd, self.state))
        if new is None:
            return False, f'{cmd!r} is not allowed in state {self.state}'
        self.state, self.reason = new, f'commanded {cmd}'
        return True, self.reason

    def fault(self, reason: str) -> bool:
        """Enter FAULT; returns True if this was a transition."""
        changed = self.state != FAULT
        self.state, self.reason = FAULT, reason
        return changed
