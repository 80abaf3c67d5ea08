"""A planned motion, and its file format.

A :class:`Trajectory` holds N knots: times, configurations and velocities, the COM and its
velocity, the centroidal momentum, and the force (and torque) at every contact point, by
name. It saves to a ``.npz`` file that anyone can read with numpy alone:

==================  ==========  ===============================================================
array               shape       meaning
==================  ==========  ===============================================================
``format``          ()          "wholebody-trajectory-1"
``robot``           ()          robot name (``wholebody.load_robot`` takes it)
``dof_names``       (nq,)       names of the entries of q and v, in order
``t``               (N,)        knot times [s], non-decreasing
``q``               (N, nq)     configurations (base: rotation vector, position; joints [rad])
``v``               (N, nv)     velocities (base: world angular velocity, base origin velocity)
``r``, ``rdot``     (N, 3)      COM position [m] and velocity [m/s], world
``H``               (N, 6)      centroidal momentum [angular about the COM; linear]
``force/NAME``      (N, 3)      contact force at contact point NAME [N], world
``torque/NAME``     (N, 3)      contact torque at NAME [N m], world (contacts that allow one)
==================  ==========  ===============================================================
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import DimensionError, ModelLoadError, NonFiniteError, WholeBodyError

FORMAT = "wholebody-trajectory-1"


@dataclass
class Trajectory:
    robot: str
    dof_names: list[str]
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    r: np.ndarray
    rdot: np.ndarray
    H: np.ndarray
    forces: dict[str, np.ndarray] = field(default_factory=dict)
    torques: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self):
        self.t = np.asarray(self.t, float)
        n = self.t.size
        nq = len(self.dof_names)
        if self.t.ndim != 1 or n < 1:
            raise DimensionError(f"t must be a 1-D array of knot times, got shape {self.t.shape}")
        if np.any(np.diff(self.t) < 0):
            raise WholeBodyError("knot times t must be non-decreasing")
        arrays = {"q": (n, nq), "v": (n, nq), "r": (n, 3), "rdot": (n, 3), "H": (n, 6)}
        for name, shape in arrays.items():
            value = np.asarray(getattr(self, name), float)
            if value.shape != shape:
                raise DimensionError(f"{name} has shape {value.shape}, expected {shape} "
                                     f"(N = {n} knots, nq = {nq})")
            setattr(self, name, value)
        for kind in ("forces", "torques"):
            table = getattr(self, kind)
            for key in list(table):
                value = np.asarray(table[key], float)
                if value.shape != (n, 3):
                    raise DimensionError(f"{kind[:-1]} at {key!r} has shape {value.shape}, expected ({n}, 3)")
                table[key] = value
        for name in ("t", "q", "v", "r", "rdot", "H"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise NonFiniteError(f"trajectory array {name!r} contains NaN or inf")

    @property
    def num_knots(self) -> int:
        return self.t.size

    @property
    def h(self) -> np.ndarray:
        """Time steps between knots [s], (N - 1,)."""
        return np.diff(self.t)

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {"format": np.array(FORMAT), "robot": np.array(self.robot),
                  "dof_names": np.array(self.dof_names), "t": self.t, "q": self.q, "v": self.v,
                  "r": self.r, "rdot": self.rdot, "H": self.H}
        arrays.update({f"force/{k}": v for k, v in self.forces.items()})
        arrays.update({f"torque/{k}": v for k, v in self.torques.items()})
        with open(path, "wb") as f:
            np.savez(f, **arrays)
        return path

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        path = Path(path)
        if not path.is_file():
            raise ModelLoadError(f"trajectory file '{path}' does not exist")
        try:
            data = np.load(path, allow_pickle=False)
        except (OSError, ValueError) as err:
            raise ModelLoadError(f"'{path}' is not a readable .npz file: {err}") from err
        with data:
            if "format" not in data.files or str(data["format"]) != FORMAT:
                raise ModelLoadError(f"'{path}' is not a wholebody trajectory (expected format {FORMAT!r})")
            required = ("robot", "dof_names", "t", "q", "v", "r", "rdot", "H")
            missing = [k for k in required if k not in data.files]
            if missing:
                raise ModelLoadError(f"trajectory file '{path}' lacks arrays {missing}")
            return cls(str(data["robot"]), [str(n) for n in data["dof_names"]], data["t"], data["q"],
                       data["v"], data["r"], data["rdot"], data["H"],
                       {k.split("/", 1)[1]: data[k] for k in data.files if k.startswith("force/")},
                       {k.split("/", 1)[1]: data[k] for k in data.files if k.startswith("torque/")})

    def check_robot(self, robot) -> None:
        """Raise unless ``robot`` is the one this trajectory was made for (same DOF names)."""
        if robot.name != self.robot or list(robot.dof_names) != list(self.dof_names):
            raise WholeBodyError(f"trajectory is for robot {self.robot!r} with {len(self.dof_names)} DOFs; "
                                 f"got robot {robot.name!r} with {robot.nq}")
