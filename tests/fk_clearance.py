"""An independent clearance check for tests: Drake's forward kinematics (the dynamics plant, no
SceneGraph), the collision meshes read here from the STL files, and distances between convex
hulls by a small QP in SciPy -- nothing shared with :mod:`motion.collision` (Pinocchio + Coal).
"""

from __future__ import annotations

import struct
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from scipy.optimize import minimize
from scipy.spatial import ConvexHull

from motion.drake_model import build_plant


def read_stl(path) -> np.ndarray:
    """Vertices (V, 3) of a binary or ASCII STL file."""
    data = Path(path).read_bytes()
    if data[:5] == b"solid" and b"facet" in data[:512]:
        pts = [list(map(float, line.split()[1:4])) for line in data.decode().splitlines()
               if line.strip().startswith("vertex")]
        return np.unique(np.array(pts), axis=0)
    n = struct.unpack("<I", data[80:84])[0]
    rec = np.frombuffer(data[84:84 + 50 * n], dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                             ("a", "<u2")]))
    return np.unique(rec["v"].reshape(-1, 3).astype(float), axis=0)


def _origin(el) -> np.ndarray:
    T = np.eye(4)
    o = el.find("origin")
    if o is None:
        return T
    xyz = np.array([float(v) for v in (o.get("xyz") or "0 0 0").split()])
    r, p, y = [float(v) for v in (o.get("rpy") or "0 0 0").split()]
    cx, sx, cy, sy, cz, sz = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    T[:3, :3] = (np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @
                 np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]]) @
                 np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]]))
    T[:3, 3] = xyz
    return T


def box_corners(size, T=np.eye(4)) -> np.ndarray:
    s = np.asarray(size, float) / 2
    c = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * s
    return c @ T[:3, :3].T + T[:3, 3]


def link_hulls(urdf_path) -> dict[str, np.ndarray]:
    """Per link: the hull vertices of its <collision> meshes and boxes, in the link frame."""
    root = ET.parse(urdf_path).getroot()
    out = {}
    for link in root.findall("link"):
        pts = []
        for col in link.findall("collision"):
            T = _origin(col)
            g = col.find("geometry")
            mesh, box = g.find("mesh"), g.find("box")
            if mesh is not None:
                V = read_stl(Path(urdf_path).parent / mesh.get("filename"))
                V = V * np.array([float(v) for v in (mesh.get("scale") or "1 1 1").split()])
                pts.append(V @ T[:3, :3].T + T[:3, 3])
            elif box is not None:
                pts.append(box_corners([float(v) for v in box.get("size").split()], T))
        if pts:
            V = np.vstack(pts)
            out[link.get("name")] = V[ConvexHull(V).vertices]
    return out


def separation(A: np.ndarray, B: np.ndarray) -> float:
    """A rigorous lower bound on the distance between conv(A) and conv(B): the largest gap
    ``min_b n.b - max_a n.a`` over unit directions n found by Nelder-Mead on the sphere, from
    the centroid direction and the direction of the closest vertex pair. For separated convex
    sets the best n gives the distance exactly (the separating-hyperplane theorem); a
    negative value means no separating direction was found."""
    def n_of(u):
        th, ph = u
        return np.array([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)])

    def gap(u):
        n = n_of(u)
        return float((B @ n).min() - (A @ n).max())

    d = B[:, None, :] - A[None, :, :]
    k = np.unravel_index(np.argmin((d ** 2).sum(axis=2)), d.shape[:2])
    best = -np.inf
    for v in (B.mean(axis=0) - A.mean(axis=0), d[k]):
        v = v / np.linalg.norm(v)
        u0 = np.array([np.arccos(np.clip(v[2], -1, 1)), np.arctan2(v[1], v[0])])
        r = minimize(lambda u: -gap(u), u0, method="Nelder-Mead",
                     options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 4000})
        best = max(best, -float(r.fun), gap(u0))
    return best


class WorldHulls:
    """Hull vertices of every link (and the payload box) in the world frame at configuration q,
    from Drake's kinematics of the robot's dynamics plant."""

    def __init__(self, robot, urdf_path, payload_box_m=None, payload_com_m=None):
        self.plant = build_plant(robot)  # the dynamics plant: kinematics only, no geometry
        self.context = self.plant.CreateDefaultContext()
        self.hulls = link_hulls(urdf_path)
        self.payload = None
        if payload_box_m is not None:
            M = np.asarray(robot.payload.M, float) @ np.block(
                [[np.eye(3), np.asarray(payload_com_m, float)[:, None]], [np.zeros((1, 3)), 1]])
            self.payload = (robot.payload.parent, box_corners(payload_box_m, M))

        self.joints = [self.plant.GetJointByName(j.name) for j in robot.joints]

    def at(self, q) -> dict[str, np.ndarray]:
        for joint, v in zip(self.joints, q):  # chain order, whatever Drake's position order
            joint.set_angle(self.context, float(v))
        out = {}
        items = list(self.hulls.items())
        if self.payload is not None:
            items.append(("payload", self.payload[1], self.payload[0]))
        for item in items:
            name, V = item[0], item[1]
            body = self.plant.GetBodyByName(item[2] if len(item) > 2 else name)
            X = self.plant.EvalBodyPoseInWorld(self.context, body).GetAsMatrix4()
            out[name] = V @ X[:3, :3].T + X[:3, 3]
        return out
