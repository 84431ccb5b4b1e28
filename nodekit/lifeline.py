"""A node started by the launcher ends when the launcher ends, however the launcher ended.

The launcher puts its pid into ``LAB_LAUNCHER_PID``. :func:`bind_to_launcher`, called by
every node before anything else, asks the kernel for SIGTERM when its parent dies
(``prctl(PR_SET_PDEATHSIG)``; the node's SIGTERM handling then leaves the hardware safe and
exits 0) and exits at once if the launcher is already gone. So closing the terminal, or a
SIGKILL of the launcher, never leaves a node of the graph running.
"""
from __future__ import annotations

import ctypes
import os
import signal

ENV = 'LAB_LAUNCHER_PID'
_PR_SET_PDEATHSIG = 1


def bind_to_launcher() -> bool:
    """Bind this process's life to the launcher's; False when not started by one."""
    pid = os.environ.pop(ENV, None)              # not inherited by this node's own children
    if not pid:
        return False
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), 'prctl(PR_SET_PDEATHSIG) failed')
    if os.getppid() != int(pid):                 # the launcher died before the prctl
        raise SystemExit(0)
    return True
