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
``stance/NAME``     (N,)        optional: True at the knots where NAME is scheduled in contact
``mu``              ()          optional: the friction coefficient the plan assumed
``terrain_height``  ()          optional: the ground height [m] the plan assumed (default 0)
``status``          ()          optional: how the plan ended ("converged", "interrupted, ...")
``surfaces``        (S, 11)     optional: the contact surfaces other than flat ground
                                (:mod:`wholebody.surfaces`, a row of ``describe()`` each), with
``surface_names``   (S,)        their names, and
``surface/NAME``    (N,)        the surface of point NAME at each knot (-1: none, or the ground);
                                at a knot where NAME is not in stance, the plane it may touch
                                there (an unscheduled contact, decided by complementarity)
``scene``           ()          optional: JSON of :class:`SceneInfo`: the scene's name, the
                                parameters it was built with, its world (the obstacles, bars and
                                stages to draw) and how the plan repeats
``provenance``      ()          optional: JSON, what made the plan (package version, solver,
                                numerical kernels)
``contact_sets``    ()          optional: JSON, contact sets the plan's robot has beyond its
                                model file (``Robot.add_contact_set``: {set: {point: [body,
                                position, radius]}}), e.g. the ends of a bar in the hands
``bounded_rows``    ()          optional: JSON, {certificate row: how the plan's problem
                                bounded it inside the solve} (``trajopt.sets.bounded_rows``)
``sphere_contact``  ()          optional: how the plan's sphere points (radius > 0) touch,
                                "rolling" or "held" (the default, for files without it;
                                :data:`wholebody.trajopt.contacts.SPHERE_CONTACTS`)
==================  ==========  ===============================================================
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import DimensionError, ModelLoadError, NonFiniteError, WholeBodyError
from .friction import friction_coefficient
from .robot import load_robot
from .surfaces import distinct, from_description, index_of

FORMAT = "wholebody-trajectory-1"
SPHERE_CONTACTS = ("rolling", "held")     # the transcription's choices (trajopt.contacts)


@dataclass(frozen=True)
class Repeat:
    """How a periodic plan goes on: each piece moves the robot by ``advance`` [m] (world); with
    ``mirror`` the plan is a half stride, and every other piece is its left/right mirror image."""

    advance: tuple = (0.0, 0.0, 0.0)
    mirror: bool = False

    def __post_init__(self):
        advance = np.asarray(self.advance, float)
        if advance.shape != (3,) or not np.all(np.isfinite(advance)):
            raise WholeBodyError(f"a plan's advance per piece must be a finite 3-vector [m], "
                                 f"got {self.advance!r}")
        object.__setattr__(self, "advance", tuple(float(a) for a in advance))
        object.__setattr__(self, "mirror", bool(self.mirror))


