"""The trajectory layer's errors: an ill-posed problem, and a solver asked for wrongly."""

from __future__ import annotations

from ..errors import WholeBodyError


class TranscriptionError(WholeBodyError, ValueError):
    """An ill-posed trajectory problem (names the offending setting)."""


class SolverError(WholeBodyError, ValueError):
    """A solver asked for by an unknown name, with bad options, or on a problem it cannot
    handle (names the problem and the valid choices)."""
