"""Clearance of a test motion: the robot's collision geometry, its payload and the work cell.

The geometry is the URDF's ``<collision>`` elements (meshes as their convex hulls, the shape
proximity engines use: conservative, never inside the mesh), a payload shape centred at its CoM,
the mounting plane (a half-space at ``floor_z_m``) and keep-out boxes in the base frame. Signed
distances come from Coal (the collision library Pinocchio uses, GJK/EPA on convex shapes); their
gradient with respect to the joint angles is ``n . (J_B(p_B) - J_A(p_A))`` with the witness
points ``p`` and the unit normal ``n`` from A to B.

Pairs not checked: geometry on the same rigid body, the environment with itself, robot links
whose joints are adjacent (they touch at the joint by construction), and the pairs an SRDF's
``disable_collisions`` or the study's ``workcell.ignore_pairs`` name. The payload is checked
against everything but the link it is mounted on.

Why Coal and not Drake's SceneGraph (``benchmarks/bench_collision.py``, UR5 with its payload,
300 random configurations): all signed distances 0.104 ms per configuration (30 pairs) against
Drake's 0.179 ms (35 pairs, meshes converted to OBJ hulls), with gradients 0.218 against
0.803 ms; and Drake does not read the vendors' STL meshes at all ("MakeConvexHull only applies
to .obj, .vtk, and .gltf"). Along a motion, Coal's warm-started GJK takes ~0.03 ms.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from .sampled_distances import lever_arms, sampled_distances
from .urdf import rpy_matrix

FLOOR, PAYLOAD = "floor", "payload"


@dataclass(frozen=True)
class KeepOutBox:
    """A box no part of the robot or payload may come within the clearance of (base frame)."""

    name: str
    center_m: tuple[float, float, float]
    size_m: tuple[float, float, float]
    rpy_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Workcell:
    floor_z_m: float = 0.0
    clearance_m: float = 0.02
    boxes: tuple[KeepOutBox, ...] = ()


@dataclass(frozen=True)
class PayloadShape:
    """The payload's collision shape, centred at its CoM, axes of the payload frame."""

    parent_link: str
    M: tuple  # payload frame in the parent link's frame, 4x4 nested tuple
    com_m: tuple[float, float, float]
    box_m: tuple[float, float, float] | None = None
    sphere_m: float | None = None


@dataclass(frozen=True)
class Geometry:
    """Everything needed to build the scene (plain data: it travels to worker processes)."""

    urdf_text: str  # locked joints welded, <collision> mesh paths absolute
    workcell: Workcell
    ignored: tuple[tuple[str, str, str], ...] = ()  # (body, body, why): SRDF or study
    payload: PayloadShape | None = None


def _hull(mesh, coal):
    """The convex hull of a loaded mesh as a Coal ``Convex`` of the hull's vertices only.

    ``buildConvexRepresentation`` keeps every mesh vertex (341 for the UR5 shoulder, 163 on the
    hull) and Coal's hill-climbing support function then stops at interior points: on the UR5
    it reported 24.0 mm between the shoulder and the payload where the hulls overlap by 7 mm.
    """
    from scipy.spatial import ConvexHull

    mesh.buildConvexRepresentation(False)
    pts = np.array(mesh.convex.points())
    hull = pts[ConvexHull(pts).vertices]
    vec = coal.StdVec_Vec3s()
    for p in hull:
        vec.append(np.asarray(p, float))
    return coal.Convex.convexHull(vec, False, None)


def _cross(a, b) -> np.ndarray:
    """Row-wise cross product of (R, 3) arrays (np.cross costs 40 us per call here)."""
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)


def pair_name(a: str, b: str) -> str:
    return f"{a} / {b}"


# Classes of checked pairs, in the order the report lists them
PAIR_CLASSES = ("robot-self", "robot-floor", "robot-box", "payload-robot", "payload-floor",
                "payload-box")


