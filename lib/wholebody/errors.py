"""The package's errors. Every error derives from :class:`WholeBodyError` and names the
offending thing and, where there is a fixed set, the valid options."""

from __future__ import annotations

import math


class WholeBodyError(Exception):
    """Base class of every error raised by wholebody."""


class UnknownNameError(WholeBodyError, KeyError):
    """A robot, frame, body, DOF or contact set name that does not exist."""

    def __init__(self, kind: str, name: str, available):
        self.kind, self.name, self.available = kind, name, sorted(available)
        shown = ", ".join(self.available)
        super().__init__(f"unknown {kind} {name!r}. Available {kind}s: [{shown}]")

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return self.args[0]


class ModelLoadError(WholeBodyError, OSError):
    """A robot model file that does not exist or that DART cannot parse."""

    def __str__(self) -> str:
        return self.args[0]


class DimensionError(WholeBodyError, ValueError):
    """An array of the wrong shape (states the expected and the given sizes)."""


class NonFiniteError(WholeBodyError, ValueError):
    """NaN or inf where a finite number is required."""


class UnsupportedModelError(WholeBodyError, NotImplementedError):
    """A model feature that a routine does not handle (names the feature)."""


def positive_number(value, what: str, error: type[Exception] = ValueError, allow_zero: bool = False,
                    unit: str = "") -> float:
    """``value`` as a float, refused with ``error`` unless it is a finite number > 0 (>= 0 with
    ``allow_zero``): the message names ``what`` and its ``unit`` and shows the value given. A
    bool or a string is not a number."""
    number = None
    if not isinstance(value, bool | str | bytes):
        try:
            number = float(value)
        except (TypeError, ValueError):
            pass
    if number is None or not math.isfinite(number) or not (number >= 0 if allow_zero else number > 0):
        shown = repr(value) if number is None else number
        relation = ">=" if allow_zero else ">"
        raise error(f"{what} must be a finite number {relation} 0{' ' + unit if unit else ''}, got {shown}")
    return number
