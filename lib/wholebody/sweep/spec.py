"""What a sweep plans: a scene (:data:`~wholebody.sweep.scenes.SCENES`) and the parameter sets,
a grid (every combination of the listed values) and/or explicit points, over fixed values.

A spec file (``wholebody sweep SPEC``) is TOML or JSON with the same keys::

    scene = "littledog"
    [fixed]
    gait = "running_trot"
    [grid]
    speed = [0.5, 0.7, 0.9]
"""

from __future__ import annotations

import hashlib
import itertools
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .scenes import SweepError, get_scene


@dataclass(frozen=True)
class Task:
    """One plan of a sweep: its index in the sweep, its id (a hash of the scene and every
    parameter, so that the same plan has the same id in any sweep) and its parameters."""

    index: int
    id: str
    scene: str
    params: dict


def task_id(scene: str, params: dict) -> str:
    text = json.dumps({"scene": scene, "params": params}, sort_keys=True)
    return hashlib.sha1(text.encode()).hexdigest()[:12]


@dataclass(frozen=True)
class Sweep:
    """``scene``: a sweep scene's name; ``grid``: {parameter: [values]}, planned at every
    combination; ``points``: [{parameter: value}], planned each; ``fixed``: values every plan
    shares. Unknown parameter names, a grid entry with no values and a sweep with no plan at
    all are errors."""

    scene: str
    grid: dict = field(default_factory=dict)
    points: tuple = ()
    fixed: dict = field(default_factory=dict)

    def __post_init__(self):
        scene = get_scene(self.scene)
        for what in ("grid", "fixed"):
            if not isinstance(getattr(self, what), dict):
                raise SweepError(f"{what} must be a table of parameter: value(s), "
                                 f"got {getattr(self, what)!r}")
        for name, values in self.grid.items():
            scene.parameter(name)
            if isinstance(values, str) or not hasattr(values, "__len__"):
                raise SweepError(f"grid parameter {name!r} must list its values, got {values!r}")
            if len(values) == 0:
                raise SweepError(f"grid parameter {name!r} has no values: an empty grid plans nothing")
        for point in self.points:
            if not isinstance(point, dict):
                raise SweepError(f"each point must be a table of parameter: value, got {point!r}")
        both = sorted(set(self.grid) & set(self.fixed))
        if both:
            raise SweepError(f"parameters {both} are both fixed and in the grid")
        if not self.tasks():
            raise SweepError(f"the sweep of {self.scene!r} has no plan: give a grid with values or points")

    def tasks(self) -> list[Task]:
        """Every plan, in order: the grid's combinations (the last parameter varying fastest),
        then the points; each with every parameter of the scene checked and completed."""
        scene = get_scene(self.scene)
        sets = []
        if self.grid:
            names = list(self.grid)
            sets += [dict(zip(names, combo, strict=True)) for combo in itertools.product(*self.grid.values())]
        sets += [dict(p) for p in self.points]
        out = []
        for i, s in enumerate(sets):
            params = scene.complete(self.fixed | s)
            out.append(Task(i, task_id(self.scene, params), self.scene, params))
        return out

    def as_dict(self) -> dict:
        return {"scene": self.scene, "grid": self.grid, "points": list(self.points), "fixed": self.fixed}

    @classmethod
    def from_dict(cls, data: dict) -> Sweep:
        if not isinstance(data, dict):
            raise SweepError(f"a sweep spec is a table with the keys scene, grid, points, fixed; "
                             f"got {data!r}")
        unknown = sorted(set(data) - {"scene", "grid", "points", "fixed"})
        if unknown:
            raise SweepError(f"unknown sweep spec keys {unknown}; keys: ['fixed', 'grid', 'points', 'scene']")
        if "scene" not in data:
            raise SweepError("the sweep spec names no scene (the key 'scene')")
        return cls(data["scene"], dict(data.get("grid", {})), tuple(data.get("points", ())),
                   dict(data.get("fixed", {})))

    @classmethod
    def load(cls, path: str | Path) -> Sweep:
        """A spec file: TOML (.toml) or JSON (.json)."""
        path = Path(path)
        if not path.is_file():
            raise SweepError(f"no sweep spec file '{path}'")
        try:
            if path.suffix == ".toml":
                data = tomllib.loads(path.read_text())
            elif path.suffix == ".json":
                data = json.loads(path.read_text())
            else:
                raise SweepError(f"sweep spec '{path}': the file must end in .toml or .json")
        except (tomllib.TOMLDecodeError, json.JSONDecodeError) as e:
            raise SweepError(f"sweep spec '{path}' cannot be read: {e}") from e
        return cls.from_dict(data)