def pair_class(a: str, b: str) -> str:
    """The class of a pair of body kinds ("robot", "payload", "floor", "box")."""
    if a == b == "robot":
        return "robot-self"
    first = PAYLOAD if PAYLOAD in (a, b) else "robot"
    other = b if a == first else a
    return f"{first}-{other}"


class Scene:
    """The built collision model of one robot in its work cell, and its distance queries.

    ``q`` is in the robot's chain order (``joint_names``); continuous joints are handled.
    """

    def __init__(self, geometry: Geometry, joint_names):
        import coal
        import pinocchio as pin

        self.pin = pin
        self.geometry = geometry
        self.model = pin.buildModelFromXML(geometry.urdf_text)
        gm = pin.buildGeomFromUrdfString(self.model, geometry.urdf_text, pin.COLLISION)
        for g in gm.geometryObjects:
            if hasattr(g.geometry, "buildConvexRepresentation"):  # a mesh: its convex hull
                g.geometry = _hull(g.geometry, coal)
        body = [self.model.frames[g.parentFrame].name for g in gm.geometryObjects]
        robot_count = len(body)
        w = geometry.workcell
        world = []
        p = geometry.payload
        if p is not None:
            fid = self.model.getFrameId(p.parent_link)
            frame = self.model.frames[fid]
            M = np.asarray(p.M, float)
            X = frame.placement * pin.SE3(M[:3, :3], M[:3, 3] + M[:3, :3] @ np.asarray(p.com_m))
            shape = coal.Box(*p.box_m) if p.box_m is not None else coal.Sphere(p.sphere_m)
            gm.addGeometryObject(pin.GeometryObject(PAYLOAD, frame.parentJoint, fid, X, shape))
            body.append(PAYLOAD)
        floor = coal.Halfspace(np.array([0.0, 0.0, 1.0]), float(w.floor_z_m))
        world.append((FLOOR, floor, pin.SE3.Identity()))
        for b in w.boxes:
            X = pin.SE3(rpy_matrix(np.radians(b.rpy_deg)), np.asarray(b.center_m, float))
            world.append((b.name, coal.Box(*b.size_m), X))
        for name, shape, X in world:
            gm.addGeometryObject(pin.GeometryObject(name, 0, 0, X, shape))
            body.append(name)
        self.body = body
        ignored = {frozenset((a, b)) for a, b, _ in geometry.ignored}
        parent_of = list(self.model.parents)
        joint = [g.parentJoint for g in gm.geometryObjects]
        is_robot = [i < robot_count for i in range(len(body))]
        env = [i >= robot_count + (p is not None) for i in range(len(body))]
        pairs = []
        for a in range(len(body)):
            for b in range(a + 1, len(body)):
                if joint[a] == joint[b] or (env[a] and env[b]):
                    continue
                if is_robot[a] and is_robot[b] and (parent_of[joint[b]] == joint[a]
                                                    or parent_of[joint[a]] == joint[b]):
                    continue
                if frozenset((body[a], body[b])) in ignored:
                    continue
                gm.addCollisionPair(pin.CollisionPair(a, b))
                pairs.append((a, b))
        self.gm, self.pairs = gm, pairs
        self.names = [pair_name(body[a], body[b]) for a, b in pairs]
        kind = ["robot"] * robot_count + ([PAYLOAD] if p is not None else []) + [
            FLOOR] + ["box"] * len(w.boxes)
        self.classes = [pair_class(kind[a], kind[b]) for a, b in pairs]
        self.data = self.model.createData()
        self.gdata = pin.GeometryData(gm)
        for req in self.gdata.distanceRequests:
            # Coal's defaults (1e-6, 128 iterations) leave distance noise of up to 1.5 mm on the
            # UR5's hulls (finite differences 740x the exact gradient); at 1e-10 they agree to
            # 3e-8 m and the query is no slower (0.034 ms per configuration, 42 pairs)
            req.gjk_tolerance = req.epa_tolerance = 1e-10
            req.gjk_max_iterations = req.epa_max_iterations = 2000
        self.joint_names = tuple(joint_names)
        self._q_index = []
        for name in joint_names:
            jid = self.model.getJointId(name)
            j = self.model.joints[jid]
            self._q_index.append((j.idx_q, j.nq, j.idx_v))
        self.v_index = np.array([iv for _, _, iv in self._q_index])
        self._joint_of = np.array([g.parentJoint for g in gm.geometryObjects])

    @property
    def n_pairs(self) -> int:
        return len(self.pairs)

    def _q(self, Q) -> np.ndarray:
        """Pinocchio configurations (K, nq) for chain-order angles Q (N, K) or q (N,)."""
        Q = np.asarray(Q, float)
        one = Q.ndim == 1
        Q = Q[:, None] if one else Q
        out = np.tile(self.pin.neutral(self.model), (Q.shape[1], 1))
        for (iq, nq, _), row in zip(self._q_index, Q):
            if nq == 1:
                out[:, iq] = row
            else:  # continuous joint: (cos, sin)
                out[:, iq], out[:, iq + 1] = np.cos(row), np.sin(row)
        return out[0] if one else out

    def _activate(self, pairs) -> None:
        """Compute only ``pairs`` (indices; None: all) in the next queries."""
        want = tuple(range(len(self.pairs))) if pairs is None else tuple(int(k) for k in pairs)
        if want != getattr(self, "_active", None):
            on = set(want)
            for k in range(len(self.pairs)):
                self.gdata.activeCollisionPairs[k] = k in on
            self._active = want

    def distances(self, Q, pairs=None) -> np.ndarray:
        """Signed distances (len(pairs), K) for configurations Q (N, K); all pairs by default."""
        Q = np.atleast_2d(np.asarray(Q, float))
        self._activate(pairs)
        idx = self._active
        D = np.empty((Q.shape[1], len(idx)))
        results = [self.gdata.distanceResults[i] for i in idx]  # views, refreshed per query
        compute, args = self.pin.computeDistances, (self.model, self.data, self.gm, self.gdata)
        for k, q in enumerate(self._q(Q)):
            compute(*args, q)
            D[k] = [r.min_distance for r in results]
        return D.T

    @cached_property
    def lever_arms(self) -> np.ndarray | None:
        """(pairs, N) bounds on each pair's distance change per radian of each joint
        (:func:`motion.sampled_distances.lever_arms`)."""
        return lever_arms(self)

    @cached_property
    def _support(self) -> np.ndarray:
        """(njoints, N): whether chain joint i moves joint j's body."""
        mask = np.zeros((self.model.njoints, self.model.nv), bool)
        for j in range(self.model.njoints):
            for a in self.model.supports[j]:
                if a > 0:
                    jm = self.model.joints[a]
                    mask[j, jm.idx_v:jm.idx_v + jm.nv] = True
        return mask[:, self.v_index]

    def gradients(self, q, which) -> tuple[np.ndarray, np.ndarray]:
        """Distances and d(distance)/dq (len(which), N) of pairs ``which`` at one configuration
        (:meth:`gradient_rows`)."""
        which = [int(k) for k in which]
        return self.gradient_rows(np.asarray(q, float)[:, None], np.zeros(len(which), int), which)

    def gradient_rows(self, Q, cols, pairs) -> tuple[np.ndarray, np.ndarray]:
        """Distance and d(distance)/dq (R, N) of pair ``pairs[r]`` at configuration
        ``Q[:, cols[r]]`` (Q: (N, K)): ``n . (v(p_B) - v(p_A))`` per unit joint rate,
        ``v(p) = v_O + w x p`` from the world frame Jacobian, so ``n . (w x p) = w . (p x n)``.
        One distance and Jacobian query per distinct column, for every pair asked at any: a
        UR10 case's clearance Jacobians took 15.7 s of its 59.8 s design as one query per
        sample and pair subset (the pair flags toggled at each)."""
        pin = self.pin
        cols, pairs = np.asarray(cols, int), np.asarray(pairs, int)
        R, N = pairs.size, self.v_index.size
        d, n, pa, pb = np.empty(R), np.empty((R, 3)), np.empty((R, 3)), np.empty((R, 3))
        J = np.empty((R, 6, N))
        self._activate(np.unique(pairs))
        qp = self._q(np.asarray(Q, float)).reshape(-1, self.model.nq)
        args = (self.model, self.data, self.gm, self.gdata)
        for k in np.unique(cols).tolist():
            rows = np.flatnonzero(cols == k)
            pin.computeDistances(*args, qp[k])
            J[rows] = pin.computeJointJacobians(self.model, self.data, qp[k])[:, self.v_index]
            for r in rows.tolist():
                res = self.gdata.distanceResults[int(pairs[r])]
                d[r], n[r] = res.min_distance, res.normal
                pa[r], pb[r] = res.getNearestPoint1(), res.getNearestPoint2()
        ja = self._joint_of[self._first[pairs]]
        jb = self._joint_of[self._second[pairs]]
        Jl, Ja = J[:, :3], J[:, 3:]
        nJ = np.einsum("ri,rij->rj", n, Jl)
        S = self._support
        g = (S[jb] * (nJ + np.einsum("ri,rij->rj", _cross(pb, n), Ja))
             - S[ja] * (nJ + np.einsum("ri,rij->rj", _cross(pa, n), Ja)))
        return d, g

    @cached_property
    def _first(self) -> np.ndarray:
        return np.array([a for a, _ in self.pairs], int)

    @cached_property
    def _second(self) -> np.ndarray:
        return np.array([b for _, b in self.pairs], int)

    def at_rest(self, q) -> tuple[float, str]:
        """The smallest distance and its pair at one configuration."""
        d = self.distances(np.asarray(q, float)[:, None])[:, 0]
        k = int(np.argmin(d))
        return float(d[k]), self.names[k]


