"""The package's errors. Every error derives from :class:`WholeBodyError` and names the
offending thing and, where there is a fixed set, the valid options."""

from __future__ import annotations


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
