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
* Drawing (visual-only) shapes for Atlas: the collision primitives leave gaps between links
  (the shins end above the ankles, the torso's top bar floats above the backpack), so the
  pictures add "bones", capsules from each link's origin to its child joints (and, for the
  feet, hands and head, to their shapes), which meet at the joints by construction, and draw
  the backpack box up to the top bar. They are visual shapes only: collision and dynamics do
  not see them. Bones go to ``atlas.json`` as ``visual_capsules``.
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


def link_xml(name, mass, com, inertia, shapes, visuals=None):
    """A link with its inertial, its collision ``shapes`` and its visual shapes (``visuals``,
    default: the collision shapes)."""
    ixx, ixy, ixz, iyy, iyz, izz = inertia
    lines = [f'  <link name="{name}">',
             "    <inertial>",
             f'      <origin xyz="{fmt(com)}" rpy="0 0 0"/>',
             f'      <mass value="{mass:.10g}"/>',
             f'      <inertia ixx="{ixx:.10g}" ixy="{ixy:.10g}" ixz="{ixz:.10g}" '
             f'iyy="{iyy:.10g}" iyz="{iyz:.10g}" izz="{izz:.10g}"/>',
             "    </inertial>"]
    for tag, drawn in (("visual", shapes if visuals is None else visuals), ("collision", shapes)):
        for s in drawn:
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


# Drawing bones of Atlas (visual only, see the module docstring): the radius [m] of the capsules
# from each link's origin to its child joints; LEAF_BONES: leaves' bones, to a point of their own.
BONE_RADIUS = {"pelvis": 0.06, "ltorso": 0.07, "mtorso": 0.07, "utorso": 0.06, "head": 0.05,
               "l_clav": 0.055, "l_scap": 0.055, "l_uarm": 0.05, "l_larm": 0.045, "l_ufarm": 0.045,
               "l_lfarm": 0.04, "l_hand": 0.04, "l_uglut": 0.06, "l_lglut": 0.06, "l_uleg": 0.07,
               "l_lleg": 0.055, "l_talus": 0.045, "l_foot": 0.045}
BONE_RADIUS |= {"r_" + name[2:]: r for name, r in BONE_RADIUS.items() if name.startswith("l_")}
LEAF_BONES = {"head": [-0.066, 0.0, 0.054], "l_hand": [0.0, -0.15, 0.0], "r_hand": [0.0, -0.15, 0.0],
              "l_foot": [0.03, 0.0, -0.045], "r_foot": [0.03, 0.0, -0.045]}
BACKPACK_TOP = 0.5665       # [m] in utorso: the bottom of the top bar, where the drawn backpack ends


def bone(body, start, end, radius):
    """A visual capsule from ``start`` to ``end`` (body frame) as atlas.json's capsules give it
    (its axis is the frame's z, rotated by roll-pitch-yaw)."""
    a, b = np.asarray(start, float), np.asarray(end, float)
    d = b - a
    length = float(np.linalg.norm(d))
    z = d / length
    pitch = float(np.arctan2(np.hypot(z[0], z[1]), z[2]))
    yaw = float(np.arctan2(z[1], z[0]))
    return {"body": body, "radius": radius, "length": round(length, 10),
            "xyz": [round(float(v), 10) for v in (a + b) / 2], "rpy": [0.0, round(pitch, 10), round(yaw, 10)]}


def drawing_bones(order, revolute, shapes) -> list:
    """Atlas's visual capsules: from each link's origin to each of its child joints, for a leaf
    to its LEAF_BONES point, and for a link whose children all sit at its origin (the wrist's
    roll link) to the middle of its own ``shapes``."""
    out = []
    for name in order:
        ends = [vec(j["origin_xyz"]) for j in revolute if j["parent"] == name]
        ends += [LEAF_BONES[name]] if name in LEAF_BONES else []
        if not any(np.linalg.norm(e) > 1e-6 for e in ends) and shapes[name]:
            ends = [np.mean([s["xyz"] for s in shapes[name]], axis=0)]
        out += [bone(name, [0.0, 0.0, 0.0], end, BONE_RADIUS[name]) for end in ends
                if np.linalg.norm(end) > 1e-6]
    return out


