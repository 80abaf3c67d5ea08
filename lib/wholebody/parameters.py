"""A scene's parameters: each with its name, type, default and meaning, checked once. The
registry's scenes (:mod:`wholebody.scenes`) declare them, and the command line, the sweeps and
the benchmarks read them from there."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .errors import WholeBodyError


class ParameterError(WholeBodyError, ValueError):
    """An unknown parameter, or a value of the wrong type (names the parameter and the valid
    ones)."""


@dataclass(frozen=True)
class Parameter:
    """``name``, ``kind`` (float, int or str), ``default`` (None: the scene's own value),
    ``about`` (what it means, with its unit) and, for a str, its valid ``choices``."""

    name: str
    kind: type
    default: Any
    about: str
    choices: tuple = ()

    def checked(self, value):
        """``value`` as this parameter's type, or a ParameterError that names it."""
        if value is None:
            return None
        if self.choices and value not in self.choices:
            raise ParameterError(f"parameter {self.name!r}: {value!r} is not one of {list(self.choices)}")
        if self.kind is str:
            if not isinstance(value, str):
                raise ParameterError(f"parameter {self.name!r} must be a string, got {value!r}")
            return value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterError(f"parameter {self.name!r} must be a number, got {value!r}")
        if self.kind is int:
            if int(value) != value:
                raise ParameterError(f"parameter {self.name!r} must be an integer, got {value!r}")
            return int(value)
        return float(value)

    def parsed(self, text: str):
        """The value of a command-line ``name=text``: None for "none", else ``text`` as this
        parameter's type."""
        if text.lower() == "none":
            return None
        if self.kind is str:
            return self.checked(text)
        try:
            number = float(text)
        except ValueError:
            raise ParameterError(f"parameter {self.name!r} must be a number, got {text!r}") from None
        return self.checked(int(number) if self.kind is int and number.is_integer() else number)


def find(parameters: tuple[Parameter, ...], name: str, owner: str) -> Parameter:
    """The parameter ``name`` of ``owner`` (a scene), or a ParameterError listing its parameters."""
    for p in parameters:
        if p.name == name:
            return p
    valid = [p.name for p in parameters]
    raise ParameterError(f"unknown parameter {name!r} for {owner}; parameters: "
                         + (str(valid) if valid else "none (it is planned as the paper does)"))


def completed(parameters: tuple[Parameter, ...], given: dict, owner: str) -> dict:
    """Every parameter of ``owner``, the ``given`` values checked over the defaults."""
    checked = {name: find(parameters, name, owner).checked(value) for name, value in given.items()}
    return {p.name: checked.get(p.name, p.default) for p in parameters}


__all__ = ["Parameter", "ParameterError", "completed", "find"]
