"""The Fig. 2 inverse-kinematics problem from seeded random initial guesses, side by side with
pydrake's InverseKinematics + SNOPT when the optional extra ``peers`` (pip package ``drake``)
is installed.

    python benchmarks/ik.py [--seeds 50]

Both solvers get the same problem: the project's own Atlas model (the URDF, plus the capsules
of atlas.json written as URDF <capsule> elements for Drake), the same constraints (positions in
boxes, gaze cone, palm orientation, minimum distance 5 mm over the same collision pairs, joint
limits), the same posture cost and the same initial guesses; SNOPT runs with Drake's default
options. Our success: every constraint within 1e-6 in its own units (checked by this project's
constraint objects). The peer's success is reported twice: ``peer_success_rate`` is SNOPT's own
verdict (Drake's formulations at SNOPT's tolerances: its orientation constraint bounds the
trace of a rotation, which at tolerance 1e-6 allows about 1e-3 rad), and
``peer_verified_success_rate`` applies our 1e-6 check to the peer's answer.
The last line is one JSON object with median_s, max_s, success_rate, mean_iterations and,
with the peer, peer_median_s, peer_success_rate, ratio_median (ours / peer).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

import wholebody
from wholebody.ik import random_seed
from wholebody.scenarios import fig2_ik
from wholebody.spatial import so3_exp, so3_log


def ours(fig, seeds):
    runs = [fig.ik.solve(s) for s in seeds]
    return ([r.time_s for r in runs], [r.success for r in runs], [r.iterations for r in runs])


# ----------------------------------------------------------------------------- the peer
def _drake_urdf(robot) -> Path:
    """The project's URDF with the sidecar capsules as <capsule> collision elements."""
    meta = json.loads((robot.source.with_suffix(".json")).read_text())
    text = robot.source.read_text()
    for cap in meta.get("capsules", []):
        rpy = " ".join(str(v) for v in cap.get("rpy", [0, 0, 0]))
        xyz = " ".join(str(v) for v in cap["xyz"])
        element = (f'    <collision><origin xyz="{xyz}" rpy="{rpy}"/><geometry>'
                   f'<capsule radius="{cap["radius"]}" length="{cap["length"]}"/></geometry></collision>\n')
        anchor = f'  <link name="{cap["body"]}">\n'
        text = text.replace(anchor, anchor + element, 1)
    path = Path(tempfile.mkdtemp()) / "atlas_with_capsules.urdf"
    path.write_text(text)
    return path