@lru_cache(maxsize=4)
def scene_of(geometry: Geometry, joint_names: tuple[str, ...]) -> Scene:
    """The scene of a robot, built once per process: loading and hulling the UR5's meshes takes
    140 ms, and one case runs dozens of solves. A Scene is only read from (one thread)."""
    return Scene(geometry, joint_names)


def robot_scene(robot) -> Scene | None:
    if robot.geometry is None:
        return None
    return scene_of(robot.geometry, tuple(j.name for j in robot.joints))


@dataclass(frozen=True)
class ClearanceCheck:
    """Smallest signed distance over a sampled motion, its pair and time."""

    required_m: float
    min_m: float
    pair: str
    t_s: float
    pairs_checked: int
    # per class of pair (PAIR_CLASSES) present: (class, smallest distance, its pair, its time)
    by_class: tuple = ()

    @property
    def ok(self) -> bool:
        return self.min_m >= self.required_m


def check(scene: Scene, q_rad, t_s, required_m: float) -> ClearanceCheck:
    """The smallest distance of every checked pair over the samples ``q_rad`` (N, K), overall
    and per class; distances that cannot be a class's minimum are not queried
    (:func:`motion.sampled_distances.sampled_distances`: the same minima, pairs and times)."""
    return minima(scene, sampled_distances(scene, q_rad, scene.classes), t_s, required_m)


def minima(scene: Scene, D, t_s, required_m: float) -> ClearanceCheck:
    """The check of distances ``D`` (pairs, K; +inf where not queried) at times ``t_s``."""
    p, k = np.unravel_index(int(np.argmin(D)), D.shape)
    by_class = []
    for cls in PAIR_CLASSES:
        rows = [i for i, c in enumerate(scene.classes) if c == cls]
        if rows:
            i, kk = np.unravel_index(int(np.argmin(D[rows])), (len(rows), D.shape[1]))
            by_class.append((cls, float(D[rows[i], kk]), scene.names[rows[i]], float(t_s[kk])))
    return ClearanceCheck(float(required_m), float(D[p, k]), scene.names[p], float(t_s[k]),
                          scene.n_pairs, tuple(by_class))
