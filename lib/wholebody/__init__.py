"""wholebody: whole-body motion planning with centroidal dynamics and full kinematics
(Dai, Valenzuela and Tedrake, Humanoids 2014), built on DART."""

from . import contact, kinematics, testing, verify
from .errors import (
    DimensionError,
    ModelLoadError,
    NonFiniteError,
    UnknownNameError,
    UnsupportedModelError,
    WholeBodyError,
)
from .robot import ContactPoint, Frame, Robot, available_robots, load_robot

__version__ = "0.1.0"

__all__ = [
    "load_robot", "available_robots", "Robot", "Frame", "ContactPoint", "contact", "kinematics",
    "testing", "verify",
    "WholeBodyError", "UnknownNameError", "ModelLoadError", "DimensionError", "NonFiniteError",
    "UnsupportedModelError",
]
