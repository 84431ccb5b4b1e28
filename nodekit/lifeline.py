"""A node started by the launcher ends when the launcher ends, however the launcher ended.

The launcher puts its pid into ``LAB_LAUNCHER_PID``. :func:`bind_to_launcher`, called by
every node before anything else, asks the kernel for SIGTERM when its parent dies
(``prctl(PR_SET_PDEATHSIG)``; the node's SIGTERM handling then leaves the hardware safe and
exits 0) and exits at once if the launcher is already gone. So closing the terminal, or a
SIGKILL of the launcher, never leaves a node of the graph running. :func:`bound_shutdown`,
armed by the first stop signal, ends a process whose shutdown hangs: its threads' stacks on
stderr and exit 1 after the launcher's own grace (``SHUTDOWN_GRACE_S``), and the kernel's
SIGALRM a little later for a hang past the interpreter's end (a middleware destructor).
"""
from __future__ import annotations

import ctypes
import faulthandler
import os
import signal

ENV = 'LAB_LAUNCHER_PID'
_PR_SET_PDEATHSIG = 1
SHUTDOWN_GRACE_S = 5.0       # also the launcher's SIGINT grace before its SIGTERM
_armed: list[bool] = []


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


def bound_shutdown(grace_s: float = SHUTDOWN_GRACE_S) -> None:
    """Called by a node's stop-signal handler: from now on the process ends within
    ``grace_s`` (stacks dumped, exit 1) however its clean-up goes, and within ``grace_s`` + 3 s
    even if the interpreter is already gone (SIGALRM's default action). Once per process."""
    if _armed:
        return
    _armed.append(True)
    faulthandler.dump_traceback_later(grace_s, exit=True)
    signal.alarm(int(grace_s) + 3)
