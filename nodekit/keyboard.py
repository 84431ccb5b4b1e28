"""The keyboard of the terminal a graph was started from, read by one console node.

The launcher hands its terminal to the one node whose ``NodeSpec`` has ``terminal=True``
(that node's standard input is the terminal, every other node's is /dev/null) and restores
the terminal's settings when the graph ends, whatever became of the node. The node reads
the keys with :class:`KeyReader`: cbreak mode without echo (each key arrives at once and is
not printed; Ctrl-C still interrupts the launcher), non-blocking reads, the settings
restored on :meth:`KeyReader.close`. A terminal that hangs up (closed window, ended tmux
session) reads as end of file: the reader reports it lost and the console holds.
"""
from __future__ import annotations

import os
import select
import termios
import tty


class KeyReader:
    def __init__(self, fd: int = 0) -> None:
        self.fd = fd
        self._saved: list | None = None
        self.lost = False
        try:
            self.available = os.isatty(fd)
        except OSError:
            self.available = False
        if self.available:
            self._saved = termios.tcgetattr(fd)
            tty.setcbreak(fd, termios.TCSANOW)          # no line buffering, no echo

    def keys(self) -> str:
        """The keys typed since the last call (never blocks)."""
        if not self.available:
            return ''
        chunks = []
        try:
            while select.select([self.fd], [], [], 0)[0]:
                data = os.read(self.fd, 64)
                if not data:                              # hung up
                    self._lose()
                    break
                chunks.append(data.decode(errors='ignore'))
        except OSError:
            self._lose()
        return ''.join(chunks)

    def _lose(self) -> None:
        self.available, self.lost = False, True

    def close(self) -> None:
        """Restore the terminal's settings (a hung-up terminal has none to restore)."""
        if self._saved is not None:
            try:
                termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)
            except (OSError, termios.error):
                pass
            self._saved = None