def drawn_shapes(name, shapes):
    """The visual shapes of a link: its collision shapes, the utorso's backpack drawn up to the
    top bar (BACKPACK_TOP)."""
    if name != "utorso":
        return shapes
    out = []
    for s in shapes:
        if s["type"] == "box" and s["size"] == [0.4, 0.35, 0.5]:      # the backpack
            bottom = s["xyz"][2] - s["size"][2] / 2
            s = dict(s, size=[0.4, 0.35, BACKPACK_TOP - bottom],
                     xyz=[s["xyz"][0], s["xyz"][1], (bottom + BACKPACK_TOP) / 2])
        out.append(s)
    return out


def author_atlas(ref: Path) -> tuple[str, list, list]:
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
    capsules, all_shapes = [], {}
    for name in order:
        row = links[name]
        host = (float(row["mass_kg"]),
                np.array([float(row[k]) for k in ("com_x", "com_y", "com_z")]),
                inertia_matrix(row))
        m, c, inertia = lump(host, extras[name])
        shapes = [replace_cylinder(s) for s in
                  parse_primitives(row["drcsim_v5_simple_shapes_collision_primitives"]) + boxes.get(name, [])]
        all_shapes[name] = shapes
        capsules += [{"body": name, "radius": s["radius"], "length": round(s["length"], 10),
                      "xyz": s["xyz"], "rpy": s["rpy"]} for s in shapes if s["type"] == "capsule"]
        shapes = [s for s in shapes if s["type"] != "capsule"]
        parts.append(link_xml(name, m, c, [inertia[0, 0], inertia[0, 1], inertia[0, 2],
                                           inertia[1, 1], inertia[1, 2], inertia[2, 2]], shapes,
                              drawn_shapes(name, shapes)))
    for j in sorted(revolute, key=lambda j: int(j["dfs_index"])):
        parts.append(joint_xml(j))
    parts.append("</robot>\n")
    return "\n".join(parts), capsules, drawing_bones(order, revolute, all_shapes)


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


def littledog_bones(ref: Path) -> list:
    """LittleDog's visual capsules: each hip link (between the hip roll and the hip pitch
    joints, no shape of its own) drawn as a bone, so that the legs meet the body."""
    joints = read_csv(ref / "littledog_joints.csv")
    return [bone(j["parent"], [0.0, 0.0, 0.0], vec(j["origin_xyz"]), 0.012) for j in joints
            if j["joint"].endswith("_hip_pitch")]


def insert_entry(path: Path, key: str, items: list) -> None:
    """Set the top-level list ``key`` of a hand-formatted JSON sidecar, one item a line, before
    its last entry (the rest of the file kept as it is)."""
    text = path.read_text()
    block = f'  "{key}": [\n' + ",\n".join(f"    {json.dumps(item)}" for item in items) + "\n  ]"
    pattern = re.compile(rf'  "{key}": \[\n.*?\n  \]', re.S)
    if pattern.search(text):
        text = pattern.sub(lambda m: block, text)
    else:
        last = text.rindex('\n  "')
        text = text[:last] + "\n" + block + "," + text[last:]
    json.loads(text)
    path.write_text(text)


def write_sidecar(path: Path, **entries) -> None:
    """Set ``entries`` in a model's JSON sidecar, lists of numbers and names kept on one line."""
    meta = json.loads(path.read_text())
    meta.update(entries)
    text = json.dumps(meta, indent=2)
    text = re.sub(r"\[\s+([^\[\]{}]*?)\s+\]", lambda m: "[" + " ".join(m.group(1).split()) + "]", text)
    path.write_text(text + "\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, required=True, metavar="DIR",
                        help="folder of the reference CSV tables (atlas_links.csv, atlas_joints.csv, ...)")
    args = parser.parse_args()
    out = ROOT / "data" / "robots"
    urdf, capsules, bones = author_atlas(args.reference)
    (out / "atlas.urdf").write_text(urdf)
    write_sidecar(out / "atlas.json", capsules=capsules, visual_capsules=bones)
    (out / "littledog.urdf").write_text(author_littledog(args.reference))
    insert_entry(out / "littledog.json", "visual_capsules", littledog_bones(args.reference))
    print(f"wrote {out / 'atlas.urdf'} and {out / 'littledog.urdf'}")


if __name__ == "__main__":
    main()
