"""Ctrl-C (or a notebook's interrupt) during a solve stops it at the end of the current
iteration, and the solve returns the last accepted iterate, marked interrupted; a second
Ctrl-C interrupts at once, as usual.

Scopes nest: a scene planned in stages (or the command line's ``plan``) opens one scope around
all its solves, and each solve inside it shares that scope's request, so that after a Ctrl-C
the solves still to come return at once with their starting point, and the scene ends with the
last accepted iterate of the stage it was in.
"""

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


_active: list[StopRequest] = []       # the open scopes' request (one, shared by nested scopes)


@contextmanager
def stop_on_interrupt():
    """A :class:`StopRequest` that the first SIGINT sets (main thread only; elsewhere it is
    never set and SIGINT keeps its handler). Inside an open scope, that scope's request."""
    if _active:
        yield _active[-1]
        return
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
    _active.append(stop)
    try:
        yield stop
    finally:
        _active.pop()
        signal.signal(signal.SIGINT, previous)