@dataclass(frozen=True)
class SceneInfo:
    """What a plan is of: the scene's ``name`` (e.g. "walking_trot", "door"), the
    ``parameters`` it was built with (plain values), its ``world`` (descriptions of the shapes to
    draw: :meth:`wholebody.collision.WorldBox.describe`), and how it ``repeat``s (None: it does
    not). Scenes set it on their transcription; :meth:`Transcription.trajectory` copies it."""

    name: str = ""
    parameters: dict = field(default_factory=dict)
    world: tuple = ()
    repeat: Repeat | None = None

    def to_json(self) -> str:
        repeat = None if self.repeat is None else {"advance": list(self.repeat.advance),
                                                   "mirror": self.repeat.mirror}
        return json.dumps({"name": self.name, "parameters": self.parameters, "world": list(self.world),
                           "repeat": repeat}, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> SceneInfo:
        data = json.loads(text)
        repeat = data.get("repeat")
        return cls(str(data.get("name", "")), dict(data.get("parameters") or {}),
                   tuple(data.get("world") or ()),
                   None if repeat is None else Repeat(tuple(repeat["advance"]), repeat["mirror"]))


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
    stance: dict[str, np.ndarray] = field(default_factory=dict)
    mu: float | None = None
    terrain_height: float = 0.0
    status: str = ""
    surfaces: dict = field(default_factory=dict)   # {point: (N,) surface or None per knot}
    scene: SceneInfo = field(default_factory=SceneInfo)
    provenance: dict = field(default_factory=dict)  # what made it: package version, solver, kernels
    contact_sets: dict = field(default_factory=dict)  # added to the model (Robot.add_contact_set)
    sphere_contact: str = "held"    # "rolling": a sphere point rolls, its force at its touching point
    bounded_rows: dict = field(default_factory=dict)    # {certificate row: how the solve bounded it}
    rigid_loops: dict = field(default_factory=dict)     # {name: [frame a, frame b]} (Robot.add_rigid_loop)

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
        for key in list(self.stance):
            flags = np.asarray(self.stance[key], bool)
            if flags.shape != (n,):
                raise DimensionError(f"stance of {key!r} has shape {flags.shape}, expected ({n},)")
            self.stance[key] = flags
        self.mu = None if self.mu is None else friction_coefficient(self.mu)
        self.terrain_height = float(self.terrain_height)
        if self.sphere_contact not in SPHERE_CONTACTS:
            raise WholeBodyError(f"sphere_contact must be one of {SPHERE_CONTACTS}, "
                                 f"got {self.sphere_contact!r}")
        for name in ("t", "q", "v", "r", "rdot", "H"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise NonFiniteError(f"trajectory array {name!r} contains NaN or inf")

    def metadata(self) -> dict:
        """What the plan is of and what made it (scene, provenance, contact_sets, sphere_contact,
        bounded_rows, rigid_loops), as keywords for a Trajectory derived from this one."""
        return {"scene": self.scene, "provenance": self.provenance, "contact_sets": self.contact_sets,
                "sphere_contact": self.sphere_contact, "bounded_rows": self.bounded_rows,
                "rigid_loops": self.rigid_loops}

    @property
    def num_knots(self) -> int:
        return self.t.size

    @property
    def h(self) -> np.ndarray:
        """Time steps between knots [s], (N - 1,)."""
        return np.diff(self.t)

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        arrays = {"format": np.array(FORMAT), "robot": np.array(self.robot),
                  "dof_names": np.array(self.dof_names), "t": self.t, "q": self.q, "v": self.v,
                  "r": self.r, "rdot": self.rdot, "H": self.H}
        arrays.update({f"force/{k}": v for k, v in self.forces.items()})
        arrays.update({f"torque/{k}": v for k, v in self.torques.items()})
        arrays.update({f"stance/{k}": v for k, v in self.stance.items()})
        arrays["terrain_height"] = np.array(self.terrain_height)
        if self.mu is not None:
            arrays["mu"] = np.array(self.mu)
        if self.status:
            arrays["status"] = np.array(self.status)
        if self.scene != SceneInfo():
            arrays["scene"] = np.array(self.scene.to_json())
        if self.provenance:
            arrays["provenance"] = np.array(json.dumps(self.provenance, sort_keys=True))
        if self.contact_sets:
            arrays["contact_sets"] = np.array(json.dumps(self.contact_sets, sort_keys=True))
        if self.sphere_contact != "held":
            arrays["sphere_contact"] = np.array(self.sphere_contact)
        if self.bounded_rows:
            arrays["bounded_rows"] = np.array(json.dumps(self.bounded_rows, sort_keys=True))
        if self.rigid_loops:
            arrays["rigid_loops"] = np.array(json.dumps(self.rigid_loops, sort_keys=True))
        arrays.update(_surface_arrays(self.surfaces))
        check_writable(path)
        with open(path, "wb") as f:
            np.savez(f, **arrays)
        return path

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a file written by :meth:`save`; a missing, damaged or foreign file raises
        :class:`~wholebody.errors.ModelLoadError` saying which (never numpy's traceback)."""
        path = Path(path)
        data = _read_arrays(path)
        if "format" not in data or str(data["format"]) != FORMAT:
            raise ModelLoadError(f"'{path}' is not a wholebody trajectory (expected format {FORMAT!r})")
        required = ("robot", "dof_names", "t", "q", "v", "r", "rdot", "H")
        missing = [k for k in required if k not in data]
        if missing:
            raise ModelLoadError(f"trajectory file '{path}' lacks arrays {missing}")

        def table(prefix):
            return {k.split("/", 1)[1]: data[k] for k in data if k.startswith(prefix + "/")}

        try:
            return cls(str(data["robot"]), [str(n) for n in data["dof_names"]], data["t"], data["q"],
                       data["v"], data["r"], data["rdot"], data["H"], table("force"), table("torque"),
                       table("stance"), float(data["mu"]) if "mu" in data else None,
                       float(data["terrain_height"]) if "terrain_height" in data else 0.0,
                       str(data["status"]) if "status" in data else "", _surfaces_of(data),
                       SceneInfo.from_json(str(data["scene"])) if "scene" in data else SceneInfo(),
                       json.loads(str(data["provenance"])) if "provenance" in data else {},
                       json.loads(str(data["contact_sets"])) if "contact_sets" in data else {},
                       str(data["sphere_contact"]) if "sphere_contact" in data else "held",
                       json.loads(str(data["bounded_rows"])) if "bounded_rows" in data else {},
                       json.loads(str(data["rigid_loops"])) if "rigid_loops" in data else {})
        except (WholeBodyError, TypeError, ValueError, KeyError) as err:
            raise ModelLoadError(f"trajectory file '{path}' holds inconsistent arrays: {err}") from err

    def check_robot(self, robot) -> None:
        """Raise unless ``robot`` is the one this trajectory was made for (same DOF names)."""
        if robot.name != self.robot or list(robot.dof_names) != list(self.dof_names):
            raise WholeBodyError(f"trajectory is for robot {self.robot!r} with {len(self.dof_names)} DOFs; "
                                 f"got robot {robot.name!r} with {robot.nq}")

    def load_robot(self):
        """The robot this plan was made for, with the contact sets and rigid loops its plan added
        to the model."""

        robot = load_robot(self.robot)
        self.check_robot(robot)
        for name, points in self.contact_sets.items():
            if name not in robot.contact_points:
                robot.add_contact_set(name, {p: (body, np.asarray(xyz, float), float(radius))
                                             for p, (body, xyz, radius) in points.items()})
        for name, (frame_a, frame_b) in self.rigid_loops.items():
            if name not in robot.rigid_loops:
                robot.add_rigid_loop(name, frame_a, frame_b)
        return robot


def check_writable(path: str | Path) -> Path:
    """``path`` as a file that can be written, or a :class:`WholeBodyError` saying why not (a
    directory, a parent that is a file, a place that takes no files): called before a long
    solve, so that its plan is not lost at the end. Creates the missing parent folders."""
    path = Path(path)
    if path.is_dir():
        raise WholeBodyError(f"'{path}' is a directory; give a file name, e.g. '{path / 'plan.npz'}'")
    for ancestor in path.parents:
        if ancestor.exists():
            if not ancestor.is_dir():
                raise WholeBodyError(f"cannot write '{path}': '{ancestor}' is a file, not a directory")
            break
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        existed = path.exists()
        with open(path, "ab"):
            pass
        if not existed:
            path.unlink()
    except OSError as err:
        raise WholeBodyError(f"cannot write '{path}': {err.strerror or err}") from err
    return path


def seam_jumps(first: Trajectory, second: Trajectory) -> dict[str, float]:
    """Largest jump of q, v and H between the last knot of ``first`` and the first knot of
    ``second`` (the same instant of a continuous motion)."""
    return {"q": float(np.abs(second.q[0] - first.q[-1]).max()),
            "v": float(np.abs(second.v[0] - first.v[-1]).max()),
            "H": float(np.abs(second.H[0] - first.H[-1]).max())}


def stitch(pieces: list[Trajectory]) -> tuple[Trajectory, list[dict[str, float]]]:
    """The motions one after another, as one trajectory, and the jumps at each join.

    Each piece starts where the one before ends: its times are shifted to begin at the
    previous end, and its first knot (the same instant as the previous last) is dropped, the
    joined knot keeping the earlier piece's values (whose forces are the rates of the step
    that ends there, backward Euler). The contact points are the union of the pieces'; a point
    a piece does not have carries no force there and is not in stance. The jumps: the largest
    difference in q, v and H between a piece's last knot and the next one's first (a
    continuous sequence has them at the planner's tolerance)."""
    if not pieces:
        raise WholeBodyError("stitching needs at least one trajectory")
    first = pieces[0]
    for p in pieces[1:]:
        if p.robot != first.robot or list(p.dof_names) != list(first.dof_names):
            raise WholeBodyError(f"can stitch only trajectories of one robot, got {first.robot!r} and "
                                 f"{p.robot!r}")
    names = list(dict.fromkeys(k for p in pieces for k in p.forces))
    torque_names = list(dict.fromkeys(k for p in pieces for k in p.torques))
    jumps, t0 = [], 0.0
    parts = {key: [] for key in ("t", "q", "v", "r", "rdot", "H")}
    forces = {k: [] for k in names}
    torques = {k: [] for k in torque_names}
    stance = {k: [] for k in names}
    surfaces = {k: [] for k in names}
    for i, p in enumerate(pieces):
        keep = slice(0 if i == 0 else 1, None)
        if i:
            jumps.append(seam_jumps(pieces[i - 1], p))
        n = p.num_knots
        parts["t"].append((p.t - p.t[0] + t0)[keep])
        for key in ("q", "v", "r", "rdot", "H"):
            parts[key].append(getattr(p, key)[keep])
        for k in names:
            forces[k].append(p.forces.get(k, np.zeros((n, 3)))[keep])
            stance[k].append(np.asarray(p.stance.get(k, np.zeros(n, bool)))[keep])
            surfaces[k] += list(p.surfaces.get(k, [None] * n))[keep]
        for k in torque_names:
            torques[k].append(p.torques.get(k, np.zeros((n, 3)))[keep])
        t0 = parts["t"][-1][-1] if parts["t"][-1].size else t0
    cat = {key: np.concatenate(v) for key, v in parts.items()}
    any_surface = any(s is not None for row in surfaces.values() for s in row)
    out = Trajectory(first.robot, first.dof_names, cat["t"], cat["q"], cat["v"], cat["r"], cat["rdot"],
                     cat["H"],
                     {k: np.concatenate(v) for k, v in forces.items()},
                     {k: np.concatenate(v) for k, v in torques.items()},
                     {k: np.concatenate(v) for k, v in stance.items()}, first.mu, first.terrain_height,
                     " / ".join(dict.fromkeys(p.status for p in pieces if p.status)),
                     surfaces if any_surface else {}, first.scene, first.provenance,
                     {k: v for p in pieces for k, v in p.contact_sets.items()}, first.sphere_contact,
                     {k: v for p in pieces for k, v in p.bounded_rows.items()},
                     {k: v for p in pieces for k, v in p.rigid_loops.items()})
    return out, jumps


def _surface_arrays(surfaces: dict) -> dict[str, np.ndarray]:
    table = distinct(s for row in surfaces.values() for s in row)
    if not table:
        return {}
    out = {"surfaces": np.array([s.describe() for s in table]),
           "surface_names": np.array([s.name for s in table])}
    for point, row in surfaces.items():
        out[f"surface/{point}"] = np.array([index_of(s, table) for s in row])
    return out


def _surfaces_of(data) -> dict:
    if "surfaces" not in data:
        return {}

    distinct = [from_description(row, str(name)) for row, name in zip(data["surfaces"], data["surface_names"],
                                                                       strict=True)]
    return {k.split("/", 1)[1]: [None if i < 0 else distinct[i] for i in data[k]]
            for k in data if k.startswith("surface/")}


def _read_arrays(path: Path) -> dict[str, np.ndarray]:
    """Every array of a .npz file, read at once, with a plain reason when it cannot be."""
    if path.is_dir():
        raise ModelLoadError(f"'{path}' is a directory, not a trajectory file")
    if not path.is_file():
        raise ModelLoadError(f"trajectory file '{path}' does not exist")
    if path.stat().st_size == 0:
        raise ModelLoadError(f"trajectory file '{path}' is empty")
    if not zipfile.is_zipfile(path):
        raise ModelLoadError(f"'{path}' is not a trajectory file: a .npz file is a zip archive, and this "
                             f"one is not (damaged, truncated, or another kind of file)")
    try:
        with np.load(path, allow_pickle=False) as data:
            return {name: data[name] for name in data.files}
    except zipfile.BadZipFile as err:
        raise ModelLoadError(f"trajectory file '{path}' is damaged ({err}): write it again") from err
    except (OSError, ValueError, EOFError, KeyError) as err:
        # numpy's message for a member that is not an array suggests allow_pickle, which would
        # execute code from the file: never pass that advice on
        reason = "an entry is not a numpy array" if "pickle" in str(err) else str(err)
        raise ModelLoadError(f"trajectory file '{path}' is damaged or not a trajectory: {reason}") from err
