"""Benchmark of the clearance queries (issue 10): Coal through Pinocchio (what altplan uses)
against Drake's SceneGraph, on the UR5 of studies/ur5_payload.yaml, in one run.

    .venv/bin/python benchmarks/bench_collision.py [--configs 300]

Drake does not read the vendors' STL meshes, so for the comparison every mesh's convex hull is
written as an OBJ file (Drake uses a mesh's convex hull for signed distances anyway) and the
floor is a thick box. Prints per configuration: the time of all signed distances of the checked
pairs, and of one distance gradient (Coal: witness points and normals through the joint
Jacobians; Drake: the same from its witness points), and the ratio.
"""

from __future__ import annotations

import importlib

importlib.import_module("_first")  # first, before numpy: altplan's process settings

import argparse
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from altplan.study import build_robot, load_study  # noqa: E402
from fk_clearance import read_stl  # noqa: E402
from motion.collision import robot_scene  # noqa: E402
from record import recorded  # noqa: E402


def _obj(stl: Path, out: Path) -> None:
    V = read_stl(stl)
    h = ConvexHull(V)
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in V]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in h.simplices]
    out.write_text("\n".join(lines) + "\n")


def drake_scene(study, robot, tmp: Path):
    from pydrake.geometry import Box, ProximityProperties
    from pydrake.math import RigidTransform
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder

    text = robot.geometry.urdf_text
    for path in sorted(set(re.findall(r'filename="([^"]+\.stl)"', text))):
        obj = tmp / (Path(path).stem + ".obj")
        _obj(Path(path), obj)
        text = text.replace(f'filename="{path}"', f'filename="file://{obj}"')
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    Parser(plant).AddModelsFromString(text, "urdf")
    props = ProximityProperties()
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0, 0, -0.5]),
                                    Box(4, 4, 1), "floor", props)
    p = robot.geometry.payload
    M = np.asarray(p.M, float)
    X = RigidTransform(M) @ RigidTransform(np.asarray(p.com_m, float))
    plant.RegisterCollisionGeometry(plant.GetBodyByName(p.parent_link), X, Box(*p.box_m),
                                    "payload", props)
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    return plant, scene_graph, plant.GetMyContextFromRoot(context)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--configs", type=int, default=300)
    ap.add_argument("--out", help="also append the output to this Markdown file (stamped)")
    a = ap.parse_args()
    with recorded(a.out, "Clearance queries, Coal against Drake (bench_collision.py)"):
        _compare(a)


def _compare(a) -> None:
    study = load_study(ROOT / "studies" / "ur5_payload.yaml")
    robot = build_robot(study)
    scene = robot_scene(robot)
    rng = np.random.default_rng(0)
    Q = rng.uniform(-np.pi, np.pi, (robot.dof, a.configs))

    t0 = time.perf_counter()
    scene.distances(Q)
    coal_d = (time.perf_counter() - t0) / a.configs
    t0 = time.perf_counter()
    for k in range(a.configs):
        scene.gradients(Q[:, k], range(scene.n_pairs))
    coal_g = (time.perf_counter() - t0) / a.configs

    from pydrake.multibody.tree import JacobianWrtVariable

    with tempfile.TemporaryDirectory() as tmp:
        plant, sg, ctx = drake_scene(study, robot, Path(tmp))
        joints = [plant.GetJointByName(j.name) for j in robot.joints]
        port = plant.get_geometry_query_input_port()
        inspector = sg.model_inspector()
        n_drake = len(inspector.GetCollisionCandidates())

        def set_q(q):
            for j, v in zip(joints, q):
                j.set_angle(ctx, float(v))

        t0 = time.perf_counter()
        for k in range(a.configs):
            set_q(Q[:, k])
            port.Eval(ctx).ComputeSignedDistancePairwiseClosestPoints()
        drake_d = (time.perf_counter() - t0) / a.configs
        t0 = time.perf_counter()
        world = plant.world_frame()
        for k in range(a.configs):
            set_q(Q[:, k])
            for r in port.Eval(ctx).ComputeSignedDistancePairwiseClosestPoints():
                for gid, p in ((r.id_A, r.p_ACa), (r.id_B, r.p_BCb)):
                    frame = plant.GetBodyFromFrameId(inspector.GetFrameId(gid)).body_frame()
                    plant.CalcJacobianTranslationalVelocity(
                        ctx, JacobianWrtVariable.kQDot, frame,
                        inspector.GetPoseInFrame(gid) @ p, world, world)
        drake_g = (time.perf_counter() - t0) / a.configs

    print(f"UR5 with its payload, {a.configs} random configurations")
    print(f"{'':28s}{'Coal (altplan)':>16s}{'Drake':>12s}{'ratio':>8s}")
    print(f"{'pairs checked':28s}{scene.n_pairs:>16d}{n_drake:>12d}")
    print(f"{'distances, ms/config':28s}{1e3 * coal_d:>16.3f}{1e3 * drake_d:>12.3f}"
          f"{drake_d / coal_d:>8.1f}")
    print(f"{'with gradients, ms/config':28s}{1e3 * coal_g:>16.3f}{1e3 * drake_g:>12.3f}"
          f"{drake_g / coal_g:>8.1f}")


if __name__ == "__main__":
    main()
