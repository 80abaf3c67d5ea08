"""Write the project's robot models (data/robots/*.urdf) from the reference fact tables.

This is the authoring step, run by developers, not by users: it reads number tables (CSV:
masses, inertias, joint origins, limits and primitive collision shapes, read off the public
robot descriptions cited in ``data/README.md``; the tables are not distributed with the
project) and writes URDF files of the project's own, with primitive geometry only.

Choices made here (documented again in ``data/README.md``):

* Atlas keeps its 31 massive links and 30 revolute joints. The twelve ~0.1 kg sensor
  placeholder links hang off fixed joints; their masses and inertias are lumped rigidly into
  the link that carries them (head, utorso, hands), so the total mass (175.118 kg) and the
  whole-body COM are those of the full 70-link model while the tree stays small.
* Collision and visual geometry are the same primitives: the drcsim ``atlas_v5_simple_shapes``
  boxes and cylinders; a box from the convex-hull bounding box where that table has none
  (head, hands). Cylinders are replaced, because DART's distances involving cylinders are
  approximate (their gradients disagree with finite differences by up to a few percent):
  a cylinder at least as long as its diameter becomes a capsule of the same radius and the
  same overall length; a flatter one becomes a box of the same thickness and cross-section
  area. Capsules go to ``atlas.json`` (DART's URDF parser rejects ``<capsule>``).
* LittleDog: sphere feet, capsule lower legs (capsules are added by the loader from
  ``littledog.json`` because DART's URDF parser rejects ``<capsule>``), a box for the body.

Usage::

    python tools/author_models.py --reference DIR    # DIR: the CSV tables of both robots
"""

from __future__ import annotations

import argparse
import csv
import json
import re
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def rpy_matrix(rpy):
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def vec(text):
    return [float(t) for t in text.split()]


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fmt(values):
    return " ".join(f"{v:.10g}" for v in values)


PRIMITIVE = re.compile(
    r"(box|cylinder|sphere)\s+([^@]+?)\s*@xyz\(([^)]*)\)\s*rpy\(([^)]*)\)"
)


def parse_primitives(text):
    """Parse 'box 0.1 0.2 0.3 @xyz(..) rpy(..); cylinder r=.. l=.. @xyz(..) rpy(..)'."""
    shapes = []
    for kind, params, xyz, rpy in PRIMITIVE.findall(text or ""):
        if kind == "box":
            dims = {"size": vec(params)}
        else:
            kv = dict(p.split("=") for p in params.split())
            dims = {"radius": float(kv["r"])}
            if "l" in kv:
                dims["length"] = float(kv["l"])
        shapes.append({"type": kind, **dims, "xyz": vec(xyz), "rpy": vec(rpy)})
    return shapes


def replace_cylinder(shape):
    """A capsule (same radius and overall length) or, for a flat cylinder, a box (same
    thickness and cross-section area) in place of a cylinder."""
    if shape["type"] != "cylinder":
        return shape
    r, length = shape["radius"], shape["length"]
    if length >= 2 * r:
        return {"type": "capsule", "radius": r, "length": length - 2 * r,
                "xyz": shape["xyz"], "rpy": shape["rpy"]}
    side = r * np.sqrt(np.pi)
    return {"type": "box", "size": [side, side, length], "xyz": shape["xyz"], "rpy": shape["rpy"]}


def geometry_xml(shape):
    if shape["type"] == "box":
        return f'<box size="{fmt(shape["size"])}"/>'
    if shape["type"] == "cylinder":
        return f'<cylinder radius="{shape["radius"]:.10g}" length="{shape["length"]:.10g}"/>'
    if shape["type"] == "sphere":
        return f'<sphere radius="{shape["radius"]:.10g}"/>'
    raise ValueError(shape["type"])


