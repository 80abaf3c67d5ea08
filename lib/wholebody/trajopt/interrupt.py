"""Ctrl-C (or a notebook's interrupt) during a solve stops it at the end of the current
iteration, and the solve returns the last accepted iterate, marked interrupted; a second
Ctrl-C interrupts at once, as usual."""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager


class StopRequest:
    """Called by a solver once per iteration: True once the user asked it to stop."""

    def __init__(self):
        self.requested = False

    def __call__(self) -> bool:
        return self.requested


@contextmanager
def stop_on_interrupt():
    """A :class:`StopRequest` that the first SIGINT sets (main thread only; elsewhere it is
    never set and SIGINT keeps its handler)."""
    stop = StopRequest()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return
    previous = signal.getsignal(signal.SIGINT)

    def handler(signum, frame):
        if stop.requested:
            signal.signal(signal.SIGINT, previous)
            raise KeyboardInterrupt
        stop.requested = True

    signal.signal(signal.SIGINT, handler)
    try:
        yield stop
    finally:
        signal.signal(signal.SIGINT, previous)
