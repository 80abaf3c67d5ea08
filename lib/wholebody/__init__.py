"""wholebody: whole-body motion planning with centroidal dynamics and full kinematics
(Dai, Valenzuela and Tedrake, Humanoids 2014), built on DART.

The package's names load on first use (``wholebody.load_robot``, ``wholebody.kinematics``), so
that ``import wholebody`` is quick; before anything loads numpy it pins the numerical kernels
(:mod:`wholebody.kernels`).
"""

from importlib import import_module as _import_module
from importlib.metadata import PackageNotFoundError as _NotInstalled
from importlib.metadata import version as _version

from . import kernels as _kernels

_kernels.pin()      # before numpy loads: the same numerical kernels on every processor

from .errors import (  # noqa: E402
    DimensionError,
    ModelLoadError,
    NonFiniteError,
    UnknownNameError,
    UnsupportedModelError,
    WholeBodyError,
)

try:
    __version__ = _version("wholebody")
except _NotInstalled:       # pragma: no cover - a source tree that is not installed
    __version__ = "0+unknown"

_LAZY = {"load_robot": "robot", "available_robots": "robot", "Robot": "robot", "Frame": "robot",
         "ContactPoint": "robot", "contact": None, "kinematics": None, "testing": None, "verify": None}

__all__ = [*_LAZY, "WholeBodyError", "UnknownNameError", "ModelLoadError", "DimensionError", "NonFiniteError",
           "UnsupportedModelError"]


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module 'wholebody' has no attribute {name!r}")
    module = _import_module(f".{_LAZY[name] or name}", __name__)
    value = module if _LAZY[name] is None else getattr(module, name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