def link_xml(name, mass, com, inertia, shapes):
    ixx, ixy, ixz, iyy, iyz, izz = inertia
    lines = [f'  <link name="{name}">',
             "    <inertial>",
             f'      <origin xyz="{fmt(com)}" rpy="0 0 0"/>',
             f'      <mass value="{mass:.10g}"/>',
             f'      <inertia ixx="{ixx:.10g}" ixy="{ixy:.10g}" ixz="{ixz:.10g}" '
             f'iyy="{iyy:.10g}" iyz="{iyz:.10g}" izz="{izz:.10g}"/>',
             "    </inertial>"]
    for tag in ("visual", "collision"):
        for s in shapes:
            lines += [f"    <{tag}>",
                      f'      <origin xyz="{fmt(s["xyz"])}" rpy="{fmt(s["rpy"])}"/>',
                      f"      <geometry>{geometry_xml(s)}</geometry>",
                      f"    </{tag}>"]
    lines.append("  </link>")
    return "\n".join(lines)


def joint_xml(j, effort=None, velocity=None):
    effort = j["effort"] if effort is None else effort
    velocity = j["velocity"] if velocity is None else velocity
    return "\n".join([
        f'  <joint name="{j["joint"]}" type="revolute">',
        f'    <parent link="{j["parent"]}"/>',
        f'    <child link="{j["child"]}"/>',
        f'    <origin xyz="{j["origin_xyz"]}" rpy="{j["origin_rpy"]}"/>',
        f'    <axis xyz="{j["axis"]}"/>',
        f'    <limit lower="{j["lower"]}" upper="{j["upper"]}" effort="{effort}" '
        f'velocity="{velocity}"/>',
        "  </joint>"])


