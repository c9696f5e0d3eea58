"""A status line on stderr for work that takes a while (``halfcar paper``, ``ride --plot``).

Silence for a dozen seconds reads as a hang.  A command wraps its work in
:class:`Status`; the work says what it is doing with :func:`step`.  After
:data:`DELAY` seconds the line appears, ``halfcar paper: drawing the figures
(5 s)``, rewritten in place every :data:`INTERVAL` seconds, and it is erased
when the work ends.  Only where stderr is a terminal: piped or captured
output gets nothing, so logs and tests see only the command's own lines.
"""

from __future__ import annotations

import sys
import threading
import time
from typing import TextIO

DELAY = 2.0  # s before the line appears: quick work never shows it
INTERVAL = 0.5  # s between rewrites of the elapsed time

_active: Status | None = None


def step(text: str) -> None:
    """Say what the work is doing now, on the active status line (a no-op without one)."""
    if _active is not None:
        _active.text = text


class Status:
    """The status line of one command's work, as a context manager.

    Parameters
    ----------
    command
        What the line starts with (``halfcar paper``).
    stream
        Where it goes (default ``sys.stderr``); nothing is written unless its
        ``isatty()`` is true.
    delay, interval
        Seconds before the line first appears, and between rewrites.
    """

    def __init__(
        self,
        command: str,
        stream: TextIO | None = None,
        delay: float = DELAY,
        interval: float = INTERVAL,
    ):
        self.command = command
        self.text = "working"
        self._stream = sys.stderr if stream is None else stream
        self._delay, self._interval = delay, interval
        self._done = threading.Event()
        self._thread: threading.Thread | None = None
        self._width = 0

    def __enter__(self) -> Status:
        global _active
        _active = self
        isatty = getattr(self._stream, "isatty", None)
        if isatty is not None and isatty():
            self._thread = threading.Thread(target=self._run, name="halfcar-status", daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc_info) -> None:
        global _active
        _active = None
        self._done.set()
        if self._thread is not None:
            self._thread.join()
            if self._width:  # erase it, so the command's own output starts clean
                self._stream.write("\r" + " " * self._width + "\r")
                self._stream.flush()

    def _run(self) -> None:
        start = time.monotonic()
        if self._done.wait(self._delay):
            return
        while not self._done.is_set():
            line = f"{self.command}: {self.text} ({time.monotonic() - start:.0f} s)"
            padding = " " * max(0, self._width - len(line))
            self._stream.write("\r" + line + padding)
            self._stream.flush()
            self._width = max(self._width, len(line))
            self._done.wait(self._interval)