class DrakePeer:
    def __init__(self, fig):
        from pydrake.geometry import Box, CollisionFilterDeclaration, GeometrySet
        from pydrake.math import RigidTransform
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction
        from pydrake.systems.framework import DiagramBuilder

        self.fig = fig
        robot = fig.robot
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
        Parser(plant).AddModels(str(_drake_urdf(robot)))
        ground = plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0, 0, -0.5]),
                                                 Box(100, 100, 1), "ground", CoulombFriction(1, 1))
        plant.Finalize()
        self.plant, self.diagram = plant, builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        self.plant_context = plant.GetMyMutableContextFromRoot(self.context)

        def geometries(body_name):
            return GeometrySet(plant.GetCollisionGeometriesForBody(plant.GetBodyByName(body_name)))

        # The same pair filter as the project's CollisionModel.
        model = fig.collision
        kept = {(robot.body_names[model.node_body[i]], robot.body_names[model.node_body[j]])
                for i, j in model.self_pairs}
        kept = {frozenset(p) for p in kept}
        decl = CollisionFilterDeclaration()
        names = robot.body_names
        for a in range(len(names)):
            for b in range(a + 1, len(names)):
                if frozenset((names[a], names[b])) not in kept:
                    decl.ExcludeBetween(geometries(names[a]), geometries(names[b]))
        for foot in ("l_foot", "r_foot"):
            decl.ExcludeBetween(GeometrySet(ground), geometries(foot))
        scene_graph.collision_filter_manager(
            scene_graph.GetMyMutableContextFromRoot(self.context)).Apply(decl)
        # q maps: ours (rotation vector, position, joints in DART order) <-> Drake's.
        self.joint_index = [plant.GetJointByName(n).position_start() for n in robot.dof_names[6:]]

    def to_drake(self, q):
        from pydrake.math import RotationMatrix

        out = np.zeros(self.plant.num_positions())
        quat = RotationMatrix(so3_exp(q[:3])).ToQuaternion()
        out[:4] = [quat.w(), quat.x(), quat.y(), quat.z()]
        out[4:7] = q[3:6]
        out[self.joint_index] = q[6:]
        return out

    def from_drake(self, qd):
        from pydrake.common.eigen_geometry import Quaternion
        from pydrake.math import RotationMatrix

        q = np.zeros(self.fig.robot.nq)
        quat = Quaternion(qd[:4] / np.linalg.norm(qd[:4]))
        q[:3] = so3_log(RotationMatrix(quat).matrix())
        q[3:6] = qd[4:7]
        q[6:] = qd[self.joint_index]
        return q

    def solve(self, seed):
        from pydrake.multibody.inverse_kinematics import InverseKinematics
        from pydrake.solvers import SnoptSolver

        fig, plant, robot = self.fig, self.plant, self.fig.robot
        ik = InverseKinematics(plant, self.plant_context, with_joint_limits=True)
        world = plant.world_frame()
        frame = lambda name: plant.GetBodyByName(name).body_frame()  # noqa: E731
        for con in fig.ik.constraints:
            kind = type(con).__name__
            if kind == "PointInBox":
                f = robot.frame(con.frame)
                p_body = f.offset[:3, :3] @ con.point + f.offset[:3, 3]
                ik.AddPositionConstraint(frame(f.body), p_body, world, con.lower, con.upper)
            elif kind == "Gaze":
                cam = robot.frame(con.frame)
                tgt = robot.frame(con.target_frame)
                target = tgt.offset[:3, :3] @ con.target + tgt.offset[:3, 3]
                ik.AddGazeTargetConstraint(frame(cam.body), cam.offset[:3, 3], cam.offset[:3, :3] @ con.axis,
                                           frame(tgt.body), target, con.half_angle)
            elif kind == "Orientation":
                from pydrake.math import RotationMatrix

                f = robot.frame(con.frame)
                ik.AddOrientationConstraint(world, RotationMatrix(con.target), frame(f.body),
                                            RotationMatrix(f.offset[:3, :3]), con.tolerance)
            elif kind == "MinDistance":
                ik.AddMinimumDistanceLowerBoundConstraint(con.d_min, 0.01)
            else:
                raise NotImplementedError(kind)
        prog = ik.get_mutable_prog()
        qv = ik.q()
        weight = np.zeros(plant.num_positions())
        weight[1:4] = 4.0 * fig.ik.weight[:3]        # quaternion vector part ~ rotation vector / 2
        weight[self.joint_index] = fig.ik.weight[6:]
        prog.AddQuadraticErrorCost(np.diag(weight), self.to_drake(fig.ik.q_nominal), qv)
        prog.SetInitialGuess(qv, self.to_drake(seed))
        solver = SnoptSolver()
        start = time.perf_counter()
        result = solver.Solve(prog)
        elapsed = time.perf_counter() - start
        q = self.from_drake(result.GetSolution(qv))
        rows = fig.ik.violations(q)
        reported = bool(result.is_success())
        return elapsed, reported, reported and all(r.satisfied for r in rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    args = parser.parse_args()
    fig = fig2_ik.build(wholebody.load_robot("atlas"))
    rng = np.random.default_rng(2014)
    seeds = [random_seed(fig.robot, rng, fig.ik.q_nominal) for _ in range(args.seeds)]
    times, success, iterations = ours(fig, seeds)
    out = {"seeds": args.seeds, "median_s": float(np.median(times)), "max_s": float(np.max(times)),
           "success_rate": float(np.mean(success)), "mean_iterations": float(np.mean(iterations)),
           "peer": None, "peer_median_s": None, "peer_max_s": None, "peer_success_rate": None,
           "peer_verified_success_rate": None, "ratio_median": None}
    print(f"wholebody SLSQP : median {out['median_s']:.3f} s, max {out['max_s']:.3f} s, "
          f"success {out['success_rate']:.2f}, mean iterations {out['mean_iterations']:.1f}")
    try:
        import pydrake  # noqa: F401
    except ImportError:
        print("pydrake not installed (pip install -e '.[peers]'): no side-by-side numbers")
    else:
        peer = DrakePeer(fig)
        runs = [peer.solve(s) for s in seeds]
        pt = [r[0] for r in runs]
        out.update(peer="pydrake InverseKinematics + SNOPT", peer_median_s=float(np.median(pt)),
                   peer_max_s=float(np.max(pt)), peer_success_rate=float(np.mean([r[1] for r in runs])),
                   peer_verified_success_rate=float(np.mean([r[2] for r in runs])),
                   ratio_median=float(np.median(times) / np.median(pt)))
        print(f"pydrake SNOPT   : median {out['peer_median_s']:.3f} s, max {out['peer_max_s']:.3f} s, "
              f"success {out['peer_success_rate']:.2f} as SNOPT reports it, "
              f"{out['peer_verified_success_rate']:.2f} by our 1e-6 check")
        print(f"ratio of medians (ours / pydrake): {out['ratio_median']:.2f}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