def inertia_matrix(row):
    ixx, ixy, ixz, iyy, iyz, izz = (float(row[k]) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def lump(host, extras):
    """Combine a host link inertial with rigidly attached (mass, com, inertia) in host frame."""
    m0, c0, i0 = host
    masses = [m0] + [e[0] for e in extras]
    coms = [c0] + [e[1] for e in extras]
    inertias = [i0] + [e[2] for e in extras]
    m = sum(masses)
    c = sum(mi * ci for mi, ci in zip(masses, coms, strict=True)) / m
    total = np.zeros((3, 3))
    for mi, ci, ii in zip(masses, coms, inertias, strict=True):
        d = ci - c
        total += ii + mi * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, total


def author_atlas(ref: Path) -> tuple[str, list]:
    links = {r["link"]: r for r in read_csv(ref / "atlas_links.csv")}
    joints = read_csv(ref / "atlas_joints.csv")
    revolute = [j for j in joints if j["type"] == "revolute"]
    fixed = {j["child"]: j for j in joints if j["type"] == "fixed"}
    kept = {"pelvis"} | {j["child"] for j in revolute}

    # Lump every massive link hanging off fixed joints into the kept link carrying it.
    extras: dict[str, list] = {k: [] for k in kept}
    for name, row in links.items():
        if name in kept or row["mass_kg"].startswith("("):
            continue
        transform = np.eye(4)
        cur = name
        while cur not in kept:
            j = fixed[cur]
            t = np.eye(4)
            t[:3, :3] = rpy_matrix(vec(j["origin_rpy"]))
            t[:3, 3] = vec(j["origin_xyz"])
            transform = t @ transform
            cur = j["parent"]
        rot, pos = transform[:3, :3], transform[:3, 3]
        com = rot @ np.array([float(row[k]) for k in ("com_x", "com_y", "com_z")]) + pos
        extras[cur].append((float(row["mass_kg"]), com, rot @ inertia_matrix(row) @ rot.T))

    # Primitive collision shapes; a bounding box where drcsim has none.
    boxes = {
        # head: convex-hull AABB min(-0.1528 -0.1359 -0.03194) max(0.02102 0.1351 0.1408)
        "head": [{"type": "box", "size": [0.17382, 0.271, 0.17274],
                  "xyz": [-0.06589, -0.0004, 0.05443], "rpy": [0, 0, 0]}],
        # hands: open-gripper hull AABB in the palm frame, moved to the hand frame
        "l_hand": [{"type": "box", "size": [0.12791, 0.242, 0.2384],
                    "xyz": [-0.00026, -0.236, 0.0025], "rpy": [0, 0, 0]}],
        "r_hand": [{"type": "box", "size": [0.12791, 0.242, 0.2384],
                    "xyz": [-0.00026, -0.236, 0.0025], "rpy": [0, 0, 0]}],
    }
    parts = ['<?xml version="1.0"?>',
             "<!-- Atlas v5 model written by the wholebody project (tools/author_models.py).",
             "     Numbers: RobotLocomotion/models atlas_convex_hull.urdf (BSD-3-Clause);",
             "     primitive shapes: osrf/drcsim atlas_v5_simple_shapes.urdf (Apache-2.0); its cylinders",
             "     are capsules in atlas.json or boxes here (flat ones).",
             "     Sensor placeholder links are lumped into their parent links. -->",
             '<robot name="atlas">']
    order = ["pelvis"] + [j["child"] for j in sorted(revolute, key=lambda j: int(j["dfs_index"]))]
    capsules = []
    for name in order:
        row = links[name]
        host = (float(row["mass_kg"]),
                np.array([float(row[k]) for k in ("com_x", "com_y", "com_z")]),
                inertia_matrix(row))
        m, c, inertia = lump(host, extras[name])
        shapes = [replace_cylinder(s) for s in
                  parse_primitives(row["drcsim_v5_simple_shapes_collision_primitives"]) + boxes.get(name, [])]
        capsules += [{"body": name, "radius": s["radius"], "length": round(s["length"], 10),
                      "xyz": s["xyz"], "rpy": s["rpy"]} for s in shapes if s["type"] == "capsule"]
        shapes = [s for s in shapes if s["type"] != "capsule"]
        parts.append(link_xml(name, m, c, [inertia[0, 0], inertia[0, 1], inertia[0, 2],
                                           inertia[1, 1], inertia[1, 2], inertia[2, 2]], shapes))
    for j in sorted(revolute, key=lambda j: int(j["dfs_index"])):
        parts.append(joint_xml(j))
    parts.append("</robot>\n")
    return "\n".join(parts), capsules


def author_littledog(ref: Path) -> str:
    links = read_csv(ref / "littledog_links.csv")
    joints = read_csv(ref / "littledog_joints.csv")
    parts = ['<?xml version="1.0"?>',
             "<!-- LittleDog model written by the wholebody project (tools/author_models.py).",
             "     Numbers: underactuated LittleDog.urdf (BSD-3-Clause). The source gives no",
             "     effort or velocity limits: the 1e6 placeholders below are replaced by",
             "     infinity when wholebody loads the model (see littledog.json).",
             "     Capsules (lower and upper legs) are added by the loader from littledog.json. -->",
             '<robot name="littledog">']
    for row in links:
        shapes = []
        if row["link"] == "body":
            # The source has no body collision shape. A box inside the visual mesh bounds
            # (0.330 x 0.109 x 0.143 m), narrowed to the hip roll joints (y = +-0.036) so the
            # upper-leg capsules clear it in the home pose.
            shapes = [{"type": "box", "size": [0.33, 0.072, 0.06], "xyz": [-0.0068, 0, 0.0],
                       "rpy": [0, 0, 0]}]
        else:
            shapes = [s for s in parse_primitives(row["collision_geometry"]) if s["type"] == "sphere"]
        com = [float(row[k]) for k in ("com_x", "com_y", "com_z")]
        inertia = [float(row[k]) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")]
        parts.append(link_xml(row["link"], float(row["mass_kg"]), com, inertia, shapes))
    for j in joints:
        parts.append(joint_xml(j, effort="1e6", velocity="1e6"))
    parts.append("</robot>\n")
    return "\n".join(parts)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, required=True, metavar="DIR",
                        help="folder of the reference CSV tables (atlas_links.csv, atlas_joints.csv, ...)")
    args = parser.parse_args()
    out = ROOT / "data" / "robots"
    urdf, capsules = author_atlas(args.reference)
    (out / "atlas.urdf").write_text(urdf)
    meta_path = out / "atlas.json"
    meta = json.loads(meta_path.read_text())
    meta["capsules"] = capsules
    text = json.dumps(meta, indent=2)
    # keep lists of numbers and names on one line
    text = re.sub(r"\[\s+([^\[\]{}]*?)\s+\]", lambda m: "[" + " ".join(m.group(1).split()) + "]", text)
    meta_path.write_text(text + "\n")
    (out / "littledog.urdf").write_text(author_littledog(args.reference))
    print(f"wrote {out / 'atlas.urdf'} and {out / 'littledog.urdf'}")


if __name__ == "__main__":
    main()
