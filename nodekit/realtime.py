"""Real-time scheduling of a node's threads, from its ``rt_priority`` and ``cpu_affinity``.

Linux applies both per thread, so every thread of the process is set, the DDS threads
included (those created later inherit the settings). SCHED_FIFO needs CAP_SYS_NICE (root,
or the capability given to the interpreter); without it the node warns once, clearly, and
keeps normal scheduling.
"""
from __future__ import annotations

import os
from typing import Any, Sequence


def _threads() -> list[int]:
    try:
        return [int(t) for t in os.listdir('/proc/self/task')]
    except OSError:
        return [0]


def set_fifo(priority: int) -> str | None:
    """SCHED_FIFO at ``priority`` for every thread; returns an error text or None."""
    try:
        for tid in _threads():
            os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority))
    except PermissionError:
        return 'no CAP_SYS_NICE'
    except OSError as err:
        return str(err)
    return None


def set_affinity(cpus: Sequence[int]) -> str | None:
    try:
        for tid in _threads():
            os.sched_setaffinity(tid, set(cpus))
    except OSError as err:
        return str(err)
    return None


def apply_realtime(node: Any) -> None:
    """Apply the node's ``rt_priority`` and ``cpu_affinity`` parameters."""
    p, log = node.p, node.get_logger()
    if p.rt_priority > 0:
        err = set_fifo(p.rt_priority)
        if err:
            log.warning(f'rt_priority {p.rt_priority}: SCHED_FIFO refused ({err}); the node '
                        'runs with normal scheduling')
        else:
            log.info(f'SCHED_FIFO priority {p.rt_priority} on every thread')
    cpus = [c for c in p.cpu_affinity if c >= 0]
    if cpus:
        err = set_affinity(cpus)
        if err:
            log.warning(f'cpu_affinity {cpus} refused ({err}); the node may run on any CPU')
        else:
            log.info(f'running on CPUs {cpus}')
