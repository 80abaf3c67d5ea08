"""The one place that imports dartpy, plus a helper that captures DART's C++ log lines (and,
as every computation passes here, the check that the numerical kernels are the pinned ones).

DART (and urdfdom inside it) writes warnings and parse errors straight to file descriptor 2,
bypassing ``sys.stderr``. :func:`native_stderr` redirects that descriptor for the duration of a
call so the text can be reported in a Python error message (or dropped) instead of leaking
into notebook outputs.
"""

from __future__ import annotations

import contextlib
import os
import re
import sys
import tempfile

import dartpy as dart  # noqa: F401  (re-exported)

from . import kernels

kernels.check()     # numpy is loaded by now: warn once if its kernels are not the pinned ones

_ANSI = re.compile(r"\x1b\[[0-9;]*m")


@contextlib.contextmanager
def native_stderr():
    """Capture what native code writes to fd 2; yields a dict whose 'text' is set on exit."""
    captured = {"text": ""}
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            captured["text"] = _ANSI.sub("", sink.read().decode("utf-8", errors="replace")).strip()
